"""The creep test (seed 000, "Creep Test").

"The input signal of this test is made by a ramp with speed equal to 10 mm/s,
starting from L_max position, compressing down to L_0%, L_50% and L_100% of the
component's range of use. Each compressing phase is followed by a 300 s holding
phase, where the creep of the system is evaluated."

The levels are read as the fraction of the range of use compressed from L_max:
``L_p = L_max - p·(L_max - L_min)``, so L_0% is L_max itself, L_50% mid-range and
L_100% the compressed end L_min. The damper is brought to L_max from ``start_m``
(the approach, at the test speed), then compressed step by step:

    ramp start_m → L_max, hold (the L_0% hold, after the approach)
    ramp → L_50%, hold;  ramp → L_100%, hold
    ramp → start_m (return)

each hold lasting ``hold_s``. A level equal to the current position is a hold
without a ramp. The analysis is :func:`damperlab.analysis.creep.creep`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

from damperlab.analysis.creep import CREEP_MIN_HOLD_S, creep
from damperlab.protocols.protocol import Protocol
from damperlab.protocols.ramp_segmenter import adjacent_holds, detect_ramps_and_holds, renumber
from damperlab.protocols.rig import RigLimits
from damperlab.protocols.segment import Hold, Ramp
from damperlab.protocols.travel import protocol_parameter, require_within_rig_stroke
from damperlab.protocols.unit import (
    AnalysisResult,
    Option,
    ProtocolUnit,
    Segmentation,
    number_list,
)
from damperlab.protocols.vda import ProtocolError
from damperlab.record import Phase, TestRecord

#: The creep levels of seed 000, fractions of the range of use compressed from L_max.
CREEP_LEVELS: tuple[float, ...] = (0.0, 0.5, 1.0)


def level_position(level: float, range_min_m: float, range_max_m: float) -> float:
    """``L_p = L_max - p·(L_max - L_min)``, m."""
    return range_max_m - level * (range_max_m - range_min_m)


class CreepUnit(ProtocolUnit):
    """Creep: 10 mm/s compressions to L_0%, L_50%, L_100% of the range of use, 300 s holds."""

    name: ClassVar[str] = "creep"
    description: ClassVar[str] = (
        "creep: 10 mm/s steps from L_max to L0/L50/L100 % of the range of use, 300 s holds; "
        "relaxation time constants"
    )
    options: ClassVar[Mapping[str, Option]] = {
        "range_min_m": Option(-0.065, "m", "compressed end of the range of use (L_min)"),
        "range_max_m": Option(0.065, "m", "extended end of the range of use (L_max)"),
        "levels": Option(CREEP_LEVELS, "", "levels, fractions of the range compressed from L_max"),
        "speed_m_s": Option(0.010, "m/s", "ramp speed"),
        "hold_s": Option(300.0, "s", "hold after each ramp"),
        "start_m": Option(0.0, "m", "position the test starts and ends at"),
        "accel_s": Option(0.2, "s", "raised-cosine acceleration (and braking) time of each ramp"),
        "min_hold_s": Option(CREEP_MIN_HOLD_S, "s", "shortest hold analysed (analysis)"),
        "sample_rate_Hz": Option(50.0, "Hz", "samples per second"),
    }

    def generate(
        self, options: Mapping[str, Any] | None = None, rig: RigLimits | None = None
    ) -> Protocol:
        o = self.resolve_options(options)
        lo, hi = float(o["range_min_m"]), float(o["range_max_m"])
        levels = number_list(o["levels"])
        v, hold, ta = float(o["speed_m_s"]), float(o["hold_s"]), float(o["accel_s"])
        start, fs = float(o["start_m"]), float(o["sample_rate_Hz"])
        problems = []
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            problems.append(f"creep.range_min_m: {lo} m must be < range_max_m ({hi} m)")
        if not levels:
            problems.append("creep.levels: [] must have at least 1 level")
        for i, p in enumerate(levels):
            if not (math.isfinite(p) and 0.0 <= p <= 1.0):
                problems.append(f"creep.levels[{i}]: {p} must be from 0 (L_max) to 1 (L_min)")
        if not (math.isfinite(v) and v > 0):
            problems.append(f"creep.speed_m_s: {v} m/s must be > 0")
        if not (math.isfinite(hold) and hold > 0):
            problems.append(f"creep.hold_s: {hold} s must be > 0")
        if not (math.isfinite(ta) and ta >= 0):
            problems.append(f"creep.accel_s: {ta} s must be >= 0")
        if not (math.isfinite(fs) and fs > 0):
            problems.append(f"creep.sample_rate_Hz: {fs} Hz must be > 0")
        if not math.isfinite(start):
            problems.append(f"creep.start_m: {start} m must be finite")
        if problems:
            raise ProtocolError("\n".join(problems))
        rig = rig or RigLimits()
        require_within_rig_stroke(self.name, "range of use", lo, hi, rig)
        require_within_rig_stroke(self.name, "start position", start, start, rig)

        def move(a: float, b: float, label: str) -> list:
            if abs(b - a) < 1e-12:
                return []
            return [Ramp(a, b, v, accel_s=min(ta, abs(b - a) / v), label=label)]

        segments: list = move(start, hi, "approach")
        here = hi
        for p in levels:
            target = level_position(p, lo, hi)
            label = f"L{p * 100:g}%"
            segments += move(here, target, f"to {label}")
            segments.append(Hold(hold, target, label=label))
            here = target
        segments += move(here, start, "return")
        params = {k: (list(levels) if k == "levels" else val) for k, val in o.items()}
        protocol = Protocol(self.name, tuple(segments), fs, parameters=params)
        protocol.check(rig)
        return protocol

    def segment(self, record: TestRecord) -> Segmentation:
        det = detect_ramps_and_holds(record)
        warnings = list(det.warnings)
        if not det.ramps:
            warnings.append("no constant-speed ramp found: the record is not a creep test")
            return Segmentation(warnings=warnings)
        holds = adjacent_holds(det.phases, det.ramps)
        if not holds:
            warnings.append("no hold next to a ramp: nothing to evaluate creep on")
        phases: list[Phase] = renumber(det.ramps + holds)
        return Segmentation(phases=phases, warnings=warnings)

    def analyse(self, record: TestRecord) -> list[AnalysisResult]:
        return [creep(record, float(protocol_parameter(record, "min_hold_s", CREEP_MIN_HOLD_S)))]

    def detect(self, record: TestRecord) -> float:
        """High when long holds (>= 60 s) follow ramps and fill most of the record."""
        try:
            det = detect_ramps_and_holds(record)
        except ValueError:
            return 0.0
        if not det.ramps:
            return 0.0
        long_holds = [
            h for h in adjacent_holds(det.phases, det.ramps) if h.t_end - h.t_start >= 60.0
        ]
        if not long_holds:
            return 0.0
        held = sum(h.t_end - h.t_start for h in long_holds)
        return min(1.0, held / max(det.duration_s, 1e-9) / 0.7)
