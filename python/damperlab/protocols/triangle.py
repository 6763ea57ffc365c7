"""The triangle test: triangular displacement at constant speed (seed 003, section 4).

Seed 003 cycles its suspension unit "through a triangular wave displacement at low
speed" to see the spring (gas) force without the damping, then at high speed for the
damping: at constant speed ``V`` the damping force is constant along each stroke, so
force against displacement separates the two (the position-dependent part is the gas
spring, the jump between the strokes the damping).

Drive: from rest at ``c`` the rod accelerates to ``-V``, runs to the compression end,
and then makes ``cycles`` full cycles between ``c - A`` and ``c + A`` at speed ``V``; it
returns to rest at ``c``. Each change of velocity follows a raised cosine,
``v = v₀ + Δv w((τ - τ_j)/d)``, ``w(s) = (1 - cos πs)/2``: a reversal (``Δv = ±2V``)
lasts ``d = t_r`` (option ``reversal_s``), the start and the stop (``Δv = ∓V``) ``t_r/2``,
so the acceleration never exceeds ``π V / t_r``. The displacement integrates it
exactly: ``x = c + Σ Δv d W((τ - τ_j)/d)`` with ``W(s) = s/2 - sin(πs)/(2π)`` on
[0, 1] and ``s - 1/2`` beyond. A reversal overshoots its start by ``V t_r / π``, so
it starts that far inside the stroke ends; the constant-speed legs last
``L = 2A/V - 2 t_r/π`` and the period is ``T = 4A/V + 2 t_r (1 - 2/π)``. A cycle runs
from the middle of a compression-end reversal (``x = c - A``, ``v = 0``) to the next.

Valves: ``current`` (option ``current_A``) is the record's control channel (valve 3 of
the hydropneumatic unit: 1 soft spring, 0 stiff). ``bypass_1``/``bypass_2`` command the
hydropneumatic unit's bypass valves (1 or ``"open"``: low damping, 0 or ``"closed"``:
high damping; unset, the sheet's setting holds). With ``bypass_switch_s`` the given
bypass commands take effect at that time after the test start, and before it the
opposite ones (``1 − command``) hold: one run then shows the damping switching and the
valves' response times (seed 003 section 3.1).

Analysis (:func:`constant_speed`): per direction, the samples of each evaluated
cycle's constant-speed leg (the central part of the stroke, away from the
reversals), their mean force and speed, and the straight line
``F = F_c + k (x - c)``: ``k`` (N/m) is the position-dependent (gas-spring) gradient,
``F_c`` the force at mid-stroke. For a damper ``F = F_d(v) + F_s(x)``:
``F_s(c) = (F_c,reb + F_c,comp) / 2`` and ``F_d(V) - F_d(-V) = F_c,reb - F_c,comp``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from damperlab.protocols.protocol import Protocol
from damperlab.protocols.rig import RigLimits
from damperlab.protocols.segment import ControlCommands, Segment, valve_commands
from damperlab.protocols.sine_segmenter import (
    TRIANGLE_SHAPE,
    channel_mean,
    find_segments,
    match_nominal,
    with_velocity,
)
from damperlab.protocols.unit import AnalysisResult, Option, ProtocolUnit, Segmentation
from damperlab.protocols.vda import ProtocolError
from damperlab.record import Cycle, Phase, TestRecord


def _w(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(math.pi * s))


def _w_integral(s: np.ndarray) -> np.ndarray:
    """``W(s) = ∫₀ˢ w``: 0 before, ``s/2 - sin(πs)/(2π)`` on [0, 1], ``s - 1/2`` after."""
    inside = 0.5 * s - np.sin(math.pi * np.clip(s, 0.0, 1.0)) / (2 * math.pi)
    return np.where(s <= 0, 0.0, np.where(s >= 1, s - 0.5, inside))


@dataclass(frozen=True)
class TriangleSegment(Segment):
    """Triangular displacement at constant speed with raised-cosine reversals."""

    amplitude_m: float
    speed_m_s: float
    cycles: int
    reversal_s: float
    evaluate: tuple[int, ...] = ()
    center_m: float = 0.0
    current_A: float | None = None
    #: Commands of further control channels, e.g. bypass valves (see
    #: :data:`~damperlab.protocols.segment.ControlCommands`).
    controls: ControlCommands = ()

    def __post_init__(self) -> None:
        problems = []
        A, V, tr = self.amplitude_m, self.speed_m_s, self.reversal_s
        if not (math.isfinite(A) and A > 0):
            problems.append(f"triangle amplitude: {A} m must be > 0")
        if not (math.isfinite(V) and V > 0):
            problems.append(f"triangle speed: {V} m/s must be > 0")
        if int(self.cycles) != self.cycles or self.cycles < 1:
            problems.append(f"triangle cycles: {self.cycles} must be a whole number >= 1")
        if not (math.isfinite(tr) and tr > 0):
            problems.append(f"triangle reversal: {tr} s must be > 0")
        elif not problems and self.approach_s < 0:
            limit = A / (V * (0.25 + 1 / math.pi))
            problems.append(
                f"triangle reversal: {tr} s is too long for {A * 1e3:g} mm at {V:g} m/s: "
                f"the rounded reversals would not reach the stroke ends (must be <= "
                f"{limit:.4g} s)"
            )
        if problems:
            raise ProtocolError("; ".join(problems))

    @property
    def start_s(self) -> float:
        """Duration of the start (and the stop): half a reversal."""
        return 0.5 * self.reversal_s

    @property
    def leg_s(self) -> float:
        """Constant-speed part of a stroke, ``2A/V - 2 t_r/π``."""
        return 2 * self.amplitude_m / self.speed_m_s - 2 * self.reversal_s / math.pi

    @property
    def approach_s(self) -> float:
        """Constant-speed run from the start to the first reversal (and to the stop)."""
        V, tr = self.speed_m_s, self.reversal_s
        return (self.amplitude_m - V * self.start_s / 2 - V * tr / math.pi) / V

    @property
    def period_s(self) -> float:
        """``T = 4A/V + 2 t_r (1 - 2/π)``."""
        return 2 * self.reversal_s + 2 * self.leg_s

    @property
    def first_reversal_s(self) -> float:
        return self.start_s + self.approach_s

    @property
    def duration_s(self) -> float:
        return (
            self.first_reversal_s
            + self.cycles * self.period_s
            + self.reversal_s
            + self.approach_s
            + self.start_s
        )

    @property
    def start_position_m(self) -> float:
        return self.center_m

    @property
    def end_position_m(self) -> float:
        return self.center_m

    def max_speed_m_s(self) -> float:
        return self.speed_m_s

    def max_frequency_Hz(self) -> float:
        return 1.0 / self.period_s

    def transitions(self) -> list[tuple[float, float, float]]:
        """(start time, velocity change, duration) of every velocity change."""
        V, tr, T = self.speed_m_s, self.reversal_s, self.period_s
        tb = self.first_reversal_s
        out = [(0.0, -V, self.start_s), (tb, 2 * V, tr)]
        for k in range(1, self.cycles + 1):
            out.append((tb + tr + self.leg_s + (k - 1) * T, -2 * V, tr))
            out.append((tb + k * T, 2 * V, tr))
        out.append((tb + self.cycles * T + tr + self.approach_s, -V, self.start_s))
        return out

    def motion(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tau = np.clip(np.asarray(tau, dtype=float), 0.0, self.duration_s)
        x = np.full_like(tau, self.center_m)
        v = np.zeros_like(tau)
        for t0, dv, d in self.transitions():
            s = (tau - t0) / d
            v += dv * _w(s)
            x += dv * d * _w_integral(s)
        return x, v

    def control(self, tau: np.ndarray) -> np.ndarray | None:
        return None if self.current_A is None else np.full_like(tau, self.current_A)

    def cycle_windows(self) -> list[tuple[int, float, float]]:
        """(1-based index, start, end) of each full cycle, relative to the segment start."""
        t1 = self.first_reversal_s + 0.5 * self.reversal_s
        T = self.period_s
        return [(k + 1, t1 + k * T, t1 + (k + 1) * T) for k in range(self.cycles)]

    def annotate(self, segment: int, t0: float) -> tuple[list[Cycle], list[Phase]]:
        wins = self.cycle_windows()
        cycles = [
            Cycle(
                segment=segment,
                index=k,
                t_start=t0 + a,
                t_end=t0 + b,
                amplitude_m=self.amplitude_m,
                frequency_Hz=1.0 / self.period_s,
                nominal_velocity_m_s=self.speed_m_s,
                evaluated=k in self.evaluate,
                current_A=self.current_A,
            )
            for k, a, b in wins
        ]
        info = {
            "amplitude_m": self.amplitude_m,
            "speed_m_s": self.speed_m_s,
            "reversal_s": self.reversal_s,
            "period_s": self.period_s,
            "center_m": self.center_m,
            "cycles": self.cycles,
            "steady_start_s": t0 + wins[0][1],
            "steady_end_s": t0 + wins[-1][2],
        }
        return cycles, [Phase("triangle", segment, t0, t0 + self.duration_s, info)]


def triangle_protocol(
    amplitude: float = 0.040,
    speed: float = 0.1,
    cycles: int = 3,
    reversal: float = 0.05,
    evaluate: int | None = None,
    center: float = 0.0,
    sample_rate: float = 1000.0,
    current: float | None = None,
    bypass_1: float | str | None = None,
    bypass_2: float | str | None = None,
    bypass_switch: float | None = None,
) -> Protocol:
    """The triangle protocol (one speed).

    Args:
        amplitude: stroke amplitude, m.
        speed: constant speed of the strokes, m/s.
        cycles: full cycles.
        reversal: duration of each rounded reversal, s.
        evaluate: the cycle analysed (1-based); default the last.
        center: mid-stroke position, m.
        sample_rate: samples per second, Hz.
        current: valve current, A (adjustable dampers; valve 3 of the hydropneumatic
            unit), or None.
        bypass_1, bypass_2: commands of the control channels ``bypass_1``/``bypass_2``
            (hydropneumatic bypass valves: 1 or "open" low damping, 0 or "closed" high),
            or None to leave a channel at the model's default.
        bypass_switch: time after the start, s, at which the bypass commands take
            effect; before it the opposite commands (``1 - command``) hold. None: the
            commands hold from the start.
    """
    ev = cycles if evaluate is None else evaluate
    problems = []
    commands = valve_commands(problems, bypass_1=bypass_1, bypass_2=bypass_2)
    if bypass_switch is not None:
        if not commands:
            problems.append(
                "protocol.bypass_switch: needs a bypass_1 or bypass_2 command to switch to"
            )
        if not (math.isfinite(bypass_switch) and bypass_switch > 0):
            problems.append(f"protocol.bypass_switch: {bypass_switch} s must be > 0")
    if int(cycles) == cycles and cycles >= 1 and (int(ev) != ev or not 1 <= ev <= cycles):
        problems.append(
            f"protocol.evaluate: {ev} must be a whole number from 1 to cycles ({cycles})"
        )
    if not (math.isfinite(sample_rate) and sample_rate > 0):
        problems.append(f"protocol.sample_rate: {sample_rate} Hz must be > 0")
    elif math.isfinite(reversal) and reversal > 0 and sample_rate * reversal < 10:
        problems.append(
            f"protocol.sample_rate: {sample_rate} Hz gives {sample_rate * reversal:.1f} samples "
            f"per reversal of {reversal} s; at least 10 are needed (>= {10 / reversal:g} Hz)"
        )
    if problems:
        raise ProtocolError("\n".join(problems))
    if bypass_switch is None:
        controls = tuple((name, 0.0, c) for name, c in commands.items())
    else:
        controls = tuple(
            entry
            for name, c in commands.items()
            for entry in ((name, 0.0, 1.0 - c), (name, float(bypass_switch), c))
        )
    seg = TriangleSegment(
        amplitude_m=float(amplitude),
        speed_m_s=float(speed),
        cycles=int(cycles),
        reversal_s=float(reversal),
        evaluate=(int(ev),),
        center_m=float(center),
        current_A=current,
        controls=controls,
    )
    if bypass_switch is not None and bypass_switch >= seg.duration_s:
        raise ProtocolError(
            f"protocol.bypass_switch: {bypass_switch} s must be before the end of the test "
            f"({seg.duration_s:.4g} s)"
        )
    return Protocol(
        name="triangle",
        segments=(seg,),
        sample_rate_Hz=float(sample_rate),
        parameters={
            "amplitude_m": float(amplitude),
            "speed_m_s": float(speed),
            "cycles": int(cycles),
            "reversal_s": float(reversal),
            "evaluate": int(ev),
            "center_m": float(center),
            "sample_rate_Hz": float(sample_rate),
            "current_A": current,
            "bypass_1": commands.get("bypass_1"),
            "bypass_2": commands.get("bypass_2"),
            "bypass_switch_s": None if bypass_switch is None else float(bypass_switch),
        },
    )


# --- Analysis: force against displacement at constant speed ---------------------------


@dataclass(frozen=True)
class Leg:
    """The constant-speed samples of one stroke of one cycle."""

    direction: str
    cycle: int
    segment: int
    displacement_m: np.ndarray = field(repr=False)
    velocity_m_s: np.ndarray = field(repr=False)
    force_N: np.ndarray = field(repr=False)
    #: Speed from the slope of x(t) over the leg (signed), m/s.
    speed_m_s: float = math.nan


@dataclass(frozen=True)
class DirectionFit:
    """One direction's constant-speed force: mean, spread and the line ``F_c + k (x - c)``."""

    direction: str
    legs: int
    samples: int
    mean_speed_m_s: float
    mean_force_N: float
    force_std_N: float
    stiffness_N_m: float
    force_at_center_N: float
    center_m: float
    x_min_m: float
    x_max_m: float

    def to_summary(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class ConstantSpeedResult:
    """Force against displacement at constant speed, per direction (triangle test)."""

    damper: str
    protocol: str
    legs: tuple[Leg, ...]
    directions: tuple[DirectionFit, ...]
    name: str = "constant_speed"

    def direction(self, name: str) -> DirectionFit:
        for d in self.directions:
            if d.direction == name:
                return d
        raise KeyError(
            f"no '{name}' legs; the result has: {[d.direction for d in self.directions]}"
        )

    @property
    def damping_force_difference_N(self) -> float:
        """``F_c,reb - F_c,comp`` = ``F_d(V) - F_d(-V)``, N."""
        return (
            self.direction("rebound").force_at_center_N
            - self.direction("compression").force_at_center_N
        )

    @property
    def position_force_at_center_N(self) -> float:
        """``(F_c,reb + F_c,comp) / 2``: the position-dependent (gas) force at mid-stroke
        for a damper symmetric in speed, N."""
        return 0.5 * (
            self.direction("rebound").force_at_center_N
            + self.direction("compression").force_at_center_N
        )

    def to_frame(self):  # -> pandas.DataFrame
        """One row per direction."""
        import pandas as pd

        return pd.DataFrame([d.to_summary() for d in self.directions])

    def to_summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "damper": self.damper,
            "protocol": self.protocol,
            "directions": [d.to_summary() for d in self.directions],
        }
        names = {d.direction for d in self.directions}
        if names == {"rebound", "compression"}:
            out["damping_force_difference_N"] = self.damping_force_difference_N
            out["position_force_at_center_N"] = self.position_force_at_center_N
        return out

    def figures(self) -> dict[str, Any]:
        from damperlab.plots.continuous import plot_constant_speed

        return {"constant_speed_force_displacement.png": plot_constant_speed(self)}


def _leg_slices(record: TestRecord, c: Cycle, margin: float) -> list[tuple[str, slice]]:
    """Index slices of the rising and falling constant-speed parts of cycle ``c``: the
    samples within the central ``1 - 2 margin`` of the stroke on each half."""
    sl = record.window(c.t_start, c.t_end)
    x = record.displacement[sl]
    if x.size < 8:
        return []
    i_peak = int(np.argmax(x))
    lo = 0.5 * (x[0] + x[-1])
    hi = float(x[i_peak])
    span = hi - lo
    a, b = lo + margin * span, hi - margin * span
    out = []
    for direction, part, offset in (
        ("rebound", x[: i_peak + 1], 0),
        ("compression", x[i_peak:], i_peak),
    ):
        inside = np.flatnonzero((part >= a) & (part <= b))
        if inside.size >= 4:
            out.append(
                (
                    direction,
                    slice(sl.start + offset + inside[0], sl.start + offset + inside[-1] + 1),
                )
            )
    return out


def constant_speed(
    record: TestRecord, cycles: list[Cycle] | None = None, margin: float | None = None
) -> ConstantSpeedResult:
    """Constant-speed force of the evaluated cycles (or of ``cycles``), per direction.

    Args:
        margin: fraction of the stroke left out at each end (the reversals); default
            from the triangle phase (``V t_r / π`` over the stroke, plus 2 %), else 0.1.
    """
    if cycles is None:
        cycles = record.evaluated_cycles()
    if not cycles:
        raise ValueError(
            "constant-speed analysis needs the cycles of a triangle test (from the protocol, "
            "or found by the triangle segmenter); the record has none evaluated"
        )
    if margin is None:
        margin = 0.1
        for p in record.phases:
            if p.kind == "triangle" and {"speed_m_s", "reversal_s", "amplitude_m"} <= set(p.info):
                over = p.info["speed_m_s"] * p.info["reversal_s"] / math.pi
                margin = max(margin, over / (2 * p.info["amplitude_m"]) + 0.02)
    if not 0 <= margin < 0.5:
        raise ValueError(f"margin: {margin} must be in [0, 0.5)")
    t, x, v, f = record.time, record.displacement, record.velocity, record.force
    legs: list[Leg] = []
    for c in cycles:
        for direction, sl in _leg_slices(record, c, margin):
            speed = float(np.polyfit(t[sl] - t[sl].mean(), x[sl], 1)[0])
            legs.append(Leg(direction, c.index, c.segment, x[sl], v[sl], f[sl], speed))
    fits = []
    for direction in ("rebound", "compression"):
        ls = [leg for leg in legs if leg.direction == direction]
        if not ls:
            continue
        xx = np.concatenate([leg.displacement_m for leg in ls])
        ff = np.concatenate([leg.force_N for leg in ls])
        center = 0.5 * (float(xx.min()) + float(xx.max()))
        k, fc = np.polyfit(xx - center, ff, 1)
        fits.append(
            DirectionFit(
                direction=direction,
                legs=len(ls),
                samples=int(ff.size),
                mean_speed_m_s=float(np.mean([leg.speed_m_s for leg in ls])),
                mean_force_N=float(np.mean(ff)),
                force_std_N=float(np.std(ff)),
                stiffness_N_m=float(k),
                force_at_center_N=float(fc),
                center_m=center,
                x_min_m=float(xx.min()),
                x_max_m=float(xx.max()),
            )
        )
    return ConstantSpeedResult(
        damper=str(record.metadata.get("damper", "")),
        protocol=str(record.metadata.get("protocol", "")),
        legs=tuple(legs),
        directions=tuple(fits),
    )


# --- Protocol unit ---------------------------------------------------------------------


def find_triangle_cycles(
    record: TestRecord, *, evaluate: int | None = None, nominal_speed: float | None = None
) -> Segmentation:
    """Triangle segments and their steady cycles: the segmenter of
    :mod:`damperlab.protocols.sine_segmenter` with the triangle shape (shape factor
    0.9-1.35); each cycle's nominal velocity is its measured leg speed, or
    ``nominal_speed`` when within 10 % of it."""
    found = find_segments(record.time, record.displacement, shape=TRIANGLE_SHAPE)
    cycles: list[Cycle] = []
    phases: list[Phase] = []
    warnings = list(found.warnings)
    for s, seg in enumerate(found.segments):
        n = len(seg.steady)
        ev = n if evaluate is None else int(evaluate)
        if ev > n:
            warnings.append(
                f"segment {s} has {n} steady cycle(s), fewer than the evaluated cycle {ev}: "
                "the last is evaluated"
            )
            ev = n
        speeds = []
        for k, c in enumerate(seg.steady, start=1):
            speed = 0.5 * (abs(c.rise_speed_m_s) + abs(c.fall_speed_m_s))
            speeds.append(speed)
            if nominal_speed is not None:
                speed = match_nominal(speed, [nominal_speed])
            cycles.append(
                Cycle(
                    segment=s,
                    index=k,
                    t_start=c.t_start,
                    t_end=c.t_end,
                    amplitude_m=c.amplitude_m,
                    frequency_Hz=c.frequency_Hz,
                    nominal_velocity_m_s=speed,
                    evaluated=k == ev,
                    current_A=channel_mean(record, "current", c.t_start, c.t_end),
                )
            )
        phases.append(
            Phase(
                "triangle",
                s,
                seg.t_start,
                seg.t_end,
                {
                    "amplitude_m": seg.amplitude_m,
                    "speed_m_s": float(np.mean(speeds)),
                    "period_s": 1.0 / seg.frequency_Hz,
                    "center_m": seg.center_m,
                    "cycles": n,
                    "steady_start_s": seg.steady[0].t_start,
                    "steady_end_s": seg.steady[-1].t_end,
                },
            )
        )
    phases += [Phase("hold", -1, a, b, {"position_m": p}) for a, b, p in found.holds]
    phases.sort(key=lambda p: p.t_start)
    return Segmentation(cycles=cycles, phases=phases, warnings=warnings)


class TriangleUnit(ProtocolUnit):
    """Triangular displacement at constant speed: force against displacement."""

    name = "triangle"
    description = "Triangular displacement at constant speed (seed 003): force vs displacement"
    options: Mapping[str, Option] = {
        "amplitude_m": Option(0.040, "m", "stroke amplitude"),
        "speed_m_s": Option(0.1, "m/s", "constant speed of the strokes"),
        "cycles": Option(3, "", "full cycles"),
        "reversal_s": Option(0.05, "s", "duration of each rounded (raised-cosine) reversal"),
        "evaluate": Option(None, "", "cycle analysed (1-based); default the last"),
        "center_m": Option(0.0, "m", "mid-stroke position"),
        "sample_rate_Hz": Option(1000.0, "Hz", "sample rate"),
        "current_A": Option(
            None, "A", "valve current of an adjustable damper (hydropneumatic: valve 3)"
        ),
        "bypass_1": Option(
            None,
            "",
            "hydropneumatic bypass valve 1 command: 1/open (low damping), 0/closed (high); "
            "none: the sheet's setting",
        ),
        "bypass_2": Option(None, "", "hydropneumatic bypass valve 2 command, as bypass_1"),
        "bypass_switch_s": Option(
            None,
            "s",
            "time at which the bypass commands take effect (before it: the opposite ones)",
        ),
    }

    def generate(
        self, options: Mapping[str, Any] | None = None, rig: RigLimits | None = None
    ) -> Protocol:
        o = self.resolve_options(options)
        protocol = triangle_protocol(
            amplitude=o["amplitude_m"],
            speed=o["speed_m_s"],
            cycles=o["cycles"],
            reversal=o["reversal_s"],
            evaluate=o["evaluate"],
            center=o["center_m"],
            sample_rate=o["sample_rate_Hz"],
            current=o["current_A"],
            bypass_1=o["bypass_1"],
            bypass_2=o["bypass_2"],
            bypass_switch=o["bypass_switch_s"],
        )
        protocol.check(rig)
        return protocol

    def segment(self, record: TestRecord) -> Segmentation:
        params = record.metadata.get("protocol_parameters") or {}
        mine = record.metadata.get("protocol") == self.name
        return find_triangle_cycles(
            record,
            evaluate=params.get("evaluate") if mine else None,
            nominal_speed=params.get("speed_m_s") if mine else None,
        )

    def analyse(self, record: TestRecord) -> list[AnalysisResult]:
        from damperlab.analysis.continuous import continuous

        record = with_velocity(record)
        return [constant_speed(record), continuous(record)]

    def detect(self, record: TestRecord) -> float:
        """Share of the record's time covered by steady triangle cycles."""
        found = find_segments(record.time, record.displacement, shape=TRIANGLE_SHAPE)
        span = float(record.time[-1] - record.time[0]) if len(record) > 1 else 0.0
        covered = sum(c.period_s for s in found.segments for c in s.steady)
        return min(1.0, 1.5 * covered / span) if span > 0 else 0.0
