"""Fit of seed 004 damper 1's chosen parameters to the paper's six forces.

Seed 004 (Skačkauskas et al.) reports six measured forces of its monotube
damper 1 (section 5): the low-speed maximum and the compression and rebound
forces at 0.4 m/s, with the needle closed (0 clicks) and open (30 of 30). It
does not give the additional (bleed) orifice area, the shim preloads y0
(Eq. 18) or the valve discharge coefficients, and it tuned its own needle
discharge coefficients (0.65 / 0.48). This script chooses those seven numbers
for both sheets at once (only the clicks differ between
``examples/dampers/seed004_damper1_closed.toml`` and ``..._open.toml``):

- bleed area ``A_b`` (its discharge coefficient is kept at the sheet's 0.7:
  only ``C_d A_b`` matters), 0 to 15 mm²;
- needle discharge coefficients, rebound and compression, 0.5 to 0.9;
- valve discharge coefficients, rebound and compression, 0.5 to 0.9;
- preloads y0 of the rebound and compression stacks, 0 to 0.4 mm.

The objective is the largest relative error of the six forces plus 5 % of
their RMS (a minimax fit, ties broken towards the smaller RMS), minimised by
differential evolution (seeded, so repeatable) and polished by Nelder-Mead.
The forces are computed exactly as ``seed004_monotube.py`` computes the table
(``paper_comparison``). Prints the fitted values, which of them end on a
bound, the six errors and the sheet lines; the sheets are edited by hand.

Variants reproduce the checks quoted in ``docs/validation/seed004_monotube.md``:

- ``--reading loop``: the low-speed maximum read off the 0.4 m/s F-v loop
  (largest |F| at |v| <= 0.05 m/s) instead of the peak-velocity curve;
- ``--gas-in``: forces as the load cell reads them, the static gas force not
  removed (the low-speed maximum is then the rebound force);
- ``--max-rebound-opening DP``: the rebound stack must lift by ``DP`` Pa (a
  knee inside the low-speed phase), i.e. y0 at most ``DP`` times its
  compliance;
- ``--full-bore-needle``: the open needle passes the whole 2 mm bore
  (section 4: "2 mm when it is fully opened") instead of Eq. 8's three
  quarters of it at 30 of 30 clicks (the needle diameter scaled by
  ``1/sqrt(0.75)``; the sheets keep Eq. 8 as printed).

Run from the repository root (a few minutes)::

    .venv/bin/python examples/validation/seed004_fit.py
"""

from __future__ import annotations

import argparse
import copy
import importlib.util
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution, minimize

from damperlab import _core
from damperlab.valve import build_stack

HERE = Path(__file__).resolve().parent


def _validation():
    spec = importlib.util.spec_from_file_location("seed004_monotube", HERE / "seed004_monotube.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("seed004_monotube", mod)
    spec.loader.exec_module(mod)
    return mod


V = _validation()

#: (sheet key path, lower bound, upper bound, scale).
PARAMETERS = [
    (("bleed", "area"), 0.0, 15e-6, 1e-6),
    (("needle", "cd_rebound"), 0.5, 0.9, 0.1),
    (("needle", "cd_compression"), 0.5, 0.9, 0.1),
    (("rebound_valve", "discharge_coefficient"), 0.5, 0.9, 0.1),
    (("compression_valve", "discharge_coefficient"), 0.5, 0.9, 0.1),
    (("rebound_valve", "preload"), 0.0, 0.4e-3, 1e-4),
    (("compression_valve", "preload"), 0.0, 0.4e-3, 1e-4),
]
TARGETS = list(V.PAPER.items())


def with_parameters(
    sections: dict[str, dict[str, Any]], p: np.ndarray
) -> dict[str, dict[str, Any]]:
    out = {}
    for config, d in sections.items():
        d = copy.deepcopy(d)
        for ((table, key), *_), value in zip(PARAMETERS, p, strict=True):
            d[table][key] = float(value)
        out[config] = d
    return out


def forces(sections: dict[str, dict[str, Any]], reading: str, gas_in: bool) -> np.ndarray:
    """The six model forces in the order of ``V.PAPER``."""
    got: dict[tuple[str, str], float] = {}
    for config, d in sections.items():
        if reading == "peak" and not gas_in:
            for r in V.paper_comparison({config: d}):
                got[(r.configuration, r.quantity)] = r.model_N
            continue
        off = 0.0 if not gas_in else V.gas_offset(d)
        lo_r, lo_c = V.sine_peaks(d, V.LOW_SPEED)
        hi_r, hi_c = V.sine_peaks(d, V.TOP_SPEED)
        if reading == "loop":
            low = V.loop_low_speed_maximum(d)
        elif gas_in:
            low = lo_r - off  # the signed maximum: the rebound side
        else:
            low = max(abs(lo_r), abs(lo_c))
        got[(config, "low-speed maximum")] = low
        got[(config, "compression at 0.4 m/s")] = -(hi_c - off)
        got[(config, "rebound at 0.4 m/s")] = hi_r - off
    return np.array([got[k] for k, _ in TARGETS])


def rebound_compliance(section: dict[str, Any]) -> float:
    """Lift per pascal (m/Pa) of the rebound stack without preload."""
    v = copy.deepcopy(section["rebound_valve"])
    v["preload"] = 0.0
    dp, lift = build_stack(v).lift_table(1e6, 3)
    return float(lift[-1] / dp[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reading", choices=("peak", "loop"), default="peak")
    ap.add_argument("--gas-in", action="store_true")
    ap.add_argument("--max-rebound-opening", type=float, default=None, metavar="DP")
    ap.add_argument("--full-bore-needle", action="store_true")
    ap.add_argument("--maxiter", type=int, default=120)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    sections = V.damper1_sections()
    if args.full_bore_needle:
        for d in sections.values():
            n = d["needle"]
            full = _core.needle_area(n["diameter"], n["max_clicks"], n["max_clicks"])
            n["diameter"] *= math.sqrt(math.pi / 4.0 * n["diameter"] ** 2 / full)
    paper = np.array([v for _, v in TARGETS])
    lo = np.array([p[1] for p in PARAMETERS])
    hi = np.array([p[2] for p in PARAMETERS])
    scale = np.array([p[3] for p in PARAMETERS])
    if args.max_rebound_opening is not None:
        i = [p[0] for p in PARAMETERS].index(("rebound_valve", "preload"))
        cl = rebound_compliance(sections["damper 1, needle closed"])
        hi[i] = min(hi[i], args.max_rebound_opening * cl)

    def errors(z: np.ndarray) -> np.ndarray:
        p = np.clip(z * scale, lo, hi)
        return forces(with_parameters(sections, p), args.reading, args.gas_in) / paper - 1.0

    def cost(z: np.ndarray) -> float:
        try:
            e = errors(z)
        except Exception:  # a simulation refused the parameters
            return 1e3
        return float(np.max(np.abs(e)) + 0.05 * np.sqrt(np.mean(e**2)))

    bounds = list(zip(lo / scale, hi / scale, strict=True))
    de = differential_evolution(
        cost, bounds, seed=args.seed, maxiter=args.maxiter, popsize=10, tol=1e-9, polish=False
    )
    nm = minimize(
        cost,
        de.x,
        method="Nelder-Mead",
        bounds=bounds,
        options={"maxiter": 1500, "xatol": 1e-5, "fatol": 1e-9},
    )
    z = nm.x if nm.fun <= de.fun else de.x
    p = np.clip(z * scale, lo, hi)
    e = errors(z)
    print(
        f"reading={args.reading} gas_in={args.gas_in}"
        f" max_rebound_opening={args.max_rebound_opening}"
        f" full_bore_needle={args.full_bore_needle}"
    )
    print(
        f"largest error {100 * np.max(np.abs(e)):.2f} %, RMS {100 * np.sqrt(np.mean(e**2)):.2f} %"
    )
    for ((table, key), a, b, _), value in zip(PARAMETERS, p, strict=True):
        at = " (lower bound)" if value <= a + 1e-3 * (b - a) else ""
        at = " (upper bound)" if value >= b - 1e-3 * (b - a) else at
        print(f"  {table}.{key} = {value:.4g}{at}")
    f = (1.0 + e) * paper
    for ((config, quantity), pv), fm, ei in zip(TARGETS, f, e, strict=True):
        print(f"  {config:24s} {quantity:24s} {pv:6.0f} {fm:7.0f} {100 * ei:+6.2f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
