"""Entry points: :func:`fit` a model to records, :func:`compare` a sheet with a
record, :func:`write_fit` the result to a folder.

``fit(model_kind, records, init=None, free=None, bounds=None, ...)``:

- ``quadrant`` (seed 002): per-quadrant grouped fit (:mod:`.quadrant_fit`); no
  initial guess needed.
- ``adjustable`` (seed 001): module by module (:mod:`.adjustable_fit`), initial
  sheet from the data unless ``init`` is given.
- ``bouc_wen``: initial guess from the data (:mod:`.bouc_wen_fit`), then nonlinear
  least squares on the default keys (``eta`` only with current steps; ``a`` held,
  the gauge of ``z``, said in the stages), solved in shape coordinates
  (:func:`.bouc_wen_fit.fit_bouc_wen`).
- any other kind (``linear``, physical models...): ``init`` is required and
  ``free`` lists the keys to fit (key paths of the sheet, e.g.
  ``damper.rebound.c``); bounds default to the sheet schema's rules.

Every fit ends with the metrics of each record (the fitted sheet replayed over it)
and overall (all fitted samples together).
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from damperlab.identify.adjustable_fit import (
    constant_current,
    fit_adjustable,
    initial_adjustable,
    normalise_scaled,
)
from damperlab.identify.bouc_wen_fit import (
    bouc_wen_bounds,
    default_free,
    fit_bouc_wen,
    held_note,
    initial_bouc_wen,
)
from damperlab.identify.keys import FreeKeyError, expand
from damperlab.identify.least_squares_fit import fit_keys
from damperlab.identify.metrics import force_metrics
from damperlab.identify.quadrant_fit import fit_quadrant
from damperlab.identify.records import fit_data, label_of
from damperlab.identify.result import CompareResult, FitResult, ParameterEstimate, RecordMetrics
from damperlab.identify.toml_text import dump_toml
from damperlab.record import TestRecord
from damperlab.replay import replay
from damperlab.sheet.loader import MODELS, BuildSheet, load_sheet, parse_sheet
from damperlab.sheet.schema import Number, Table

#: Kinds with a data-derived initial guess.
KINDS_WITH_INITIAL_GUESS = ("quadrant", "adjustable", "bouc_wen")


def _init_data(init: Any, model_kind: str) -> dict[str, Any] | None:
    if init is None:
        return None
    if isinstance(init, BuildSheet):
        sheet = init
    elif isinstance(init, dict):
        return copy.deepcopy(init if "damper" in init else {"schema": 1, "damper": init})
    elif isinstance(init, Path) or (
        isinstance(init, str) and "\n" not in init and init.endswith(".toml")
    ):
        sheet = load_sheet(init)
    else:
        sheet = parse_sheet(str(init), "<init>")
    if sheet.model_kind != model_kind:
        raise ValueError(
            f"init sheet is a '{sheet.model_kind}' model, the fit asks for '{model_kind}'"
        )
    return copy.deepcopy(sheet.data)


def _schema_bounds(model_kind: str, key: str) -> tuple[float, float]:
    """Bounds of a key from the model's schema rules (gt/ge/lt/le), else open."""
    if model_kind == "bouc_wen":
        return bouc_wen_bounds(key)
    fields: Any = MODELS[model_kind].FIELDS
    node: Any = None
    for tok in key.split(".")[1:]:
        name = tok.split("[", 1)[0]
        if not isinstance(fields, dict) or name not in fields:
            return (-math.inf, math.inf)
        node = fields[name]
        fields = node.fields if isinstance(node, Table) else None
    if isinstance(node, Number):
        lo = node.ge if node.ge is not None else (node.gt if node.gt is not None else -math.inf)
        if node.gt is not None:
            lo = node.gt + max(abs(node.gt) * 1e-9, 1e-12)
        hi = node.le if node.le is not None else (node.lt if node.lt is not None else math.inf)
        return (float(lo), float(hi))
    return (-math.inf, math.inf)


def _expand_free(data: dict[str, Any], free: list[str]) -> list[str]:
    keys: list[str] = []
    for f in free:
        path = f if f.startswith("damper.") else f"damper.{f}"
        try:
            found = expand(data, path)
        except FreeKeyError as e:
            raise FreeKeyError(f"{e}; free keys are key paths of the build sheet") from None
        keys.extend(k for k in found if k not in keys)
    return keys


def _metrics(damper_data: dict[str, Any], records: list[TestRecord], source: str):
    sheet = parse_sheet(dump_toml(damper_data), source)
    per, replays, fb_all, fm_all = [], [], [], []
    for i, r in enumerate(records):
        rp = replay(sheet, r)
        fb, fm = np.asarray(rp["force_measured"]), np.asarray(rp.force)
        per.append(RecordMetrics(label_of(r, i), force_metrics(fb, fm), int(fb.size)))
        replays.append(rp)
        fb_all.append(fb)
        fm_all.append(fm)
    overall = force_metrics(np.concatenate(fb_all), np.concatenate(fm_all))
    return sheet, per, overall, replays


def fit(
    model_kind: str,
    records: list[TestRecord],
    init: Any = None,
    free: list[str] | None = None,
    bounds: dict[str, tuple[float, float]] | None = None,
    *,
    velocity_range: tuple[float, float] | None = None,
    static_form: str | None = None,
    velocity_grid: list[float] | None = None,
    refine: bool = True,
    max_nfev: int = 200,
    name: str | None = None,
) -> FitResult:
    """Fits ``model_kind`` to ``records`` (see the module docstring)."""
    if model_kind not in MODELS:
        raise ValueError(f"model '{model_kind}' is not known (known: {', '.join(MODELS)})")
    data = _init_data(init, model_kind)
    if data is None and model_kind not in KINDS_WITH_INITIAL_GUESS:
        raise ValueError(
            f"the {model_kind} model has no data-derived initial guess: give init= (a build "
            "sheet) and free= (the keys to fit)"
        )
    needs_current = model_kind in ("adjustable", "bouc_wen", "semi_active_linear")
    fd = fit_data(list(records), needs_current, velocity_range)
    stages: list[str] = []
    params: list[ParameterEstimate] = []
    converged, message, nfev = True, "", 0
    initial_values: dict[str, float] = {}

    if model_kind == "quadrant" and data is None and free is None and not bounds:
        damper, params, converged = fit_quadrant(fd)
        data = {"schema": 1, "damper": damper}
        stages.append("per-quadrant grouped least squares (seed 002 Table 1 grouping)")
        message = "each quadrant fitted separately"
    else:
        if data is None:
            if model_kind == "adjustable":
                damper = initial_adjustable(fd, static_form, velocity_grid)
                stages.append("static characteristic from the averaged branches")
            elif model_kind == "bouc_wen":
                damper = initial_bouc_wen(fd)
                stages.append("Bouc-Wen initial guess from post-yield regressions")
            else:  # quadrant with free/bounds: start from the grouped fit
                damper, _, _ = fit_quadrant(fd)
            data = {"schema": 1, "damper": damper}
        data["damper"].setdefault("name", name or f"fitted {model_kind}")
        if free is not None:
            keys = _expand_free(data, free)
        elif model_kind == "bouc_wen":
            keys = [f"damper.{k}" for k in default_free(fd)]
        elif model_kind == "adjustable":
            keys = None  # the module stages choose
        elif model_kind == "quadrant":
            keys = _expand_free(data, ["damper.q1", "damper.q2", "damper.q3", "damper.q4"])
        else:
            raise ValueError(f"the {model_kind} fit needs free= (key paths to fit)")
        user_bounds = dict(bounds or {})
        for k in user_bounds:
            kk = k if k.startswith("damper.") else f"damper.{k}"
            if keys is not None and kk not in keys:
                raise FreeKeyError(f"bounds of '{k}': the key is not among the free keys")
        if model_kind == "adjustable" and not user_bounds:
            data, fits, st = fit_adjustable(data, fd, keys, refine, max_nfev)
            stages.extend(st)
            est: dict[str, ParameterEstimate] = {}
            for kf in fits:
                for p in kf.params:
                    prev = est.get(p.key)
                    est[p.key] = (
                        p
                        if prev is None
                        else ParameterEstimate(
                            p.key,
                            p.value,
                            prev.initial,
                            p.std_error,
                            p.ci95_low,
                            p.ci95_high,
                            p.stage,
                        )
                    )
                converged &= kf.converged
                nfev += kf.nfev
                message = kf.message
            if "force" in data["damper"]["static"]:
                before = copy.deepcopy(data)
                currents = [c for c in (constant_current(d) for d in fd) if c is not None]
                if not currents:
                    currents = [float(np.mean(d.u)) for d in fd if d.u is not None]
                normalise_scaled(data, 0.5 * (min(currents) + max(currents)))
                est = _rescaled(est, before, data)
            params = list(est.values())
        else:
            keys = keys or []
            lo, hi = [], []
            for k in keys:
                b = user_bounds.get(
                    k, user_bounds.get(k.removeprefix("damper."))
                ) or _schema_bounds(model_kind, k)
                lo.append(float(b[0]))
                hi.append(float(b[1]))
            bw = model_kind == "bouc_wen"
            kf = (fit_bouc_wen if bw else fit_keys)(data, fd, keys, lo, hi, max_nfev=max_nfev)
            data, params = kf.data, kf.params
            converged, message, nfev = kf.converged, kf.message, kf.nfev
            stages.append(f"least squares on {len(keys)} keys: {kf.message}")
            if bw and (note := held_note(data["damper"], keys)):
                stages.append(note)
    for p in params:
        initial_values[p.key] = p.initial
    data.setdefault("schema", 1)
    data["damper"].setdefault("name", name or f"fitted {model_kind}")
    data["damper"] = {"name": data["damper"].pop("name"), **data["damper"]}
    sheet, per, overall, replays = _metrics(data, list(records), "<fit>")
    header = f"Fitted by damperlab.identify ({model_kind}); overall nRMSE {overall['nrmse']:.4f}"
    return FitResult(
        model_kind=model_kind,
        sheet_text=dump_toml(data, header),
        params=params,
        per_record=per,
        overall=overall,
        converged=converged,
        message=message,
        nfev=nfev,
        stages=stages,
        replays=replays,
    )


def _rescaled(
    est: dict[str, ParameterEstimate], before: dict[str, Any], after: dict[str, Any]
) -> dict[str, ParameterEstimate]:
    from damperlab.identify.keys import get_value

    out = {}
    for k, p in est.items():
        try:
            v0, v1 = get_value(before, k), get_value(after, k)
        except FreeKeyError:
            out[k] = p
            continue
        s = v1 / v0 if v0 != 0 else 1.0
        se = None if p.std_error is None else abs(s) * p.std_error
        out[k] = ParameterEstimate(
            k, v1, p.initial, se,
            None if se is None else v1 - 1.96 * se,
            None if se is None else v1 + 1.96 * se,
            p.stage,
        )  # fmt: skip
    return out


def compare(sheet: BuildSheet | str | Path, record: TestRecord) -> CompareResult:
    """Replays ``record`` through ``sheet``: metrics ``nrmse, E, std_dev_pct,
    rms_residual_pct`` of the simulated vs the measured force."""
    if not isinstance(sheet, BuildSheet):
        sheet = load_sheet(sheet) if Path(str(sheet)).suffix == ".toml" else parse_sheet(str(sheet))
    if "force" not in record:
        raise ValueError("compare needs a measured 'force' channel in the record")
    rp = replay(sheet, record)
    m = force_metrics(np.asarray(rp["force_measured"]), np.asarray(rp.force))
    return CompareResult(sheet.name, label_of(record, 0), m, rp)


def write_fit(folder: str | Path, result: FitResult, dpi: int = 100) -> dict[str, Path]:
    """Writes ``fitted_<model>.toml``, ``fit.json`` and the figures; returns the paths."""
    from damperlab.plots.style import figure_to_png

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"sheet": out / f"fitted_{result.model_kind}.toml", "json": out / "fit.json"}
    paths["sheet"].write_text(result.sheet_text)
    paths["json"].write_text(
        json.dumps(result.to_summary(), indent=2, allow_nan=False, default=_json)
    )
    for fname, fig in result.figures().items():
        p = out / fname
        p.write_bytes(figure_to_png(fig, dpi=dpi))
        paths[fname] = p
    return paths


def _json(v: Any) -> Any:
    if isinstance(v, float | np.floating):
        return None if not math.isfinite(float(v)) else float(v)
    raise TypeError(f"not JSON-able: {type(v).__name__}")
