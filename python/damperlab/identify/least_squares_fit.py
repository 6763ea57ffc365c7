"""Nonlinear least squares with bounds on the simulated force of build-sheet keys.

The residual of record ``i`` is ``w_i·(F_sim - F_meas)`` on its fitted samples, with
``w_i = 1/rms(F_meas,i)`` so that each record counts by its relative error (a 0 A
record weighs as much as a 1 A one). ``F_sim`` is the model of the sheet with the
free keys set, run over the record's measured x, v (and current) by the core engine
exactly as :func:`damperlab.replay.replay` does. Solved by
``scipy.optimize.least_squares`` (trust-region reflective, bounds). Confidence
intervals: ``cov = s²(JᵀJ)⁻¹``, ``s² = Σr²/(m - p)``, 95 % = ``±1.96·√cov_jj``.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from damperlab import _core
from damperlab.identify.keys import get_value, set_value
from damperlab.identify.records import FitData
from damperlab.identify.result import ParameterEstimate
from damperlab.sheet.loader import build_model

#: Relative finite-difference step for models with states (see :func:`fit_keys`).
STATEFUL_DIFF_STEP = 1e-3
#: Solver tolerances of the fit's simulations: tight, so that the finite-difference
#: Jacobian of a model with states is not solver noise.
FIT_RTOL = 1e-8
#: Residuals × parameters above which the trust-region step is solved by LSMR.
LSMR_ABOVE = 200_000
FIT_ATOL = 1e-12


class BoundsError(ValueError):
    """Bounds that exclude the initial guess, or are inverted."""


@dataclass(frozen=True)
class KeyFit:
    """The outcome of one least-squares stage."""

    data: dict[str, Any]
    params: list[ParameterEstimate]
    converged: bool
    message: str
    nfev: int
    #: Half the sum of the squared weighted residuals at the solution.
    cost: float = math.inf


def simulate_force(damper: dict[str, Any], d: FitData, model: Any = None) -> np.ndarray:
    """The model's force over the record (the replay call)."""
    m = model if model is not None else build_model(damper)
    res = _core.simulate(
        m, d.t, d.x, d.v, d.u if m.uses_control else None, rtol=FIT_RTOL, atol=FIT_ATOL
    )
    return np.asarray(res["force"])


def standard_errors(jac: np.ndarray, s2: float, rcond: float = 1e-10) -> np.ndarray:
    """``√diag(s²(JᵀJ)⁻¹)`` computed on the column-normalised Jacobian; a parameter
    with weight in a direction the data do not determine (eigenvalue below
    ``rcond`` of the largest) gets an infinite standard error, not a truncated one."""
    norms = np.linalg.norm(jac, axis=0)
    p = jac.shape[1]
    se = np.full(p, math.inf)
    ok = norms > 0
    if not ok.any():
        return se
    jn = jac[:, ok] / norms[ok]
    lam, vec = np.linalg.eigh(jn.T @ jn)
    good = lam > rcond * max(float(lam.max()), 1e-300)
    var = (vec[:, good] ** 2 / lam[good]).sum(axis=1) * s2
    weak = (np.abs(vec[:, ~good]) > 1e-3).any(axis=1) if (~good).any() else np.zeros(ok.sum(), bool)
    se_ok = np.where(weak, math.inf, np.sqrt(var)) / norms[ok]
    se[ok] = se_ok
    return se


def check_bounds(keys: list[str], x0: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None:
    """Refuses inverted bounds and an initial guess outside them."""
    for k, v, lo, hi in zip(keys, x0, lower, upper, strict=True):
        if not lo < hi:
            raise BoundsError(f"bounds of {k}: lower {lo:g} must be below upper {hi:g}")
        if not lo <= v <= hi:
            raise BoundsError(
                f"bounds of {k}: the initial guess {v:g} is outside [{lo:g}, {hi:g}]; "
                "widen the bounds or give an initial sheet inside them"
            )


def fit_keys(
    data: dict[str, Any],
    records: list[FitData],
    keys: list[str],
    lower: list[float],
    upper: list[float],
    *,
    stage: str = "joint",
    max_nfev: int = 200,
    weights: list[float] | None = None,
) -> KeyFit:
    """Fits ``keys`` of the sheet data ``data`` (a full sheet dict with ``damper``)."""
    x0 = np.array([get_value(data, k) for k in keys], dtype=float)
    lo = np.asarray(lower, dtype=float)
    hi = np.asarray(upper, dtype=float)
    check_bounds(keys, x0, lo, hi)
    if weights is None:
        weights = [1.0 / max(float(np.sqrt(np.mean(d.force[d.mask] ** 2))), 1e-12) for d in records]
    work = copy.deepcopy(data)
    failed = [0]
    last_error = [""]

    # The solver works on θ = x / s, s = |x0| (1 where x0 = 0), so that its
    # finite-difference steps are relative to each parameter's own size.
    s = np.where(np.abs(x0) > 0, np.abs(x0), 1.0)

    def residual(theta: np.ndarray) -> np.ndarray:
        p = theta * s
        for k, v in zip(keys, p, strict=True):
            set_value(work, k, float(v))
        out = []
        try:
            model = build_model(work["damper"])
            for d, w in zip(records, weights, strict=True):
                f = simulate_force(work["damper"], d, model)
                out.append(w * (f[d.mask] - d.force[d.mask]))
            r = np.concatenate(out)
            if not np.all(np.isfinite(r)):
                raise ValueError("non-finite force")
            return r
        except (ValueError, RuntimeError, _core.ParameterError) as e:
            failed[0] += 1
            last_error[0] = str(e)
            n = sum(int(d.mask.sum()) for d in records)
            return np.full(n, 1e3)

    x_start = np.clip(x0, lo, hi)
    # A model with states is integrated to a tolerance: finite-difference steps must
    # stand well above the solver's error (relative 1e-3), a static model takes
    # scipy's default steps.
    stateful = build_model(work["damper"]).n_states > 0
    n_res = sum(int(d.mask.sum()) for d in records)
    sol = least_squares(
        residual,
        x_start / s,
        bounds=(lo / s, hi / s),
        x_scale="jac",
        max_nfev=max_nfev,
        method="trf",
        ftol=1e-10,
        xtol=1e-10,
        gtol=1e-10,
        diff_step=STATEFUL_DIFF_STEP if stateful else None,
        # Large problems: an iterative trust-region solve instead of an SVD of J
        # at every step (the SVD dominated a 58-key fit on 12 records).
        tr_solver="lsmr" if n_res * x0.size > LSMR_ABOVE else "exact",
    )
    residual(sol.x)
    m, p = sol.fun.size, sol.x.size
    se = standard_errors(np.asarray(sol.jac), 2.0 * sol.cost / max(m - p, 1)) * s
    x_fit = sol.x * s
    params = [
        ParameterEstimate.from_fit(k, v, v0, e, stage)
        for k, v, v0, e in zip(keys, x_fit, x0, se, strict=True)
    ]
    for k, v in zip(keys, x_fit, strict=True):
        set_value(work, k, float(v))
    message = str(sol.message)
    if failed[0]:
        message += f" ({failed[0]} trial evaluations failed, last: {last_error[0]})"
    return KeyFit(work, params, bool(sol.success), message, int(sol.nfev), float(sol.cost))
