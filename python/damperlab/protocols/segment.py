"""Protocol segments: the pieces a test is made of.

A segment knows its duration, where it starts and ends (at rest), the motion
``x(τ), v(τ)`` over its own time ``τ`` (and optionally a valve current ``u(τ)`` and
commands of further control channels by name, such as the bypass valves of the
hydropneumatic unit, see :mod:`damperlab.control_channels`), and the cycles and
phases it holds, which it reports to the record so that the
analyses know where to look. Consecutive segments must meet at the same position
at rest, so a rig driven by the sequence never jumps (checked by
:class:`~damperlab.protocols.protocol.Protocol`).

New protocols add segment kinds by subclassing :class:`Segment`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from damperlab.record import Cycle, Phase

#: Commands of further control channels: ``(channel name, from τ in s, value)``
#: entries; a channel holds each value from its time on, e.g.
#: ``(("bypass_1", 0.0, 0.0), ("bypass_1", 2.5, 1.0))`` closes bypass valve 1 from the
#: segment start and opens it 2.5 s later. Before a channel's first entry the segment
#: does not command it (the protocol holds the previous segment's value).
ControlCommands = tuple[tuple[str, float, float], ...]


def control_commands(
    commands: Mapping[str, float | None] | None = None, since: float = 0.0
) -> ControlCommands:
    """:data:`ControlCommands` setting each channel of ``commands`` (None: not set)
    from ``since`` on."""
    return tuple(
        (str(name), float(since), float(value))
        for name, value in (commands or {}).items()
        if value is not None
    )


def valve_command(name: str, value: float | str) -> float:
    """A valve command from a number or ``"open"`` (1) / ``"closed"`` (0); a valve
    opens when its command is above 0.5. Raises ``ValueError`` naming ``name``."""
    if isinstance(value, str):
        word = value.strip().lower()
        if word in ("open", "closed"):
            return 1.0 if word == "open" else 0.0
        try:
            value = float(word)
        except ValueError:
            raise ValueError(f"{name}: '{value}' must be a number or one of open, closed") from None
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name}: {value} must be a finite number or one of open, closed")
    return v


def valve_commands(problems: list[str], **values: float | str | None) -> dict[str, float]:
    """The valve commands of ``values`` (channel name: command, None for not given)
    by :func:`valve_command`, named ``protocol.<channel>``; a bad one is appended to
    ``problems`` and left out."""
    commands: dict[str, float] = {}
    for name, value in values.items():
        if value is not None:
            try:
                commands[name] = valve_command(f"protocol.{name}", value)
            except ValueError as e:
                problems.append(str(e))
    return commands


def commanded_channels(commands: ControlCommands, tau: np.ndarray) -> dict[str, np.ndarray]:
    """The channels of ``commands`` at ``tau``: each entry's value from its time on,
    nan (not commanded) before the channel's first entry."""
    tau = np.asarray(tau, dtype=float)
    out: dict[str, np.ndarray] = {}
    for name in dict.fromkeys(c[0] for c in commands):
        values = np.full(tau.shape, np.nan)
        for t0, value in sorted((t0, value) for n, t0, value in commands if n == name):
            values[tau >= t0] = value
        out[name] = values
    return out


def raised_cosine(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``w(s) = (1 - cos(π s)) / 2`` on [0, 1] and its derivative ``dw/ds``."""
    s = np.clip(s, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(math.pi * s)), 0.5 * math.pi * np.sin(math.pi * s)


class Segment(ABC):
    """A piece of a protocol, starting and ending at rest."""

    @property
    @abstractmethod
    def duration_s(self) -> float:
        """Length of the segment, s."""

    @property
    def start_position_m(self) -> float:
        return 0.0

    @property
    def end_position_m(self) -> float:
        return 0.0

    @abstractmethod
    def motion(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Displacement (m) and velocity (m/s) at times ``tau`` since the segment start."""

    def control(self, tau: np.ndarray) -> np.ndarray | None:
        """Valve current (A) at ``tau``, or None when the segment does not set it."""
        return None

    def extra_controls(self, tau: np.ndarray) -> dict[str, np.ndarray]:
        """Further control channels the segment commands, by name, at ``tau`` (e.g.
        ``{"bypass_1": ...}``; nan where it does not command a channel); ``{}`` when
        it sets none. Segments with a ``controls`` field (:data:`ControlCommands`)
        return those."""
        commands = getattr(self, "controls", ())
        return commanded_channels(commands, tau) if commands else {}

    def annotate(self, segment: int, t0: float) -> tuple[list[Cycle], list[Phase]]:
        """Cycles and phases of the segment, in record time (the segment starts at ``t0``)."""
        return [], [Phase("hold", segment, t0, t0 + self.duration_s, {})]

    def max_speed_m_s(self) -> float:
        """Largest speed of the segment (for rig limits)."""
        return 0.0

    def max_frequency_Hz(self) -> float:
        """Largest frequency of the segment (for rig limits)."""
        return 0.0


@dataclass(frozen=True)
class SineSegment(Segment):
    """``cycles`` full cycles of ``x = c - A cos(ωt)`` between envelope ramps.

    Each full cycle starts at the compression end (x = c - A) at rest, passes the
    rebound velocity peak ``+Aω`` at x = c, the rebound end x = c + A, and the
    compression velocity peak ``-Aω``. The ramps in and out last ``ramp_cycles``
    periods each; over a ramp the amplitude follows the raised cosine
    ``w(s) = (1 - cos(π s)) / 2``, which keeps x, v and the acceleration continuous
    with the rest at x = c before and after.
    """

    amplitude_m: float
    frequency_Hz: float
    cycles: int
    evaluate: tuple[int, ...]
    ramp_cycles: int = 1
    nominal_velocity_m_s: float = float("nan")
    center_m: float = 0.0
    current_A: float | None = None
    #: Commands of further control channels (see :data:`ControlCommands`).
    controls: ControlCommands = ()

    @property
    def period_s(self) -> float:
        return 1.0 / self.frequency_Hz

    @property
    def duration_s(self) -> float:
        return (self.cycles + 2 * self.ramp_cycles) * self.period_s

    @property
    def start_position_m(self) -> float:
        return self.center_m

    @property
    def end_position_m(self) -> float:
        return self.center_m

    def max_speed_m_s(self) -> float:
        return 2.0 * math.pi * self.frequency_Hz * self.amplitude_m

    def max_frequency_Hz(self) -> float:
        return self.frequency_Hz

    def cycle_windows(self) -> list[tuple[int, float, float]]:
        """(1-based index, start, end) of each full cycle, relative to the segment start."""
        T = self.period_s
        return [
            (k + 1, (self.ramp_cycles + k) * T, (self.ramp_cycles + k + 1) * T)
            for k in range(self.cycles)
        ]

    def motion(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        A, w = self.amplitude_m, 2.0 * math.pi * self.frequency_Hz
        tr = self.ramp_cycles * self.period_s
        t_end = self.duration_s
        env = np.ones_like(tau)
        denv = np.zeros_like(tau)
        if tr > 0:
            rin = tau < tr
            e, de = raised_cosine(tau[rin] / tr)
            env[rin], denv[rin] = e, de / tr
            rout = tau > t_end - tr
            e, de = raised_cosine((t_end - tau[rout]) / tr)
            env[rout], denv[rout] = e, -de / tr
        c, s_ = np.cos(w * tau), np.sin(w * tau)
        x = self.center_m - A * env * c
        v = -A * (denv * c - env * w * s_)
        return x, v

    def control(self, tau: np.ndarray) -> np.ndarray | None:
        return None if self.current_A is None else np.full_like(tau, self.current_A)

    def annotate(self, segment: int, t0: float) -> tuple[list[Cycle], list[Phase]]:
        cycles = [
            Cycle(
                segment=segment,
                index=idx,
                t_start=t0 + a,
                t_end=t0 + b,
                amplitude_m=self.amplitude_m,
                frequency_Hz=self.frequency_Hz,
                nominal_velocity_m_s=self.nominal_velocity_m_s,
                evaluated=idx in self.evaluate,
                current_A=self.current_A,
            )
            for idx, a, b in self.cycle_windows()
        ]
        info = {
            "amplitude_m": self.amplitude_m,
            "frequency_Hz": self.frequency_Hz,
            "center_m": self.center_m,
        }
        return cycles, [Phase("sine", segment, t0, t0 + self.duration_s, info)]


@dataclass(frozen=True)
class Hold(Segment):
    """Rest at ``position_m`` for ``duration_s``."""

    duration: float
    position_m: float = 0.0
    label: str = ""
    current_A: float | None = None
    #: Commands of further control channels (see :data:`ControlCommands`).
    controls: ControlCommands = ()

    @property
    def duration_s(self) -> float:
        return self.duration

    @property
    def start_position_m(self) -> float:
        return self.position_m

    @property
    def end_position_m(self) -> float:
        return self.position_m

    def motion(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.full_like(tau, self.position_m), np.zeros_like(tau)

    def control(self, tau: np.ndarray) -> np.ndarray | None:
        return None if self.current_A is None else np.full_like(tau, self.current_A)

    def annotate(self, segment: int, t0: float) -> tuple[list[Cycle], list[Phase]]:
        info = {"position_m": self.position_m}
        if self.label:
            info["label"] = self.label
        return [], [Phase("hold", segment, t0, t0 + self.duration, info)]


@dataclass(frozen=True)
class Ramp(Segment):
    """A move from ``start_m`` to ``end_m`` at constant ``speed_m_s``.

    The velocity rises from rest to the set speed, and falls back to rest, over
    ``accel_s`` each, along a raised cosine; so the constant-speed part lasts
    ``|end - start| / speed - accel_s`` and the whole ramp ``|end - start| / speed
    + accel_s``. ``info`` is copied into the ramp's phase.
    """

    start_m: float
    end_m: float
    speed_m_s: float
    accel_s: float = 0.0
    label: str = ""
    current_A: float | None = None
    #: Commands of further control channels (see :data:`ControlCommands`).
    controls: ControlCommands = ()

    def __post_init__(self) -> None:
        dist = abs(self.end_m - self.start_m)
        if not (self.speed_m_s > 0 and math.isfinite(self.speed_m_s)):
            raise ValueError(f"ramp speed: {self.speed_m_s} m/s must be > 0")
        if self.accel_s < 0 or (dist > 0 and self.accel_s > dist / self.speed_m_s):
            raise ValueError(
                f"ramp accel_s: {self.accel_s} s must be >= 0 and <= the travel time "
                f"{dist / self.speed_m_s:.4g} s"
            )

    @property
    def duration_s(self) -> float:
        return abs(self.end_m - self.start_m) / self.speed_m_s + self.accel_s

    @property
    def start_position_m(self) -> float:
        return self.start_m

    @property
    def end_position_m(self) -> float:
        return self.end_m

    @property
    def direction(self) -> str:
        return "extension" if self.end_m > self.start_m else "compression"

    def max_speed_m_s(self) -> float:
        return self.speed_m_s

    def motion(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        sign = 1.0 if self.end_m >= self.start_m else -1.0
        V, ta, T = self.speed_m_s, self.accel_s, self.duration_s
        tau = np.clip(tau, 0.0, T)
        if ta == 0:
            return self.start_m + sign * V * tau, np.full_like(tau, sign * V)

        # v = V w(τ/ta) rising, V on the plateau, V w((T-τ)/ta) falling;
        # x integrates it: ∫0^τ w(s/ta) ds = τ/2 - ta sin(πτ/ta) / (2π).
        def rise_integral(t: np.ndarray) -> np.ndarray:
            t = np.clip(t, 0.0, ta)
            return 0.5 * t - ta * np.sin(math.pi * t / ta) / (2 * math.pi)

        w_in, _ = raised_cosine(tau / ta)
        w_out, _ = raised_cosine((T - tau) / ta)
        v = V * np.minimum(w_in, w_out)
        dist_in = rise_integral(tau)
        plateau = np.clip(tau - ta, 0.0, T - 2 * ta)
        dist_out = np.where(tau > T - ta, 0.5 * ta - rise_integral(T - tau), 0.0)
        x = self.start_m + sign * V * (dist_in + plateau + dist_out)
        return x, sign * v

    def control(self, tau: np.ndarray) -> np.ndarray | None:
        return None if self.current_A is None else np.full_like(tau, self.current_A)

    def annotate(self, segment: int, t0: float) -> tuple[list[Cycle], list[Phase]]:
        info = {
            "speed_m_s": self.speed_m_s,
            "direction": self.direction,
            "start_m": self.start_m,
            "end_m": self.end_m,
            # The constant-speed part, in record time.
            "steady_start_s": t0 + self.accel_s,
            "steady_end_s": t0 + self.duration_s - self.accel_s,
        }
        if self.label:
            info["label"] = self.label
        return [], [Phase("ramp", segment, t0, t0 + self.duration_s, info)]


class CommandedSine(Segment):
    """Base of sine segments whose valve current a protocol commands cycle by cycle
    (current steps, step response): the motion is that of a :class:`SineSegment`
    with :attr:`full_cycles` cycles, and subclasses add the command.

    Subclasses are dataclasses with the fields ``amplitude_m``, ``frequency_Hz``,
    ``ramp_cycles`` and ``center_m``.
    """

    amplitude_m: float
    frequency_Hz: float
    ramp_cycles: int
    center_m: float

    @property
    @abstractmethod
    def full_cycles(self) -> int:
        """Number of full cycles between the ramps."""

    @property
    def sine(self) -> SineSegment:
        """The underlying sine (motion and cycle windows)."""
        return SineSegment(
            amplitude_m=self.amplitude_m,
            frequency_Hz=self.frequency_Hz,
            cycles=self.full_cycles,
            evaluate=(),
            ramp_cycles=self.ramp_cycles,
            nominal_velocity_m_s=2.0 * math.pi * self.frequency_Hz * self.amplitude_m,
            center_m=self.center_m,
        )

    @property
    def period_s(self) -> float:
        return 1.0 / self.frequency_Hz

    @property
    def duration_s(self) -> float:
        return self.sine.duration_s

    @property
    def start_position_m(self) -> float:
        return self.center_m

    @property
    def end_position_m(self) -> float:
        return self.center_m

    def max_speed_m_s(self) -> float:
        return self.sine.max_speed_m_s()

    def max_frequency_Hz(self) -> float:
        return self.frequency_Hz

    def motion(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.sine.motion(tau)
