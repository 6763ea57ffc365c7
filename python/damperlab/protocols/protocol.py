"""A protocol is data: a sequence of segments sampled at a stated rate.

:meth:`Protocol.generate` turns it into the drive signals x(t), v(t) (and the
valve current u(t) when a segment sets one, and further control channels by name
when segments command them) plus the cycles and phases of the test, which the
virtual bench and the analyses use. :meth:`Protocol.check` verifies that segments
meet at rest and that the drive fits the rig limits.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from damperlab.protocols.rig import RigLimitError, RigLimits
from damperlab.protocols.segment import Hold, Segment, SineSegment
from damperlab.record import Cycle, Phase


@dataclass(frozen=True)
class Drive:
    """Sampled drive signals of a protocol, its cycles and phases."""

    time: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    control: np.ndarray | None
    cycles: list[Cycle]
    phases: list[Phase]
    #: Index ranges of each segment's samples; consecutive segments share their
    #: boundary sample, so a stateful simulation can be carried from one to the next.
    segment_slices: list[slice]
    #: Further control channels by name (see :mod:`damperlab.control_channels`),
    #: e.g. bypass valve commands; a model's channel not given here holds its default.
    extra_controls: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass(frozen=True)
class Protocol:
    """A named sequence of segments and the sample rate to generate it at."""

    name: str
    segments: tuple[Segment, ...]
    sample_rate_Hz: float
    parameters: dict[str, Any] = field(default_factory=dict)
    #: Combinations the generator skipped (e.g. beyond the rig limits), as text.
    skipped: tuple[str, ...] = ()

    @property
    def duration_s(self) -> float:
        return float(sum(s.duration_s for s in self.segments))

    def check(self, rig: RigLimits | None = None) -> None:
        """Raises :class:`RigLimitError` if segments do not meet, or the rig cannot run it."""
        problems = []
        for k in range(1, len(self.segments)):
            a, b = self.segments[k - 1], self.segments[k]
            if abs(a.end_position_m - b.start_position_m) > 1e-9:
                problems.append(
                    f"segment {k} starts at {b.start_position_m * 1e3:.3f} mm but segment {k - 1} "
                    f"ends at {a.end_position_m * 1e3:.3f} mm: the rig would jump"
                )
        if rig is not None and self.segments:
            drive = self.generate(check=False)
            problems += rig.violations(
                float(drive.displacement.min()),
                float(drive.displacement.max()),
                max(s.max_speed_m_s() for s in self.segments),
                max(s.max_frequency_Hz() for s in self.segments),
            )
        for s in self.segments:
            f = s.max_frequency_Hz()
            if f > 0 and self.sample_rate_Hz < 20 * f:
                problems.append(
                    f"sample rate {self.sample_rate_Hz:g} Hz gives fewer than 20 samples per "
                    f"cycle at {f:.3f} Hz (needs >= {20 * f:.1f} Hz)"
                )
                break
        if problems:
            raise RigLimitError(f"protocol '{self.name}': " + "; ".join(problems))

    def generate(self, check: bool = True) -> Drive:
        """The drive signals on the uniform grid ``t = k / sample_rate``."""
        if check:
            self.check()
        fs = self.sample_rate_Hz
        # One sample at or after the end, so the record ends at rest.
        n = int(np.ceil(self.duration_s * fs - 1e-9)) + 1
        t = np.arange(n) / fs
        x = np.zeros(n)
        v = np.zeros(n)
        u = np.full(n, np.nan)
        extra: dict[str, np.ndarray] = {}
        cycles: list[Cycle] = []
        phases: list[Phase] = []
        slices: list[slice] = []
        t0 = 0.0
        for k, seg in enumerate(self.segments):
            t1 = t0 + seg.duration_s
            i0 = int(np.searchsorted(t, t0, side="left"))
            i1 = int(np.searchsorted(t, t1, side="right"))
            if i0 < i1:
                tau = t[i0:i1] - t0
                xs, vs = seg.motion(tau)
                x[i0:i1] = xs
                v[i0:i1] = vs
                us = seg.control(tau)
                if us is not None:
                    u[i0:i1] = us
                for name, values in seg.extra_controls(tau).items():
                    column = extra.setdefault(name, np.full(n, np.nan))
                    set_ = np.isfinite(values)
                    column[i0:i1][set_] = values[set_]
            slices.append(slice(max(i0 - 1, 0) if k else i0, i1))
            c, p = seg.annotate(k, t0)
            cycles += c
            phases += p
            t0 = t1
        if self.segments:
            tail = t > t0
            x[tail] = self.segments[-1].end_position_m
            v[tail] = 0.0
            slices[-1] = slice(slices[-1].start, n)
        control: np.ndarray | None = None
        if np.isfinite(u).any():
            # Segments that set no current keep the last one set (0 before the first).
            idx = np.where(np.isfinite(u), np.arange(n), 0)
            np.maximum.accumulate(idx, out=idx)
            control = np.where(np.isfinite(u[idx]), u[idx], 0.0)
        extra_controls = {
            name: _hold_last(values) for name, values in extra.items() if np.isfinite(values).any()
        }
        return Drive(t, x, v, control, cycles, phases, slices, extra_controls)


def _hold_last(values: np.ndarray) -> np.ndarray:
    """``values`` with each gap (nan: a segment that does not command the channel)
    holding the last value set, and the samples before the first set value
    holding that first value."""
    n = values.size
    ok = np.isfinite(values)
    idx = np.where(ok, np.arange(n), 0)
    np.maximum.accumulate(idx, out=idx)
    first = int(np.argmax(ok))
    idx[:first] = first
    return values[idx]


__all__ = ["Drive", "Hold", "Protocol", "SineSegment"]
