"""The modified Bouc-Wen model (Spencer et al. 1997) fitted to records: the initial
guess from the data, the default free keys, and the least squares in shape
coordinates.

**Initial guess.** For each constant current the post-yield branch is regressed as
``F ≈ c(I)·v + F_y(I)·sgn(v)`` on the samples with ``|v| > 0.3·max|v|``. With the
evolutionary variable's shape at Spencer et al.'s values (``A = 301``,
``β = γ = 3.63e6 m⁻²``, ``n = 2``: ``z_max = (A/(β+γ))^(1/n) = 6.4 mm``),
``α(I) = F_y(I)/z_max`` and ``c0(I) = c(I)`` (lines fitted in current), ``c1`` is
Spencer's ratio ``c1/c0 ≈ 13.5`` times ``c0`` at 0 A (its slope in current 1 % of
that per A, not zero, so that finite differences see it), ``k0`` and ``k1`` start at
Spencer's values, ``x0 = 0``, ``n = 2`` and ``η = 190 s⁻¹`` (Spencer's).

**Free keys** (:func:`default_free`): ``alpha_a, alpha_b, c0_a, c0_b, c1_a, c1_b,
k0, k1, x0, gamma, beta, n``, and ``eta`` when some record's current changes (at
constant current the effective current is the command: ``η`` leaves no trace).
``A`` is held: ``α·z`` is invariant under ``z → λz, α → α/λ, A → λA,
β, γ → β/λⁿ, γ/λⁿ``, so only three of the four can be identified; ``A`` is the
gauge (the fit's stages say so). ``n`` is a real parameter: with ``z_max`` and
the ratio ``ρ = (β-γ)/(β+γ)`` held it shapes the transition from the pre-yield to
the post-yield branch (loading ``dz/dw = A(1 - (z/z_max)ⁿ)``).

**Least squares in shape coordinates** (:func:`fit_bouc_wen`). The cost valley of
``(β, γ, n)`` follows ``β + γ = A·z_max⁻ⁿ`` at nearly constant ``z_max``: curved
in ``(β, γ, n)``, so the trust-region solver stalled in it (``n`` 10 % off on a
round trip). The solver therefore works on ``(ln z_max, ρ, n)`` in their place
(when all three are free, ``A`` held and their bounds open), where the valley is
straight. As :func:`damperlab.identify.least_squares_fit.fit_keys` it scales each
parameter by its start and weighs each record by ``1/rms(F_meas)``; unlike it:
forward-difference steps of ``1e-3·max(|θ|, 1)`` of its own (scipy's relative
steps are 1.5e-8 where a parameter starts at 0, as ``ρ`` does, below the solver's
error), simulations on Radau5 at ``rtol = 1e-8``, the exact trust-region solve,
and a stop when a step lowers the cost by less than 1e-6 of itself. The standard
errors are those of the sheet's keys, from a central-difference Jacobian at the
solution in the solver's coordinates (simulations at ``rtol = 1e-9``) mapped
through the exact Jacobian of the change of coordinates; the solver's last
forward-difference one in ``(β, γ, n)`` understated those of ``n, β, γ`` 2-3×.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from damperlab import _core
from damperlab.identify.adjustable_fit import constant_current
from damperlab.identify.keys import get_value, set_value
from damperlab.identify.least_squares_fit import (
    STATEFUL_DIFF_STEP,
    KeyFit,
    check_bounds,
    standard_errors,
)
from damperlab.identify.records import FitData
from damperlab.identify.result import ParameterEstimate
from damperlab.sheet.loader import build_model

SPENCER = {
    "a": 301.0,
    "beta": 3.63e6,
    "gamma": 3.63e6,
    "n": 2.0,
    "k0": 4690.0,
    "k1": 500.0,
    "eta": 190.0,
}
#: The keys fitted by default on any records (``A`` held: the gauge of ``z``).
DEFAULT_FREE = (
    "alpha_a", "alpha_b", "c0_a", "c0_b", "c1_a", "c1_b", "k0", "k1", "x0", "gamma", "beta", "n",
)  # fmt: skip
#: Fitted as well when some record's current changes (η is invisible at constant current).
STEP_FREE = ("eta",)
#: The shape keys the solver replaces by ``(ln z_max, ρ, n)``.
SHAPE_KEYS = ("damper.gamma", "damper.beta", "damper.n")
#: Solver and tolerance of the fit's simulations. ``z`` is stiff near saturation
#: (``n·A·|ẋ - ẏ|/z_max`` ~ 1e4 s⁻¹): Radau5 takes 3-10× fewer steps than
#: Dormand-Prince (the model's default) and its cost hardly depends on n.
FIT_SOLVER = "radau5"
FIT_RTOL = 1e-8
#: Tolerance of the simulations of the standard errors' Jacobian.
SE_RTOL = 1e-9
#: Relative cost decrease at which the solver stops (see :func:`fit_bouc_wen`).
FTOL = 1e-6


def has_current_steps(records: list[FitData]) -> bool:
    """Whether some record's current changes (is not constant to 1 mA)."""
    return any(d.u is not None and constant_current(d) is None for d in records)


def default_free(records: list[FitData]) -> tuple[str, ...]:
    """The keys fitted by default: :data:`DEFAULT_FREE`, and ``eta`` when some record
    has a changing current."""
    return DEFAULT_FREE + (STEP_FREE if has_current_steps(records) else ())


def held_note(damper: dict[str, Any], free: list[str]) -> str:
    """The fit stage's note on the keys held (why ``A``, and ``η`` without steps)."""
    notes = []
    if "damper.a" not in free:
        notes.append(
            f"a = {float(damper.get('a', 1.0)):g} held: the gauge of z (alpha·z is invariant "
            "under z → λz, alpha → alpha/λ, A → λA, beta, gamma → beta/λⁿ, gamma/λⁿ; only "
            "three of the four are identifiable)"
        )
    if "damper.eta" not in free:
        notes.append(
            f"eta = {float(damper['eta']):g} 1/s held: no record with a changing current "
            "(at constant current the effective current is the command)"
        )
    return "; ".join(notes)


def initial_bouc_wen(records: list[FitData]) -> dict[str, Any]:
    """The initial ``[damper]`` section."""
    zmax = (SPENCER["a"] / (SPENCER["beta"] + SPENCER["gamma"])) ** (1.0 / SPENCER["n"])
    cur, cs, fys = [], [], []
    for d in records:
        c = constant_current(d)
        if c is None:
            continue
        v, f = d.v[d.mask], d.force[d.mask]
        sel = np.abs(v) > 0.3 * np.max(np.abs(v))
        if sel.sum() < 5:
            continue
        a = np.column_stack([v[sel], np.sign(v[sel]), np.ones(int(sel.sum()))])
        coef, *_ = np.linalg.lstsq(a, f[sel], rcond=None)
        cur.append(c)
        cs.append(max(coef[0], 1.0))
        fys.append(max(coef[1], 1.0))
    if not cur:
        raise ValueError("bouc_wen fit: no record at constant current to start from")
    cur_a = np.asarray(cur)
    if np.ptp(cur_a) > 0:
        c_b, c_a = np.polyfit(cur_a, cs, 1)
        f_b, f_a = np.polyfit(cur_a, fys, 1)
    else:
        c_a, c_b, f_a, f_b = float(np.mean(cs)), 0.0, float(np.mean(fys)), 0.0
    c_a = max(c_a, 0.2 * float(np.min(cs)))
    f_a = max(f_a, 0.2 * float(np.min(fys)))
    return {
        "model": "bouc_wen",
        "alpha_a": float(f_a / zmax),
        "alpha_b": float(f_b / zmax),
        "c0_a": float(c_a),
        "c0_b": float(c_b),
        "c1_a": float(13.5 * c_a),
        "c1_b": float(0.01 * 13.5 * c_a),
        "k0": SPENCER["k0"],
        "k1": SPENCER["k1"],
        "x0": 0.0,
        "gamma": SPENCER["gamma"],
        "beta": SPENCER["beta"],
        "a": SPENCER["a"],
        "n": SPENCER["n"],
        "eta": SPENCER["eta"],
    }


def bouc_wen_bounds(key: str) -> tuple[float, float]:
    leaf = key.rsplit(".", 1)[-1]
    if leaf in ("c0_a", "c1_a", "eta"):
        return (1e-6, np.inf)
    if leaf in ("k0", "k1"):
        return (0.0, np.inf)
    if leaf == "n":
        return (1.0, 6.0)
    return (-np.inf, np.inf)


def shape_coordinates(a: float, gamma: float, beta: float, n: float) -> tuple[float, float]:
    """``(ln z_max, ρ)`` of ``(γ, β)``: ``z_max = (A/(β+γ))^(1/n)``, ``ρ = (β-γ)/(β+γ)``."""
    s = beta + gamma
    return math.log(a / s) / n, (beta - gamma) / s


def shape_parameters(a: float, ln_zmax: float, rho: float, n: float) -> tuple[float, float]:
    """``(γ, β)`` of ``(ln z_max, ρ)`` (the inverse of :func:`shape_coordinates`)."""
    s = a * math.exp(-n * ln_zmax)
    return 0.5 * s * (1.0 - rho), 0.5 * s * (1.0 + rho)


def _shape_jacobian(a: float, q: np.ndarray, ig: int, ib: int, jn: int) -> np.ndarray:
    """``dx/dq`` of the change of coordinates: ``x`` with ``(γ, β)`` at ``ig, ib``,
    ``q`` with ``(ln z_max, ρ)`` there, ``n`` at ``jn`` in both."""
    g = np.eye(q.size)
    lz, rho, n = q[ig], q[ib], q[jn]
    gamma, beta = shape_parameters(a, lz, rho, n)
    s = gamma + beta
    g[ig, ig], g[ig, ib], g[ig, jn] = -n * gamma, -0.5 * s, -lz * gamma
    g[ib, ig], g[ib, ib], g[ib, jn] = -n * beta, 0.5 * s, -lz * beta
    return g


def simulate_force(model: Any, d: FitData, rtol: float = FIT_RTOL) -> np.ndarray:
    """The model's force over the record (``atol = 1e-4·rtol`` N-m-A scale)."""
    res = _core.simulate(model, d.t, d.x, d.v, d.u, solver=FIT_SOLVER, rtol=rtol, atol=1e-4 * rtol)
    return np.asarray(res["force"])


def _central_jacobian(fun, theta: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``(f(θ + h) - f(θ - h)) / 2h``, ``h = STATEFUL_DIFF_STEP·max(|θ|, 1)``; one-sided
    where a bound is closer than ``h``."""
    cols = []
    for j in range(theta.size):
        h = STATEFUL_DIFF_STEP * max(abs(float(theta[j])), 1.0)
        up, dn = theta.copy(), theta.copy()
        up[j] = min(theta[j] + h, hi[j])
        dn[j] = max(theta[j] - h, lo[j])
        cols.append((fun(up) - fun(dn)) / (up[j] - dn[j]))
    return np.column_stack(cols)


def fit_bouc_wen(
    data: dict[str, Any],
    records: list[FitData],
    keys: list[str],
    lower: list[float],
    upper: list[float],
    *,
    stage: str = "joint",
    max_nfev: int = 200,
) -> KeyFit:
    """Fits ``keys`` of the Bouc-Wen sheet data ``data`` (module docstring)."""
    x0 = np.array([get_value(data, k) for k in keys], dtype=float)
    lo = np.asarray(lower, dtype=float)
    hi = np.asarray(upper, dtype=float)
    check_bounds(keys, x0, lo, hi)
    weights = [1.0 / max(float(np.sqrt(np.mean(d.force[d.mask] ** 2))), 1e-12) for d in records]
    work = copy.deepcopy(data)
    a = float(work["damper"].get("a", 1.0))
    idx = [keys.index(k) for k in SHAPE_KEYS if k in keys]
    shape = (
        len(idx) == 3
        and "damper.a" not in keys
        and a > 0
        and x0[idx[0]] + x0[idx[1]] > 0
        and all(np.isinf(lo[i]) and np.isinf(hi[i]) for i in idx[:2])
    )
    q0, qlo, qhi = x0.copy(), lo.copy(), hi.copy()
    if shape:
        ig, ib, jn = idx
        q0[ig], q0[ib] = shape_coordinates(a, x0[ig], x0[ib], x0[jn])

    def values(q: np.ndarray) -> np.ndarray:
        x = q.copy()
        if shape:
            x[ig], x[ib] = shape_parameters(a, q[ig], q[ib], q[jn])
        return x

    failed, last_error = [0], [""]
    n_res = sum(int(d.mask.sum()) for d in records)

    def residual_of(q: np.ndarray, rtol: float = FIT_RTOL) -> np.ndarray:
        try:
            for k, v in zip(keys, values(q), strict=True):
                set_value(work, k, float(v))
            model = build_model(work["damper"])
            r = np.concatenate([
                w * (simulate_force(model, d, rtol)[d.mask] - d.force[d.mask])
                for d, w in zip(records, weights, strict=True)
            ])  # fmt: skip
            if not np.all(np.isfinite(r)):
                raise ValueError("non-finite force")
            return r
        except (ValueError, RuntimeError, OverflowError, _core.ParameterError) as e:
            failed[0] += 1
            last_error[0] = str(e)
            return np.full(n_res, 1e3)

    # As fit_keys: the solver works on θ = q / |q0| (1 where q0 = 0).
    sq = np.where(np.abs(q0) > 0, np.abs(q0), 1.0)
    tlo, thi = qlo / sq, qhi / sq
    last: dict[bytes, np.ndarray] = {}

    def fun(th: np.ndarray) -> np.ndarray:
        key = th.tobytes()
        if key not in last:
            last.clear()
            last[key] = residual_of(th * sq)
        return last[key]

    def jac(th: np.ndarray) -> np.ndarray:
        # Forward differences of h = STATEFUL_DIFF_STEP·max(|θ|, 1): scipy's relative
        # steps are 1.5e-8 at θ = 0 (ρ = 0 at the start), below the solver's error.
        f0 = fun(th)
        cols = []
        for j in range(th.size):
            h = STATEFUL_DIFF_STEP * max(abs(float(th[j])), 1.0)
            h = h if th[j] + h <= thi[j] else -h
            tj = th.copy()
            tj[j] += h
            cols.append((residual_of(tj * sq) - f0) / h)
        return np.column_stack(cols)

    sol = least_squares(
        fun,
        q0 / sq,
        jac=jac,
        bounds=(tlo, thi),
        x_scale="jac",
        max_nfev=max_nfev,
        method="trf",
        # A step lowering the cost by less than 1e-6 of itself moves χ² by m·1e-6
        # (m samples: 0.02 on 17 000), far below one standard error; the last steps
        # along the valley of (n, β, γ) are that small and cost half the run.
        ftol=FTOL,
        xtol=1e-10,
        gtol=1e-10,
        # At most 14 keys: the exact trust-region solve (LSMR's inexact steps stall
        # in the valley of n, beta, gamma).
        tr_solver="exact",
    )
    q_fit = sol.x * sq
    x_fit = values(q_fit)
    # Standard errors of the sheet's keys: central differences in the solver's
    # coordinates (where the valley is straight), dr/dx = dr/dq · (dx/dq)⁻¹.
    jq = _central_jacobian(lambda th: residual_of(th * sq, SE_RTOL), sol.x, tlo, thi) / sq
    if shape:
        jq = jq @ np.linalg.inv(_shape_jacobian(a, q_fit, ig, ib, jn))
    r = residual_of(q_fit, SE_RTOL)
    m, p = r.size, x_fit.size
    cost = 0.5 * float(r @ r)
    se = standard_errors(jq, 2.0 * cost / max(m - p, 1))
    params = [
        ParameterEstimate.from_fit(k, v, v0, e, stage)
        for k, v, v0, e in zip(keys, x_fit, x0, se, strict=True)
    ]
    message = str(sol.message)
    if shape:
        message += " (solved in ln z_max, rho, n for gamma, beta, n)"
    if failed[0]:
        message += f" ({failed[0]} trial evaluations failed, last: {last_error[0]})"
    return KeyFit(work, params, bool(sol.success), message, int(sol.nfev), cost)
