"""Vehicle sheets: a vehicle as a TOML document, like a damper build sheet.

.. code-block:: toml

    schema = 1
    [vehicle]
    name = "DFL1250A9 truck"
    model = "truck_8dof"          # or "quarter_car"
    [vehicle.params]              # the model's parameters, SI units
    m_c = 557.5                   # ...
    [vehicle.dampers.s1]          # one table per damper of the model
    c = 400.0                     # a linear coefficient, N*s/m, or
    # sheet = "../dampers/seed002/truck_front_random.toml"   (relative to this file)
    # ratio = 1.0                 # damper stroke per suspension deflection
    # current = 0.8               # control input of an adjustable model, A
    # controls = { bypass_1 = 0.0 }   # the model's further control channels

Models and their dampers: ``quarter_car`` (``m_s, m_u, k_s, k_t, c_t``; damper
``damper``) and ``truck_8dof`` (seed 002: ``m_c, m_b, i_p, i_r, m_t[4], k_c,
k_s[4], k_t[4], c_t[4], d_f, d_r, l_x, l_y, l_1, l_2``; dampers ``cab``, ``s1``
front left, ``s2`` rear left, ``s3`` front right, ``s4`` rear right).
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from damperlab import _core
from damperlab.errors import Problem, SheetError, format_value
from damperlab.sheet import BuildSheet, load_sheet
from damperlab.sheet.schema import Number, NumberList, Table, Text, validate_table

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SCHEMA_VERSIONS = (1,)

_POS = {"gt": 0.0}
_NONNEG = {"ge": 0.0}

#: Parameters of each model.
PARAMS: dict[str, dict[str, Any]] = {
    "quarter_car": {
        "m_s": Number(unit="kg", doc="sprung mass", **_POS),
        "m_u": Number(unit="kg", doc="unsprung mass", **_POS),
        "k_s": Number(unit="N/m", doc="suspension spring", **_NONNEG),
        "k_t": Number(unit="N/m", doc="tyre stiffness", **_POS),
        "c_t": Number(unit="N*s/m", doc="tyre damping", default=0.0, **_NONNEG),
    },
    "truck_8dof": {
        "m_c": Number(unit="kg", doc="cab mass", **_POS),
        "m_b": Number(unit="kg", doc="body mass", **_POS),
        "i_p": Number(unit="kg*m^2", doc="body pitch inertia", **_POS),
        "i_r": Number(unit="kg*m^2", doc="body roll inertia", **_POS),
        "m_t": NumberList(unit="kg", doc="wheel masses 1-4", min_len=4),
        "k_c": Number(unit="N/m", doc="cab mount stiffness", **_NONNEG),
        "k_s": NumberList(unit="N/m", doc="suspension springs 1-4", min_len=4),
        "k_t": NumberList(unit="N/m", doc="tyre stiffnesses 1-4", min_len=4),
        "c_t": NumberList(unit="N*s/m", doc="tyre damping 1-4", min_len=4),
        "d_f": Number(unit="m", doc="half front track", **_POS),
        "d_r": Number(unit="m", doc="half rear track", **_POS),
        "l_x": Number(unit="m", doc="cab mount ahead of the mass centre"),
        "l_y": Number(unit="m", doc="cab mount left of the mass centre"),
        "l_1": Number(unit="m", doc="front axle ahead of the mass centre", **_POS),
        "l_2": Number(unit="m", doc="rear axle behind the mass centre", **_POS),
    },
}

#: Dampers of each model.
DAMPERS: dict[str, tuple[str, ...]] = {
    "quarter_car": ("damper",),
    "truck_8dof": ("cab", "s1", "s2", "s3", "s4"),
}

#: DOFs whose accelerations ride analyses report: (seat, body).
RIDE_DOFS: dict[str, tuple[str, str]] = {
    "quarter_car": ("sprung", "sprung"),
    "truck_8dof": ("cab", "body"),
}

_DAMPER = {
    "c": Number(unit="N*s/m", doc="linear coefficient", required=False, ge=0.0),
    "sheet": Text(doc="damper build sheet", required=False),
    "ratio": Number(unit="", doc="motion ratio", required=False, gt=0.0),
    "current": Number(unit="A", doc="control input", required=False),
    "controls": Table(
        required=False,
        free=True,
        doc="the model's further control channels by name, e.g. bypass_1 = 1.0",
    ),
}

_TOP = {
    "schema": Number(doc="vehicle-sheet format version", integer=True),
    "vehicle": Table(doc="the vehicle", free=True),
    "meta": Table(required=False, free=True, doc="free-form metadata"),
}

_COMMON = {
    "name": Text(doc="name of the vehicle"),
    "model": Text(doc="vehicle model", choices=tuple(PARAMS)),
    "description": Text(required=False),
    "params": Table(doc="model parameters", free=True),
    "dampers": Table(doc="one table per damper", free=True),
}


@dataclass(frozen=True)
class VehicleSheet:
    """A validated vehicle sheet."""

    source: str
    text: str
    data: dict[str, Any]

    @property
    def name(self) -> str:
        return str(self.data["vehicle"]["name"])

    @property
    def model(self) -> str:
        return str(self.data["vehicle"]["model"])

    @property
    def params(self) -> dict[str, Any]:
        return dict(self.data["vehicle"]["params"])

    @property
    def dampers(self) -> dict[str, dict[str, Any]]:
        return dict(self.data["vehicle"]["dampers"])

    @property
    def folder(self) -> Path:
        """Folder that relative damper-sheet paths start from."""
        p = Path(self.source)
        return p.parent if p.suffix else Path.cwd()

    @property
    def seat_dof(self) -> str:
        return RIDE_DOFS[self.model][0]

    @property
    def body_dof(self) -> str:
        return RIDE_DOFS[self.model][1]

    @property
    def track_width(self) -> float | None:
        """Mean track width (m) for the left/right road coherence; None for one track."""
        if self.model == "truck_8dof":
            p = self.params
            return float(p["d_f"]) + float(p["d_r"])
        return None

    def damper_sheet(self, name: str) -> BuildSheet | None:
        """The build sheet of damper ``name``, if it has one."""
        entry = self.dampers[name]
        if "sheet" not in entry:
            return None
        return load_sheet(self.folder / entry["sheet"])

    def build(self, replace: Mapping[str, Any] | None = None) -> _core.Vehicle:
        """The core vehicle; see :func:`build_vehicle`."""
        return build_vehicle(self, replace)


def _check_dampers(model: str, dampers: dict[str, Any], problems: list[Problem]) -> None:
    names = DAMPERS[model]
    for key in dampers:
        if key not in names:
            problems.append(
                Problem(
                    f"vehicle.dampers.{key}",
                    "",
                    "",
                    f"is not a damper of the {model} model (its dampers: {', '.join(names)})",
                )
            )
    for key in names:
        path = f"vehicle.dampers.{key}"
        entry = dampers.get(key)
        if entry is None:
            problems.append(Problem(path, "", "", "is required (a table with c or sheet)"))
            continue
        if not isinstance(entry, dict):
            problems.append(Problem(path, format_value(entry), "", "must be a table"))
            continue
        validate_table(path, entry, _DAMPER, problems)
        has_c, has_sheet = "c" in entry, "sheet" in entry
        if has_c == has_sheet:
            problems.append(
                Problem(path, "", "", "must give exactly one of c (N*s/m) and sheet (a file)")
            )
        if has_c and ("ratio" in entry or "current" in entry):
            problems.append(
                Problem(path, "", "", "ratio and current apply to a damper sheet, not to c")
            )


def validate(data: dict[str, Any], folder: Path | None = None) -> list[Problem]:
    """Every problem of a parsed vehicle sheet (empty when it is valid)."""
    problems: list[Problem] = []
    validate_table("", data, _TOP, problems)
    schema = data.get("schema")
    if isinstance(schema, int) and not isinstance(schema, bool) and schema not in SCHEMA_VERSIONS:
        problems.append(
            Problem("schema", format_value(schema), "", "must be one of 1 (this release)")
        )
    veh = data.get("vehicle")
    if not isinstance(veh, dict):
        return problems
    validate_table("vehicle", veh, _COMMON, problems)
    model = veh.get("model")
    if model not in PARAMS:
        return problems
    params = veh.get("params")
    if isinstance(params, dict):
        validate_table("vehicle.params", params, PARAMS[model], problems)
        for key, f in PARAMS[model].items():
            if isinstance(f, NumberList) and isinstance(params.get(key), list):
                if len(params[key]) != 4:
                    problems.append(
                        Problem(
                            f"vehicle.params.{key}",
                            format_value(params[key]),
                            "",
                            "must have 4 values (wheels 1-4)",
                        )
                    )
    dampers = veh.get("dampers")
    if isinstance(dampers, dict):
        _check_dampers(model, dampers, problems)
        if folder is not None:
            for key, entry in dampers.items():
                if isinstance(entry, dict) and isinstance(entry.get("sheet"), str):
                    p = folder / entry["sheet"]
                    try:
                        load_sheet(p)
                    except SheetError as e:
                        for sub in e.problems:
                            problems.append(
                                Problem(
                                    f"vehicle.dampers.{key}.sheet ({entry['sheet']}): {sub.path}",
                                    sub.value,
                                    sub.unit,
                                    sub.rule,
                                )
                            )
    return problems


def parse_vehicle(text: str, source: str = "<vehicle>") -> VehicleSheet:
    """Parses and validates a vehicle sheet; raises :class:`SheetError` listing every
    problem. Damper sheets are looked up relative to ``source``'s folder."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SheetError(source, [Problem("(file)", "", "", f"is not valid TOML: {e}")]) from None
    src = Path(source)
    folder = src.parent if src.suffix else None
    problems = validate(data, folder)
    if problems:
        raise SheetError(source, problems)
    return VehicleSheet(source=source, text=text, data=data)


def load_vehicle(path: str | Path) -> VehicleSheet:
    """Reads, parses and validates a vehicle sheet file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SheetError(str(p), [Problem("(file)", "", "", "does not exist")]) from None
    except UnicodeDecodeError:
        raise SheetError(str(p), [Problem("(file)", "", "", "is not UTF-8 text")]) from None
    return parse_vehicle(text, str(p))


def _damper_spec(entry: Mapping[str, Any], folder: Path) -> Any:
    """The core's damper argument of one sheet entry."""
    if "c" in entry:
        return float(entry["c"])
    model = load_sheet(folder / entry["sheet"]).build()
    spec = {
        "model": model,
        "ratio": float(entry.get("ratio", 1.0)),
        "control": float(entry.get("current", 0.0)),
    }
    if "controls" in entry:
        controls = {}
        for k, v in entry["controls"].items():
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ValueError(f"controls.{k}: {v!r} must be a number")
            controls[str(k)] = float(v)
        spec["controls"] = controls
    return spec


def _replacement(value: Any) -> Any:
    """A damper given on the command line or in code: a sheet path, a BuildSheet, a
    core model, a coefficient, or a dict for the core."""
    if isinstance(value, _core.DamperModel | dict):
        return value
    if isinstance(value, BuildSheet):
        return value.build()
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, str | Path):
        return load_sheet(value).build()
    raise TypeError(f"damper replacement {value!r}: expected a sheet path, sheet, model or number")


def build_vehicle(
    vehicle: VehicleSheet | str | Path, replace: Mapping[str, Any] | None = None
) -> _core.Vehicle:
    """The core vehicle of a sheet, with dampers replaced by name (``replace =
    {"s1": "front.toml", "s3": 12000.0}``: a damper-sheet path, a BuildSheet, a
    ``_core.DamperModel``, a coefficient N*s/m)."""
    sheet = vehicle if isinstance(vehicle, VehicleSheet) else load_vehicle(vehicle)
    replace = dict(replace or {})
    unknown = [k for k in replace if k not in DAMPERS[sheet.model]]
    if unknown:
        raise SheetError(
            sheet.source,
            [
                Problem(
                    "damper",
                    f"'{k}'",
                    "",
                    f"is not a damper of this vehicle (its dampers: "
                    f"{', '.join(DAMPERS[sheet.model])})",
                )
                for k in unknown
            ],
        )
    dampers = {
        name: _replacement(replace[name]) if name in replace else _damper_spec(entry, sheet.folder)
        for name, entry in sheet.dampers.items()
    }
    p = sheet.params
    try:
        if sheet.model == "quarter_car":
            return _core.Vehicle.quarter_car(
                float(p["m_s"]),
                float(p["m_u"]),
                float(p["k_s"]),
                float(p["k_t"]),
                dampers["damper"],
                c_t=float(p.get("c_t", 0.0)),
            )
        params = {
            k: (list(map(float, v)) if isinstance(v, list) else float(v)) for k, v in p.items()
        }
        return _core.Vehicle.truck_8dof(params, dampers)
    except _core.ParameterError as e:
        _msg, path, value, unit, rule = e.args
        raise SheetError(
            sheet.source, [Problem(f"vehicle.params.{path}", value, unit, rule)]
        ) from None
