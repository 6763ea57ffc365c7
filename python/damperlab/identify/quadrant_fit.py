"""Per-quadrant identification of the seed 002 piecewise model (Eq. 2, Table 1).

The samples are grouped by the signs of velocity and stroke, as the model selects
its groups (q1: v > 0, s < 0; q2: v > 0, s >= 0; q3: v <= 0, s >= 0; q4: v <= 0,
s < 0). In each group ``F = c1 v + c2 |v|^c4 sgn(v) + c3 sgn(v)`` is linear in
``(c1, c2, c3)`` for a fixed ``c4``: the linear least squares (``c1, c2 >= 0``) is
solved on a log grid of trial ``c4`` and then by a bounded scalar search around the
best (the error is not unimodal in ``c4``), then the four
are refined together by nonlinear least squares (analytic Jacobian), which also
gives their confidence intervals. No engine run is needed: the model is static.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

from damperlab.identify.least_squares_fit import standard_errors
from damperlab.identify.records import FitData
from damperlab.identify.result import ParameterEstimate

GROUPS = ("q1", "q2", "q3", "q4")
GROUP_RULES = ("v > 0, s < 0", "v > 0, s >= 0", "v <= 0, s >= 0", "v <= 0, s < 0")
#: Search range of the exponent c4.
C4_RANGE = (0.02, 8.0)
MIN_GROUP_SAMPLES = 10
#: Trial exponents of the grid search (log-spaced over C4_RANGE) before the bounded search.
C4_GRID = 48


def group_masks(x: np.ndarray, v: np.ndarray) -> list[np.ndarray]:
    pos, s_pos = v > 0.0, x >= 0.0
    return [pos & ~s_pos, pos & s_pos, ~pos & s_pos, ~pos & ~s_pos]


class _GroupSums:
    """Sums of one group's data for the linear least squares of ``(c1, c2, c3)``.

    With the features ``(v, |v|^c4 sgn v, sgn v)`` every entry of the normal
    equations is a sum over powers of ``|v|``: ``Σv² , Σ|v|^(c4+1), Σ|v|,
    Σ|v|^(2c4), Σ|v|^c4, Σ sgn²`` and ``Σvf, Σ|v|^c4 sgn(v) f, Σ sgn(v) f``. Only
    the ones with ``c4`` change with ``c4``, so each trial exponent costs one power
    of ``|v|`` and four dot products (fast on 10⁶ samples).
    """

    def __init__(self, v: np.ndarray, f: np.ndarray):
        self.av = np.abs(v)
        self.lnv = np.log(np.where(self.av > 0, self.av, 1.0))
        self.nonzero = self.av > 0
        sg = np.sign(v)
        self.sgf = sg * f
        self.vv = float(v @ v)
        self.sum_av = float(self.av.sum())
        self.ss = float(np.count_nonzero(sg))
        self.vf = float(v @ f)
        self.sf = float(self.sgf.sum())
        self.ff = float(f @ f)

    def normal_equations(self, c4: float) -> tuple[np.ndarray, np.ndarray]:
        w = np.where(self.nonzero, np.exp(c4 * self.lnv), 0.0)
        vp = float(w @ self.av)
        pp = float(w @ w)
        ps = float(w.sum())
        pf = float(w @ self.sgf)
        g = np.array([[self.vv, vp, self.sum_av], [vp, pp, ps], [self.sum_av, ps, self.ss]])
        return g, np.array([self.vf, pf, self.sf])


def _linear(sums: _GroupSums, c4: float) -> tuple[np.ndarray, float]:
    """Least squares of ``(c1, c2, c3)`` with ``c1, c2 >= 0`` for a fixed ``c4``, by the
    3×3 normal equations and their active sets."""
    g, b = sums.normal_equations(c4)
    ff = sums.ff
    best_c, best_sse = np.zeros(3), ff
    for free in ((0, 1, 2), (1, 2), (0, 2), (2,)):
        idx = list(free)
        try:
            sub = np.linalg.solve(g[np.ix_(idx, idx)], b[idx])
        except np.linalg.LinAlgError:
            continue
        c = np.zeros(3)
        c[idx] = sub
        if c[0] < 0.0 or c[1] < 0.0:
            continue
        sse = ff - 2.0 * float(c @ b) + float(c @ g @ c)
        if sse < best_sse:
            best_c, best_sse = c, sse
        if len(idx) == 3:
            break  # the unconstrained optimum is feasible
    return best_c, max(best_sse, 0.0)


def fit_group(v: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """``(c1, c2, c3, c4)``, their standard errors and convergence for one group."""
    sums = _GroupSums(v, f)
    grid = np.geomspace(C4_RANGE[0], C4_RANGE[1], C4_GRID)
    sse = [_linear(sums, c4)[1] for c4 in grid]
    j = int(np.argmin(sse))
    lo4, hi4 = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
    res = minimize_scalar(
        lambda c4: _linear(sums, c4)[1],
        bounds=(lo4, hi4),
        method="bounded",
        options={"xatol": 1e-6},
    )
    c4 = float(res.x)
    c, _ = _linear(sums, c4)
    p0 = np.array([*c, c4])
    av, sg, lnv = sums.av, np.sign(v), sums.lnv

    def fun(p: np.ndarray) -> np.ndarray:
        return p[0] * v + p[1] * av ** p[3] * sg + p[2] * sg - f

    def jac(p: np.ndarray) -> np.ndarray:
        pw = av ** p[3] * sg
        return np.column_stack([v, pw, sg, p[1] * pw * lnv])

    lo = np.array([0.0, 0.0, -np.inf, C4_RANGE[0]])
    hi = np.array([np.inf, np.inf, np.inf, C4_RANGE[1]])
    p0 = np.clip(p0, lo, hi)
    p0[:2] = np.maximum(p0[:2], 0.0)
    sol = least_squares(fun, p0, jac=jac, bounds=(lo, hi), method="trf", x_scale="jac")
    m = v.size
    s2 = 2.0 * sol.cost / max(m - 4, 1)
    se = standard_errors(np.asarray(sol.jac), s2)
    return sol.x, se, bool(sol.success)


def fit_quadrant(records: list[FitData]) -> tuple[dict[str, Any], list[ParameterEstimate], bool]:
    """The ``[damper]`` groups, the estimates, and whether every group converged."""
    xs = np.concatenate([d.x[d.mask] for d in records])
    vs = np.concatenate([d.v[d.mask] for d in records])
    fs = np.concatenate([d.force[d.mask] for d in records])
    damper: dict[str, Any] = {"model": "quadrant"}
    params: list[ParameterEstimate] = []
    ok = True
    for key, rule, m in zip(GROUPS, GROUP_RULES, group_masks(xs, vs), strict=True):
        n = int(m.sum())
        if n < MIN_GROUP_SAMPLES:
            raise ValueError(
                f"quadrant fit: group {key} ({rule}) has {n} samples in the fitted range, "
                f"at least {MIN_GROUP_SAMPLES} needed: the records do not excite that quadrant"
            )
        p, se, conv = fit_group(vs[m], fs[m])
        ok &= conv
        damper[key] = {c: float(val) for c, val in zip(("c1", "c2", "c3", "c4"), p, strict=True)}
        for c, val, s in zip(("c1", "c2", "c3", "c4"), p, se, strict=True):
            params.append(
                ParameterEstimate.from_fit(
                    f"damper.{key}.{c}",
                    val,
                    math.nan,
                    s,
                    f"quadrant {key} ({rule}): linear in c1..c3 for each c4, then joint",
                )
            )
    return damper, params, ok
