"""The incremental compression test of a two-stage hydropneumatic unit (seed 003, section 4).

Seed 003 compresses its suspension unit "for some distance in the stiff spring mode,
then kept at this displacement for a while, after which valve 3 was opened and the
pressures in the system allowed to equalise. Valve 3 was then closed again and the
unit was then further compressed. This was repeated twice after which the unit was
extended in a similar stepwise manner" (Figure 16-19).

Drive (:func:`incremental_compression_protocol`): a rest of ``settle_s`` at ``x = 0``,
then ``steps`` compression steps of ``step_m`` and as many extension steps back to 0.
Each step is a :class:`~damperlab.protocols.segment.Ramp` at ``speed_m_s`` (raised-cosine
start and stop of ``accel_s``) with valve 3 closed, a hold of ``settle_s`` with the
valve closed (the gas of accumulator 1 cools: the force relaxes with the thermal time
constant, seed 003 Eq. 3) and a hold of ``open_s`` with it open (the accumulators
equalise). The valve command is the record's ``current`` channel: ``valve_open`` (1)
open, 0 closed. Seed 003 ran the test "with a low-damping setting": options
``bypass_1``/``bypass_2`` command the bypass valves (control channels of the same
names, 1 or "open" low damping, 0 or "closed" high) for the whole test; unset, the
sheet's setting holds.

Analysis (:func:`incremental_compression`), per step:

- the closed-valve spring rate ``k`` (N/m), the slope of the force against the
  displacement over the constant-speed part of the ramp;
- the force at the end of the ramp ``F_peak``, after the closed hold ``F_cooled`` and
  after the open hold ``F_equalised``;
- the thermal time constant ``τ`` from the closed hold, the least-squares fit
  ``F(t) = F_∞ + (F_0 − F_∞)·exp(−(t − t_0)/τ)`` (at constant volume the gas
  temperature, hence the pressure, relaxes as ``exp(−t/τ)``, Eq. 3);
- the pressure channels ``pressure_1``..``pressure_4`` at the end of each phase when
  the record has them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from damperlab.protocols.protocol import Protocol
from damperlab.protocols.rig import RigLimits
from damperlab.protocols.segment import Hold, Ramp, Segment, control_commands, valve_commands
from damperlab.protocols.unit import AnalysisResult, Option, ProtocolUnit, Segmentation
from damperlab.protocols.vda import ProtocolError
from damperlab.record import Phase, TestRecord

#: Valve command above which valve 3 counts as open.
OPEN_THRESHOLD = 0.5
PRESSURES = ("pressure_1", "pressure_2", "pressure_3", "pressure_4")


def incremental_compression_protocol(
    step: float = 0.02,
    steps: int = 3,
    speed: float = 0.01,
    accel: float = 0.2,
    settle: float = 10.0,
    open_time: float = 10.0,
    valve_open: float = 1.0,
    sample_rate: float = 200.0,
    bypass_1: float | str | None = None,
    bypass_2: float | str | None = None,
) -> Protocol:
    """The incremental compression protocol.

    Args:
        step: displacement of each step, m (> 0; compression first).
        steps: compression steps (as many extension steps follow).
        speed: ramp speed, m/s.
        accel: raised-cosine start and stop of each ramp, s.
        settle: hold with valve 3 closed after each ramp (and at the start), s.
        open_time: hold with valve 3 open after each closed hold, s.
        valve_open: valve 3 command when open (the ``current`` channel).
        sample_rate: samples per second, Hz.
        bypass_1, bypass_2: bypass valve commands for the whole test (1 or "open": low
            damping, 0 or "closed": high), or None for the model's default.
    """
    problems = []
    commands = valve_commands(problems, bypass_1=bypass_1, bypass_2=bypass_2)
    for name, value, unit in (
        ("step", step, "m"),
        ("speed", speed, "m/s"),
        ("settle", settle, "s"),
        ("open_time", open_time, "s"),
        ("sample_rate", sample_rate, "Hz"),
    ):
        if not (math.isfinite(value) and value > 0):
            problems.append(f"protocol.{name}: {value} {unit} must be > 0")
    if int(steps) != steps or steps < 1:
        problems.append(f"protocol.steps: {steps} must be a whole number >= 1")
    if not (math.isfinite(accel) and accel >= 0):
        problems.append(f"protocol.accel: {accel} s must be >= 0")
    elif not problems and accel > step / speed:
        problems.append(
            f"protocol.accel: {accel} s must be <= the ramp travel time {step / speed:.4g} s"
        )
    if not (math.isfinite(valve_open) and valve_open > OPEN_THRESHOLD):
        problems.append(f"protocol.valve_open: {valve_open} must be > {OPEN_THRESHOLD}")
    if problems:
        raise ProtocolError("\n".join(problems))
    u_open = float(valve_open)
    segments: list[Segment] = [
        Hold(settle, 0.0, label="start", current_A=0.0, controls=control_commands(commands))
    ]
    positions = [-step * k for k in range(int(steps) + 1)]
    path = list(zip(positions[:-1], positions[1:], strict=True)) + list(
        zip(positions[:0:-1], positions[-2::-1], strict=True)
    )
    for k, (a, b) in enumerate(path, start=1):
        segments += [
            Ramp(a, b, speed, accel, label=f"step {k}", current_A=0.0),
            Hold(settle, b, label=f"closed {k}", current_A=0.0),
            Hold(open_time, b, label=f"open {k}", current_A=u_open),
        ]
    segments.append(Hold(settle, 0.0, label="end", current_A=0.0))
    return Protocol(
        name="incremental_compression",
        segments=tuple(segments),
        sample_rate_Hz=float(sample_rate),
        parameters={
            "step_m": float(step),
            "steps": int(steps),
            "speed_m_s": float(speed),
            "accel_s": float(accel),
            "settle_s": float(settle),
            "open_s": float(open_time),
            "valve_open": u_open,
            "sample_rate_Hz": float(sample_rate),
            "bypass_1": commands.get("bypass_1"),
            "bypass_2": commands.get("bypass_2"),
        },
    )


# --- Segmenter --------------------------------------------------------------------------


def find_steps(
    record: TestRecord, speed_fraction: float = 0.2, smoothing_s: float = 0.1
) -> Segmentation:
    """Ramps and holds of a (measured) incremental compression record.

    A sample moves when its speed, from the displacement smoothed over ``smoothing_s``
    (a moving average of at least 5 samples), exceeds ``speed_fraction`` of the largest speed;
    runs of moving samples are ramps, the rests between them holds, each split where
    the valve command (``current`` channel, open above 0.5) changes.
    """
    t, x = record.time, record.displacement
    n = len(t)
    if n < 20:
        raise ValueError(f"incremental compression record: {n} samples, needs at least 20")
    dt = float(np.median(np.diff(t)))
    w = max(5, int(round(smoothing_s / dt))) | 1
    kernel = np.ones(w) / w
    xs = np.convolve(np.pad(x, w // 2, mode="edge"), kernel, mode="valid")
    v = np.gradient(xs, t)
    vmax = float(np.max(np.abs(v)))
    warnings: list[str] = []
    if vmax <= 0:
        return Segmentation(warnings=["the displacement never moves: no steps found"])
    moving = np.abs(v) > speed_fraction * vmax
    edges = np.flatnonzero(np.diff(moving.astype(int))) + 1
    bounds = np.concatenate(([0], edges, [n]))
    u = record["current"] if "current" in record else None
    phases: list[Phase] = []
    step = 0
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        i1 = min(b, n - 1)
        if moving[a]:
            step += 1
            phases.append(
                Phase(
                    "ramp",
                    step,
                    float(t[a]),
                    float(t[i1]),
                    {
                        "label": f"step {step}",
                        "start_m": float(x[a]),
                        "end_m": float(x[i1]),
                        "direction": "compression" if x[i1] < x[a] else "extension",
                        "steady_start_s": float(t[a]),
                        "steady_end_s": float(t[i1]),
                    },
                )
            )
            continue
        if u is None:
            cuts = [a, b]
        else:
            state = u[a:b] > OPEN_THRESHOLD
            cuts = [a, *(a + np.flatnonzero(np.diff(state.astype(int))) + 1), b]
        for c0, c1 in zip(cuts[:-1], cuts[1:], strict=True):
            j1 = min(c1, n - 1)
            is_open = u is not None and bool(u[c0] > OPEN_THRESHOLD)
            label = ("open" if is_open else "closed") if step else "start"
            phases.append(
                Phase(
                    "hold",
                    step,
                    float(t[c0]),
                    float(t[j1]),
                    {
                        "label": f"{label} {step}" if step else label,
                        "position_m": float(np.median(x[c0:c1])),
                    },
                )
            )
    if step == 0:
        warnings.append("no ramps found")
    return Segmentation(phases=phases, warnings=warnings)


# --- Analysis ---------------------------------------------------------------------------


@dataclass(frozen=True)
class StepResult:
    """One step of the incremental compression test."""

    step: int
    direction: str
    start_m: float
    end_m: float
    #: Closed-valve spring rate over the ramp's constant-speed part, N/m.
    stiffness_N_m: float
    force_peak_N: float
    force_cooled_N: float
    force_equalised_N: float
    #: Fitted relaxation time constant of the closed hold, s (nan without a hold).
    thermal_time_constant_s: float
    #: Fitted final force of the closed hold, N.
    force_relaxed_N: float
    #: Pressures (Pa) at the end of the ramp, the closed and the open hold.
    pressures_Pa: dict[str, dict[str, float]] = field(default_factory=dict)

    def to_summary(self) -> dict[str, Any]:
        return {
            "step": self.step,
            "direction": self.direction,
            "start_m": self.start_m,
            "end_m": self.end_m,
            "stiffness_N_m": self.stiffness_N_m,
            "force_peak_N": self.force_peak_N,
            "force_cooled_N": self.force_cooled_N,
            "force_equalised_N": self.force_equalised_N,
            "thermal_time_constant_s": self.thermal_time_constant_s,
            "force_relaxed_N": self.force_relaxed_N,
            "pressures_Pa": self.pressures_Pa,
        }


@dataclass(frozen=True)
class IncrementalCompressionResult:
    """Steps of an incremental compression test (seed 003, Figure 16-19)."""

    damper: str
    steps: tuple[StepResult, ...]
    time_s: np.ndarray = field(repr=False)
    displacement_m: np.ndarray = field(repr=False)
    force_N: np.ndarray = field(repr=False)
    valve_open: np.ndarray | None = field(repr=False, default=None)
    name: str = "incremental_compression"

    @property
    def thermal_time_constant_s(self) -> float:
        """Median of the steps' fitted time constants, s."""
        taus = [s.thermal_time_constant_s for s in self.steps]
        taus = [x for x in taus if math.isfinite(x)]
        return float(np.median(taus)) if taus else math.nan

    def to_frame(self):  # -> pandas.DataFrame
        import pandas as pd

        rows = []
        for s in self.steps:
            row = {k: v for k, v in s.to_summary().items() if k != "pressures_Pa"}
            for phase, ps in s.pressures_Pa.items():
                for key, val in ps.items():
                    row[f"{key}_{phase}_Pa"] = val
            rows.append(row)
        return pd.DataFrame(rows)

    def to_summary(self) -> dict[str, Any]:
        return {
            "damper": self.damper,
            "thermal_time_constant_s": self.thermal_time_constant_s,
            "steps": [s.to_summary() for s in self.steps],
        }

    def figures(self) -> dict[str, Any]:
        return {
            "incremental_compression_time.png": _plot_time(self),
            "incremental_compression_force_displacement.png": _plot_force_displacement(self),
        }


def _relaxation_fit(t: np.ndarray, f: np.ndarray) -> tuple[float, float]:
    """``(τ, F_∞)`` of ``F = F_∞ + (F_0 − F_∞) exp(−(t − t_0)/τ)``; nan when it fails."""
    if t.size < 8 or np.ptp(f) <= 0:
        return math.nan, math.nan
    from scipy.optimize import curve_fit

    tt = t - t[0]
    span = float(tt[-1])

    def model(s: np.ndarray, f_inf: float, df: float, tau: float) -> np.ndarray:
        return f_inf + df * np.exp(-s / tau)

    try:
        popt, _ = curve_fit(
            model,
            tt,
            f,
            p0=(float(f[-1]), float(f[0] - f[-1]), max(span / 3, 1e-3)),
            bounds=([-np.inf, -np.inf, 1e-4], [np.inf, np.inf, 100 * span]),
            maxfev=5000,
        )
    except (RuntimeError, ValueError):
        return math.nan, math.nan
    return float(popt[2]), float(popt[0])


def _at_end(record: TestRecord, p: Phase, name: str) -> float:
    i = min(np.searchsorted(record.time, p.t_end, side="right") - 1, len(record) - 1)
    return float(record[name][max(i, 0)])


def incremental_compression(record: TestRecord) -> IncrementalCompressionResult:
    """The steps of a record carrying incremental-compression phases (ramps and holds)."""
    ramps = [p for p in record.phases if p.kind == "ramp"]
    if not ramps:
        raise ValueError(
            "incremental compression analysis needs the record's ramp and hold phases "
            "(from the protocol, or found by IncrementalCompressionUnit.segment); it has none"
        )
    holds = [p for p in record.phases if p.kind == "hold"]
    t, x, f = record.time, record.displacement, record.force
    steps = []
    for k, r in enumerate(ramps, start=1):
        nxt = ramps[k].t_start if k < len(ramps) else math.inf
        after = [h for h in holds if h.t_start >= r.t_end - 1e-9 and h.t_end <= nxt + 1e-9]
        closed = next((h for h in after if str(h.info.get("label", "")).startswith("closed")), None)
        opened = next((h for h in after if str(h.info.get("label", "")).startswith("open")), None)
        a = float(r.info.get("steady_start_s", r.t_start))
        b = float(r.info.get("steady_end_s", r.t_end))
        sl = record.window(a, b)
        if sl.stop - sl.start >= 4 and np.ptp(x[sl]) > 0:
            stiffness = float(np.polyfit(x[sl], f[sl], 1)[0])
        else:
            stiffness = math.nan
        tau, f_inf = math.nan, math.nan
        if closed is not None:
            hs = record.window(closed.t_start, closed.t_end)
            tau, f_inf = _relaxation_fit(t[hs], f[hs])
        pressures: dict[str, dict[str, float]] = {}
        for phase_name, phase in (("ramp_end", r), ("closed_end", closed), ("open_end", opened)):
            if phase is None:
                continue
            values = {p: _at_end(record, phase, p) for p in PRESSURES if p in record}
            if values:
                pressures[phase_name] = values
        steps.append(
            StepResult(
                step=k,
                direction=str(r.info.get("direction", "")),
                start_m=float(r.info.get("start_m", math.nan)),
                end_m=float(r.info.get("end_m", math.nan)),
                stiffness_N_m=stiffness,
                force_peak_N=_at_end(record, r, "force"),
                force_cooled_N=_at_end(record, closed, "force") if closed else math.nan,
                force_equalised_N=_at_end(record, opened, "force") if opened else math.nan,
                thermal_time_constant_s=tau,
                force_relaxed_N=f_inf,
                pressures_Pa=pressures,
            )
        )
    u = record["current"] > OPEN_THRESHOLD if "current" in record else None
    return IncrementalCompressionResult(
        damper=str(record.metadata.get("damper", "")),
        steps=tuple(steps),
        time_s=t,
        displacement_m=x,
        force_N=f,
        valve_open=u,
    )


# --- Figures (matplotlib.figure.Figure, never pyplot) --------------------------------------


def _plot_time(result: IncrementalCompressionResult) -> Any:
    from damperlab.plots.style import (
        COMPRESSION_COLOR,
        DISPLACEMENT_LABEL,
        FORCE_LABEL,
        MM_PER_M,
        REBOUND_COLOR,
        new_figure,
        style_axes,
    )

    fig, ax = new_figure()
    ax.plot(result.time_s, result.force_N, color=COMPRESSION_COLOR, label="force")
    style_axes(ax, "time [s]", FORCE_LABEL, "Incremental compression (seed 003 Fig. 16)")
    ax2 = ax.twinx()
    ax2.plot(
        result.time_s, result.displacement_m * MM_PER_M, color=REBOUND_COLOR, label="displacement"
    )
    ax2.set_ylabel(DISPLACEMENT_LABEL)
    if result.valve_open is not None:
        lo, hi = ax.get_ylim()
        ax.fill_between(
            result.time_s,
            lo,
            hi,
            where=result.valve_open,
            color="0.85",
            step="mid",
            label="valve 3 open",
        )
        ax.set_ylim(lo, hi)
    ax.legend(loc="lower left")
    return fig


def _plot_force_displacement(result: IncrementalCompressionResult) -> Any:
    from damperlab.plots.style import (
        COMPRESSION_COLOR,
        DISPLACEMENT_LABEL,
        FORCE_LABEL,
        MM_PER_M,
        new_figure,
        style_axes,
    )

    fig, ax = new_figure()
    ax.plot(result.displacement_m * MM_PER_M, result.force_N, color=COMPRESSION_COLOR)
    style_axes(ax, DISPLACEMENT_LABEL, FORCE_LABEL, "Force against displacement (Fig. 19)")
    return fig


# --- Protocol unit ----------------------------------------------------------------------


class IncrementalCompressionUnit(ProtocolUnit):
    """Stepwise compression with valve 3 closed, equalised with it open (seed 003)."""

    name = "incremental_compression"
    description = (
        "Incremental compression of a two-stage hydropneumatic unit (seed 003): steps with "
        "valve 3 closed, equalised with it open"
    )
    options: Mapping[str, Option] = {
        "step_m": Option(0.02, "m", "displacement of each step"),
        "steps": Option(3, "", "compression steps (as many extension steps follow)"),
        "speed_m_s": Option(0.01, "m/s", "ramp speed"),
        "accel_s": Option(0.2, "s", "raised-cosine start and stop of each ramp"),
        "settle_s": Option(10.0, "s", "hold with valve 3 closed after each ramp"),
        "open_s": Option(10.0, "s", "hold with valve 3 open"),
        "valve_open": Option(1.0, "", "valve 3 command when open (current channel)"),
        "sample_rate_Hz": Option(200.0, "Hz", "sample rate"),
        "bypass_1": Option(
            None,
            "",
            "bypass valve 1 command: 1/open (low damping, as seed 003), 0/closed (high); "
            "none: the sheet's setting",
        ),
        "bypass_2": Option(None, "", "bypass valve 2 command, as bypass_1"),
    }

    def generate(
        self, options: Mapping[str, Any] | None = None, rig: RigLimits | None = None
    ) -> Protocol:
        o = self.resolve_options(options)
        protocol = incremental_compression_protocol(
            step=o["step_m"],
            steps=o["steps"],
            speed=o["speed_m_s"],
            accel=o["accel_s"],
            settle=o["settle_s"],
            open_time=o["open_s"],
            valve_open=o["valve_open"],
            sample_rate=o["sample_rate_Hz"],
            bypass_1=o["bypass_1"],
            bypass_2=o["bypass_2"],
        )
        protocol.check(rig)
        return protocol

    def segment(self, record: TestRecord) -> Segmentation:
        return find_steps(record)

    def analyse(self, record: TestRecord) -> list[AnalysisResult]:
        return [incremental_compression(record)]

    def detect(self, record: TestRecord) -> float:
        """1 when the record has ramps, rests and a valve channel that opens in the rests."""
        try:
            seg = find_steps(record)
        except ValueError:
            return 0.0
        ramps = sum(p.kind == "ramp" for p in seg.phases)
        opens = sum(str(p.info.get("label", "")).startswith("open") for p in seg.phases)
        if ramps < 2:
            return 0.0
        return 1.0 if opens >= ramps // 2 else 0.4
