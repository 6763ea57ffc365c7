"""Replaying a record: a model driven by a record's measured stroke, velocity and current.

The result is a copy of the record whose ``force`` channel is the simulated force,
with the measured force kept as ``force_measured``, so every analysis and the
correlation metrics compare the two on the same samples.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from damperlab import _core
from damperlab.control_channels import control_channels, extra_control_arrays
from damperlab.record import Channel, TestRecord
from damperlab.sheet.loader import BuildSheet


def replay(
    damper: BuildSheet | _core.DamperModel,
    record: TestRecord,
    *,
    solver: str = "auto",
    rtol: float | None = None,
    atol: float | None = None,
    step: float | None = None,
) -> TestRecord:
    """Runs ``damper`` over the record's time, displacement, velocity (and current,
    and the model's further control channels by name, see
    :mod:`damperlab.control_channels`)."""
    model = damper.build() if isinstance(damper, BuildSheet) else damper
    for name in ("time", "displacement", "velocity"):
        if name not in record:
            raise ValueError(
                f"replay needs a '{name}' channel; the record has: {', '.join(record.channels)}"
            )
    u = None
    if model.uses_control:
        first = control_channels(model)[0]
        name = "current" if "current" in record else first.name
        if name not in record:
            what = "the valve current" if first.name == "current" else f"'{first.name}'"
            raise ValueError(
                f"the {model.kind} model reads {what} ({first.description}): the record "
                f"needs a 'current' channel (give it with --const current=VALUE if it was "
                "constant)"
            )
        u = np.ascontiguousarray(record[name], dtype=float)
    extra = extra_control_arrays(
        model, {name: record[name] for name in record.channels}, len(record.time)
    )
    res = _core.simulate(
        model,
        np.ascontiguousarray(record.time, dtype=float),
        np.ascontiguousarray(record.displacement, dtype=float),
        np.ascontiguousarray(record.velocity, dtype=float),
        u,
        solver=solver,
        rtol=rtol,
        atol=atol,
        step=step,
        controls=extra,
    )
    channels = dict(record.channels)
    if "force" in record:
        channels["force_measured"] = Channel("force_measured", record.unit("force"), record.force)
    channels["force"] = Channel("force", "N", res["force"])
    units = dict(model.outputs)
    for key, values in res["outputs"].items():
        channels[key] = Channel(key, units[key], values)
    name = damper.name if isinstance(damper, BuildSheet) else model.kind
    metadata = {
        **record.metadata,
        "model": model.kind,
        "simulated_damper": name,
        "source": f"replay of {record.metadata.get('source', 'a record')}",
    }
    return dataclasses.replace(record, channels=channels, metadata=metadata)
