"""The GFBA test: gas force, friction and break-away force (seed 000, "GFBA (Gas-,
Friction and Break Away Force) Test").

"The component is set to L_max and then four compressions and extensions are
performed ... a cycle of four different ramps with speeds 0.7, 1, 2 and 5 mm/s. At
the end of each ramp cycle there is a holding phase of 30 seconds, to evaluate any
eventual creep of the system. The test is repeated 4 times." Over the whole range
of use ``[L_min, L_max]`` (from the travel check):

    ramp start_m → L_max (approach) → rest hold_s
    repeat ``repeats`` times, for each speed in ``speeds_m_s``:
        compress L_max → L_min at the speed → rest hold_s
        extend   L_min → L_max at the speed → rest hold_s
    ramp L_max → start_m (return)

Each ramp accelerates and brakes along a raised cosine over ``accel_s``. The
analysis is :func:`damperlab.analysis.gas_friction.gas_friction`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

from damperlab.analysis.gas_friction import (
    BREAKAWAY_TRAVEL_M,
    GFBA_BIN_WIDTH_M,
    gas_friction,
)
from damperlab.protocols.protocol import Protocol
from damperlab.protocols.ramp_segmenter import (
    adjacent_holds,
    detect_ramps_and_holds,
    renumber,
    speed_groups,
)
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

#: The GFBA ramp speeds of seed 000, m/s.
GFBA_SPEEDS: tuple[float, ...] = (0.0007, 0.001, 0.002, 0.005)

#: A detected ramp is a test ramp when it covers this fraction of the longest ramp.
_FULL_RAMP_FRACTION = 0.75


class GfbaUnit(ProtocolUnit):
    """GFBA: slow ramps over the range of use at four speeds, with holds."""

    name: ClassVar[str] = "gfba"
    description: ClassVar[str] = (
        "GFBA: ramps at 0.7, 1, 2, 5 mm/s over the range of use with 30 s holds; gas force, "
        "friction, break-away force"
    )
    options: ClassVar[Mapping[str, Option]] = {
        "range_min_m": Option(-0.065, "m", "compressed end of the range of use (L_min)"),
        "range_max_m": Option(0.065, "m", "extended end of the range of use (L_max)"),
        "speeds_m_s": Option(GFBA_SPEEDS, "m/s", "ramp speeds, in the order run"),
        "hold_s": Option(30.0, "s", "rest at the end of each ramp"),
        "repeats": Option(4, "", "times the cycle of speeds is run"),
        "start_m": Option(0.0, "m", "position the test starts and ends at"),
        "approach_speed_m_s": Option(0.005, "m/s", "speed of the moves to and from L_max"),
        "accel_s": Option(0.5, "s", "raised-cosine acceleration (and braking) time of each ramp"),
        "bin_width_m": Option(GFBA_BIN_WIDTH_M, "m", "position bin of the gas force (analysis)"),
        "breakaway_travel_m": Option(
            BREAKAWAY_TRAVEL_M,
            "m",
            "travel after a hold searched for the break-away peak (analysis)",
        ),
        "sample_rate_Hz": Option(100.0, "Hz", "samples per second"),
    }

    def generate(
        self, options: Mapping[str, Any] | None = None, rig: RigLimits | None = None
    ) -> Protocol:
        o = self.resolve_options(options)
        lo, hi = float(o["range_min_m"]), float(o["range_max_m"])
        speeds = number_list(o["speeds_m_s"])
        hold, ta, fs = float(o["hold_s"]), float(o["accel_s"]), float(o["sample_rate_Hz"])
        start, v_app = float(o["start_m"]), float(o["approach_speed_m_s"])
        repeats = o["repeats"]
        problems = []
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            problems.append(f"gfba.range_min_m: {lo} m must be < range_max_m ({hi} m)")
        if not speeds:
            problems.append("gfba.speeds_m_s: [] must have at least 1 speed")
        for i, s in enumerate(speeds):
            if not (math.isfinite(s) and s > 0):
                problems.append(f"gfba.speeds_m_s[{i}]: {s} m/s must be > 0")
        if not (math.isfinite(v_app) and v_app > 0):
            problems.append(f"gfba.approach_speed_m_s: {v_app} m/s must be > 0")
        if not (math.isfinite(hold) and hold >= 0):
            problems.append(f"gfba.hold_s: {hold} s must be >= 0")
        if isinstance(repeats, bool) or int(repeats) != repeats or repeats < 1:
            problems.append(f"gfba.repeats: {repeats} must be a whole number >= 1")
        if not (math.isfinite(ta) and ta >= 0):
            problems.append(f"gfba.accel_s: {ta} s must be >= 0")
        if not (math.isfinite(fs) and fs > 0):
            problems.append(f"gfba.sample_rate_Hz: {fs} Hz must be > 0")
        if not math.isfinite(start):
            problems.append(f"gfba.start_m: {start} m must be finite")
        if problems:
            raise ProtocolError("\n".join(problems))
        rig = rig or RigLimits()
        require_within_rig_stroke(self.name, "range of use", lo, hi, rig)
        require_within_rig_stroke(self.name, "start position", start, start, rig)
        fastest = max(speeds)
        if ta > (hi - lo) / fastest:
            raise ProtocolError(
                f"gfba.accel_s: {ta} s must be <= the ramp time at {fastest * 1e3:g} mm/s, "
                f"{(hi - lo) / fastest:.4g} s"
            )
        segments: list = []
        if start != hi:
            t_app = min(ta, abs(hi - start) / v_app)
            segments.append(Ramp(start, hi, v_app, accel_s=t_app, label="approach"))
        if hold > 0:
            segments.append(Hold(hold, hi, label="settle"))
        for _r in range(int(repeats)):
            for s in speeds:
                for a, b in ((hi, lo), (lo, hi)):
                    segments.append(Ramp(a, b, s, accel_s=ta, label="test"))
                    if hold > 0:
                        segments.append(Hold(hold, b, label="hold"))
        if start != hi:
            t_app = min(ta, abs(hi - start) / v_app)
            segments.append(Ramp(hi, start, v_app, accel_s=t_app, label="return"))
        params = {k: (list(number_list(v)) if k == "speeds_m_s" else v) for k, v in o.items()}
        protocol = Protocol(self.name, tuple(segments), fs, parameters=params)
        protocol.check(rig)
        return protocol

    def segment(self, record: TestRecord) -> Segmentation:
        det = detect_ramps_and_holds(record)
        warnings = list(det.warnings)
        if not det.ramps:
            warnings.append("no constant-speed ramp found: the record is not a GFBA test")
            return Segmentation(warnings=warnings)
        longest = max(p.info["travel_m"] for p in det.ramps)
        phases: list[Phase] = []
        test = []
        for p in det.ramps:
            is_test = p.info["travel_m"] >= _FULL_RAMP_FRACTION * longest
            label = "test" if is_test else ("approach" if not test else "return")
            q = Phase(p.kind, p.segment, p.t_start, p.t_end, {**p.info, "label": label})
            phases.append(q)
            if is_test:
                test.append(q)
        phases += adjacent_holds(det.phases, phases)
        groups = speed_groups([p.info["speed_m_s"] for p in test])
        counts = [groups.count(g) for g in sorted(set(groups))]
        if len(set(counts)) > 1:
            warnings.append(
                f"the speeds found were run unequal numbers of times ({counts} ramps per speed)"
            )
        for g, c in zip(sorted(set(groups)), counts, strict=True):
            if c % 2:
                warnings.append(
                    f"speed group {g} has {c} ramps: a compression or extension is missing"
                )
        return Segmentation(phases=renumber(phases), warnings=warnings)

    def analyse(self, record: TestRecord) -> list[AnalysisResult]:
        return [
            gas_friction(
                record,
                bin_width_m=float(protocol_parameter(record, "bin_width_m", GFBA_BIN_WIDTH_M)),
                breakaway_travel_m=float(
                    protocol_parameter(record, "breakaway_travel_m", BREAKAWAY_TRAVEL_M)
                ),
            )
        ]

    def detect(self, record: TestRecord) -> float:
        """High when full-range ramps at three or more slow speeds, both ways, fill the record."""
        try:
            det = detect_ramps_and_holds(record)
        except ValueError:
            return 0.0
        if not det.ramps:
            return 0.0
        longest = max(p.info["travel_m"] for p in det.ramps)
        test = [p for p in det.ramps if p.info["travel_m"] >= _FULL_RAMP_FRACTION * longest]
        speeds = [p.info["speed_m_s"] for p in test]
        n_groups = len(set(speed_groups(speeds)))
        both = {p.info["direction"] for p in test} == {"compression", "extension"}
        if not both or max(speeds) > 0.05 or n_groups < 2:
            return 0.0
        return min(1.0, det.covered_fraction()) * min(1.0, n_groups / 3.0)
