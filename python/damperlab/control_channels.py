"""A model's control channels beyond the first, and the arrays that feed them.

Channel 0 of a model is the record's ``current`` channel (the valve command of
adjustable dampers, valve 3 of the hydropneumatic unit). Further channels (e.g.
the hydropneumatic unit's bypass valve commands) are read by name from a record
or a protocol's drive; one that is not given holds the channel's default for the
whole run.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from damperlab import _core


@dataclass(frozen=True)
class ControlChannel:
    """One control input of a model."""

    name: str
    unit: str
    default: float
    description: str


def control_channels(model: _core.DamperModel) -> list[ControlChannel]:
    """Every control channel of ``model``, channel 0 first."""
    return [ControlChannel(*c) for c in model.control_channels]


def extra_control_arrays(
    model: _core.DamperModel, source: Mapping[str, np.ndarray], n: int
) -> list[np.ndarray] | None:
    """Arrays for channels 1, 2, ... of ``model`` from ``source`` (by name), each of
    ``n`` samples, a missing one at its default; ``None`` when the model has none."""
    extra = control_channels(model)[1:]
    if not extra:
        return None
    out = []
    for ch in extra:
        if ch.name in source:
            a = np.ascontiguousarray(source[ch.name], dtype=float)
            if a.shape != (n,):
                raise ValueError(
                    f"control channel '{ch.name}' has {a.size} samples, the record has {n}"
                )
        else:
            a = np.full(n, ch.default)
        out.append(a)
    return out
