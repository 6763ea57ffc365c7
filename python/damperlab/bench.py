"""The virtual bench: runs a damper model through a protocol and returns a test record.

The whole record is simulated in the Rust core with the GIL released, one call
per protocol segment (each segment starts and ends at rest, and the state is
carried from one to the next), so progress can be shown between segments and
the numbers do not depend on whether it is shown.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from damperlab import _core
from damperlab.control_channels import control_channels, extra_control_arrays
from damperlab.progress import Progress
from damperlab.protocols.protocol import Protocol
from damperlab.protocols.rig import RigLimits
from damperlab.record import CORE_CHANNELS, Channel, TestRecord
from damperlab.sheet.loader import BuildSheet
from damperlab.versions import software_versions


def run(
    damper: BuildSheet | _core.DamperModel,
    protocol: Protocol,
    *,
    solver: str = "auto",
    rtol: float | None = None,
    atol: float | None = None,
    step: float | None = None,
    progress: bool = True,
    name: str | None = None,
    rig: RigLimits | None = None,
) -> TestRecord:
    """Runs ``damper`` through ``protocol`` on the virtual bench.

    Args:
        damper: a build sheet or a built core model.
        protocol: the protocol.
        solver: ``"auto"`` (the model's own), ``"rk4"``, ``"dopri5"`` or ``"radau5"``
            (models with states only).
        rtol, atol: tolerances of the adaptive solver (default: the model's own with
            ``"auto"``, else 1e-6 and 1e-9).
        step: RK4 step, or the largest Dormand-Prince step, s.
        progress: show a progress bar on stderr when it is a terminal.
        name: damper name for the metadata (default: the sheet's name).
        rig: rig limits; the drive is checked before the run and the force after it.
    """
    if isinstance(damper, BuildSheet):
        model = damper.build()
        meta_damper = name or damper.name
        sheet_meta: dict[str, Any] = {"sheet": damper.source, "model": damper.model_kind}
    else:
        model = damper
        meta_damper = name or model.kind
        sheet_meta = {"model": model.kind}
    protocol.check(rig)
    drive = protocol.generate(check=False)
    n = len(drive.time)
    force = np.full(n, np.nan)
    outputs = {name: np.full(n, np.nan) for name, _unit in model.outputs}
    state = None
    with Progress(n, f"{meta_damper}: {protocol.name}", force=False) as bar:
        bar.enabled = bar.enabled and progress
        u = drive.control if model.uses_control else None
        extra = extra_control_arrays(model, drive.extra_controls, n)
        for sl in drive.segment_slices:
            res = _core.simulate(
                model,
                drive.time,
                drive.displacement,
                drive.velocity,
                u,
                solver=solver,
                rtol=rtol,
                atol=atol,
                step=step,
                initial_state=state,
                start=sl.start,
                stop=sl.stop,
                controls=extra,
            )
            force[sl] = res["force"]
            for key, values in res["outputs"].items():
                outputs[key][sl] = values
            state = list(res["final_state"])
            bar.advance(sl.stop - sl.start)
    if n and not np.isfinite(force).all():
        raise RuntimeError("internal error: some samples were not simulated")
    channels = {
        "time": Channel("time", CORE_CHANNELS["time"], drive.time),
        "displacement": Channel("displacement", CORE_CHANNELS["displacement"], drive.displacement),
        "velocity": Channel("velocity", CORE_CHANNELS["velocity"], drive.velocity),
        "force": Channel("force", CORE_CHANNELS["force"], force),
    }
    if drive.control is not None:
        channels["current"] = Channel("current", "A", drive.control)
    units = {c.name: c.unit for c in control_channels(model)}
    for key, values in drive.extra_controls.items():
        channels[key] = Channel(key, units.get(key, ""), values)
    rig_problems = rig.check_force(float(np.max(np.abs(force)))) if (rig and n) else []
    for key, unit in model.outputs:
        channels[key] = Channel(key, unit, outputs[key])
    metadata = {
        "damper": meta_damper,
        **sheet_meta,
        "protocol": protocol.name,
        "protocol_parameters": protocol.parameters,
        "sample_rate_Hz": protocol.sample_rate_Hz,
        "source": "virtual bench",
        "rig_warnings": rig_problems,
        "software": software_versions(),
    }
    return TestRecord(
        channels=channels, metadata=metadata, cycles=list(drive.cycles), phases=list(drive.phases)
    )
