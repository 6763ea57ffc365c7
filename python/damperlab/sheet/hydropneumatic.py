"""Build-sheet section of the ``hydropneumatic`` model: the semi-active
twin-accumulator hydropneumatic spring-damper unit of seed 003, section 3.

The main strut (piston area ``A``, strut flow ``q = A·ẋ``) is connected to
accumulator 1 through damper 1 and to accumulator 2 through damper 2 and valve 3.
Each accumulator holds the nitrogen charged at ``static_pressure`` into its
``gas_volume`` at ``ambient_temperature`` (Eq. 2); its temperature follows the
thermal-time-constant equation (Eq. 3-5); the oil's compressibility
(``oil.bulk_modulus``, each branch's ``oil_volume``) corrects the gas volume.
Dampers: ``P_d = f·P_do(q) + (1 − f)·P_dc(q)`` from the bypass-open and -closed
tables; valve 3: ``P_v3 = k_3 q|q|`` with the switching blends of section 3.2;
each valve's open fraction ``f_i`` goes 0 → 0.05 → 0.95 → 1 at 0.5, 1, 1.5 response
times after its command switches (the reversed sequence on closing), the response
time a least-squares parabola in the valve's pressure drop, the same points for all
three valves (section 3.1). The force is
``F = −(P_2 − P_atm)·A``; the strut pressure never falls below ``oil.vapour_pressure``
(a vapour cavity forms instead and collapses on the next compression). See
``docs/models/hydropneumatic.md``.

Control channels (``model.control_channels``), each valve open when its command is
above 0.5:

- channel 0 ``valve_3``: the record's ``current`` channel, valve 3 (1 open: soft
  spring; 0, the default, closed: stiff spring);
- channel 1 ``bypass_1`` and channel 2 ``bypass_2``: bypass valves 1 and 2 (1 open:
  low damping; 0 closed: high damping), records' channels of those names (protocols:
  ``Drive.extra_controls``; FMU inputs of those names).

``bypass_1``/``bypass_2`` here ("open" or "closed") are the defaults of channels 1 and
2: a run that does not command a bypass valve keeps it so for the whole run, as
before the valves became channels.

.. code-block:: toml

    [damper]
    model = "hydropneumatic"
    piston_area = 1.934e-3          # m^2
    static_pressure = 4.0e6         # Pa absolute, at the first sample
    bypass_1 = "open"               # default of channel bypass_1: "open" (low damping)
    bypass_2 = "open"               # or "closed" (high damping)
    [damper.accumulator_1]
    gas_volume = 0.1e-3             # m^3 at static_pressure
    thermal_time_constant = 4.8     # s
    oil_volume = 0.3e-3             # m^3
    [damper.accumulator_2]
    gas_volume = 0.4e-3
    thermal_time_constant = 4.8
    oil_volume = 0.3e-3
    [damper.damper_1]
    flow = [-2e-3, -1e-3, 0.0, 1e-3, 2e-3]                    # m^3/s
    pressure_drop_closed = [-5e6, -3e6, 0.0, 3e6, 5e6]        # Pa
    pressure_drop_open = [-1.2e6, -0.75e6, 0.0, 0.75e6, 1.2e6]
    # [damper.damper_2] likewise (default: as damper_1)
    [damper.valve_3]
    loss_factor = 5e11              # Pa*s^2/m^6, P_v3 = k q|q|
    [damper.valve_response]                  # all three valves
    pressure_drop = [0.5e6, 1e6, 2e6, 4e6]   # Pa
    response_time = [0.06, 0.05, 0.04, 0.034]  # s
    [damper.oil]
    bulk_modulus = 1.5e9            # Pa
    vapour_pressure = 1e3           # Pa absolute
"""

from __future__ import annotations

from typing import Any

from damperlab import _core
from damperlab.errors import Problem
from damperlab.sheet.schema import Number, NumberList, Table, Text

BYPASS = ("open", "closed")

_ACCUMULATOR = Table(
    {
        "gas_volume": Number(unit="m^3", doc="gas volume at the static pressure", gt=0.0),
        "thermal_time_constant": Number(unit="s", doc="thermal time constant tau", gt=0.0),
        "oil_volume": Number(
            unit="m^3", doc="oil volume of the branch (compressibility)", ge=0.0, default=0.0
        ),
    }
)

_DAMPER = {
    "flow": NumberList(unit="m^3/s", doc="flow, increasing, spanning 0", min_len=3),
    "pressure_drop_closed": NumberList(unit="Pa", doc="drop with the bypass closed", min_len=3),
    "pressure_drop_open": NumberList(unit="Pa", doc="drop with the bypass open", min_len=3),
}

FIELDS = {
    "piston_area": Number(unit="m^2", doc="main strut piston area A", gt=0.0),
    "static_pressure": Number(unit="Pa", doc="absolute charge pressure", gt=0.0),
    "ambient_temperature": Number(
        unit="K", doc="ambient and charge temperature", gt=0.0, default=293.15
    ),
    "atmospheric_pressure": Number(unit="Pa", doc="atmospheric pressure", gt=0.0, default=101325.0),
    "bypass_1": Text(
        doc="bypass valve 1 when its channel bypass_1 is not given (open: low damping)",
        default="open",
        choices=BYPASS,
    ),
    "bypass_2": Text(
        doc="bypass valve 2 when its channel bypass_2 is not given (open: low damping)",
        default="open",
        choices=BYPASS,
    ),
    "accumulator_1": _ACCUMULATOR,
    "accumulator_2": _ACCUMULATOR,
    "damper_1": Table(_DAMPER, doc="damper 1 tables"),
    "damper_2": Table(_DAMPER, doc="damper 2 tables (default: damper 1)", required=False),
    "valve_3": Table({"loss_factor": Number(unit="Pa*s^2/m^6", doc="P_v3 = k q|q|", gt=0.0)}),
    "valve_response": Table(
        {
            "pressure_drop": NumberList(unit="Pa", doc="measured pressure drops", min_len=3),
            "response_time": NumberList(unit="s", doc="measured response times", min_len=3),
        }
    ),
    "oil": Table(
        {
            "bulk_modulus": Number(unit="Pa", doc="oil bulk modulus", gt=0.0, default=1.5e9),
            "vapour_pressure": Number(
                unit="Pa", doc="absolute vapour pressure", ge=0.0, default=1e3
            ),
        },
        required=False,
    ),
}


def check(damper: dict[str, Any]) -> list[Problem]:
    """Table rules (monotone, through zero, equal lengths) are the core's."""
    return []


def _accumulator(section: dict[str, Any]) -> tuple[float, float, float]:
    return (
        float(section["gas_volume"]),
        float(section["thermal_time_constant"]),
        float(section.get("oil_volume", 0.0)),
    )


def _damper(section: dict[str, Any]) -> tuple[list[float], list[float], list[float]]:
    return (
        [float(v) for v in section["flow"]],
        [float(v) for v in section["pressure_drop_closed"]],
        [float(v) for v in section["pressure_drop_open"]],
    )


def build(damper: dict[str, Any]) -> _core.DamperModel:
    """The core model of a valid section."""
    oil = damper.get("oil", {})
    response = damper["valve_response"]
    return _core.hydropneumatic(
        float(damper["piston_area"]),
        float(damper["static_pressure"]),
        _accumulator(damper["accumulator_1"]),
        _accumulator(damper["accumulator_2"]),
        _damper(damper["damper_1"]),
        float(damper["valve_3"]["loss_factor"]),
        (
            [float(v) for v in response["pressure_drop"]],
            [float(v) for v in response["response_time"]],
        ),
        damper_2=_damper(damper["damper_2"]) if "damper_2" in damper else None,
        bypass_1_open=damper.get("bypass_1", "open") == "open",
        bypass_2_open=damper.get("bypass_2", "open") == "open",
        bulk_modulus=float(oil.get("bulk_modulus", 1.5e9)),
        vapour_pressure=float(oil.get("vapour_pressure", 1e3)),
        ambient_temperature=float(damper.get("ambient_temperature", 293.15)),
        atmospheric_pressure=float(damper.get("atmospheric_pressure", 101325.0)),
    )
