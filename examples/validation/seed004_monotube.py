"""Reproduction of seed 004 (Skačkauskas et al.) section 5 with the monotube model.

Runs the paper's test, a ±15 mm sinusoid up to 4.25 Hz (0.4 m/s), on the
build sheets ``examples/dampers/seed004_damper1_closed.toml``,
``seed004_damper1_open.toml`` and ``seed004_damper2_open.toml``, and compares
with the forces the paper reports measured (section 5.1-5.2, damper 1):

- the largest low-speed force (|v| <= 0.05 m/s), needle closed and open:
  the force at the peak velocity of a 0.05 m/s sinusoid, the larger of
  rebound and compression (the peak-velocity characteristic);
- the compression and rebound forces at 0.4 m/s, needle closed and open.

Forces are the load cell's with the static gas force at mid stroke removed
(``F + A_rod (p0 - p_atm)``), the damping force. The other readings (gas force
left in, low-speed maximum off the 0.4 m/s loop) are checked by refits with
``seed004_fit.py``, which chose the sheets' unreported parameters. Also draws
damper 1's damping curves with the paper's forces and those of damper 2 for
several clamp radii (Fig. 8) and shim thicknesses (Fig. 9).

Writes ``docs/validation/seed004_monotube.md`` and
``docs/validation/figures/seed004_*.png``; ``tests/test_monotube_seed004.py``
imports this module.

Run from the repository root::

    .venv/bin/python examples/validation/seed004_monotube.py
"""

from __future__ import annotations

import copy
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from damperlab import _core
from damperlab.plots import style
from damperlab.sheet.loader import load_sheet
from damperlab.valve import build_stack

ROOT = Path(__file__).resolve().parents[2]
SHEETS = ROOT / "examples" / "dampers"
AMPLITUDE = 0.015  # m
TOP_SPEED = 2.0 * math.pi * 4.25 * AMPLITUDE  # 0.4005 m/s
LOW_SPEED = 0.05  # m/s
P_ATM = 101_325.0

#: Section 5: (configuration, quantity) -> measured force, N (magnitudes).
PAPER = {
    ("damper 1, needle closed", "low-speed maximum"): 369.0,
    ("damper 1, needle closed", "compression at 0.4 m/s"): 860.0,
    ("damper 1, needle closed", "rebound at 0.4 m/s"): 2890.0,
    ("damper 1, needle open", "low-speed maximum"): 128.0,
    ("damper 1, needle open", "compression at 0.4 m/s"): 710.0,
    ("damper 1, needle open", "rebound at 0.4 m/s"): 2050.0,
}
SHEET_OF = {
    "damper 1, needle closed": "seed004_damper1_closed.toml",
    "damper 1, needle open": "seed004_damper1_open.toml",
}


def damper_section(name: str) -> dict[str, Any]:
    """The ``[damper]`` section of a seed-004 sheet."""
    return copy.deepcopy(load_sheet(SHEETS / name).damper)


def gas_offset(damper: dict[str, Any]) -> float:
    """Static gas force magnitude at mid stroke, ``A_rod (p0 - p_atm)``, N."""
    a_rod = math.pi / 4.0 * float(damper["rod_diameter"]) ** 2
    return a_rod * (float(damper["gas_pressure"]) - P_ATM)


def sine(v_peak: float, cycles: int, samples: int) -> tuple[np.ndarray, ...]:
    """``cycles`` cycles of the ±15 mm sinusoid of peak velocity ``v_peak`` on
    ``samples + 1`` points: ``(t, x, v, f)``, ``f`` its frequency, Hz."""
    w = v_peak / AMPLITUDE
    f = w / (2.0 * math.pi)
    t = np.linspace(0.0, cycles / f, samples + 1)
    return t, AMPLITUDE * np.sin(w * t), AMPLITUDE * w * np.cos(w * t), f


def sine_peaks(damper: dict[str, Any], v_peak: float, cycles: int = 2) -> tuple[float, float]:
    """(rebound, compression) damping force (N, signed) at the peak velocity of a
    ±15 mm sinusoid of peak velocity ``v_peak``, last cycle, gas force removed."""
    model = _core.monotube(damper)
    t, x, v, f = sine(v_peak, cycles, 300 * cycles)
    force = np.asarray(_core.simulate(model, t, x, v)["force"]) + gas_offset(damper)
    last = t >= t[-1] - 1.0 / f
    i_r = int(np.argmax(np.where(last, v, -np.inf)))
    i_c = int(np.argmin(np.where(last, v, np.inf)))
    return float(force[i_r]), float(force[i_c])


@dataclass(frozen=True)
class Row:
    configuration: str
    quantity: str
    paper_N: float
    model_N: float

    @property
    def error(self) -> float:
        return self.model_N / self.paper_N - 1.0


def damper1_sections() -> dict[str, dict[str, Any]]:
    """Configuration -> ``[damper]`` section of damper 1's two sheets."""
    return {config: damper_section(sheet) for config, sheet in SHEET_OF.items()}


def measured_forces(damper: dict[str, Any]) -> dict[str, float]:
    """The three section-5 forces (magnitudes, N) of one configuration.

    The low-speed maximum is the largest damping force at |v| <= 0.05 m/s of
    the peak-velocity characteristic: the force at the peak velocity of the
    0.05 m/s sinusoid, rebound or compression, whichever is larger.
    """
    lo_r, lo_c = sine_peaks(damper, LOW_SPEED)
    hi_r, hi_c = sine_peaks(damper, TOP_SPEED)
    return {
        "low-speed maximum": max(abs(lo_r), abs(lo_c)),
        "compression at 0.4 m/s": -hi_c,
        "rebound at 0.4 m/s": hi_r,
    }


def paper_comparison(dampers: dict[str, dict[str, Any]] | None = None) -> list[Row]:
    """The section-5 comparison, one row per measured force, for damper 1's
    sheets or the given ``{configuration: damper section}``."""
    dampers = damper1_sections() if dampers is None else dampers
    rows = []
    for config, d in dampers.items():
        model = measured_forces(d)
        for (c, q), paper in PAPER.items():
            if c == config:
                rows.append(Row(c, q, paper, model[q]))
    return rows


def loop_low_speed_maximum(damper: dict[str, Any]) -> float:
    """Largest |damping force| at |v| <= 0.05 m/s on the last cycle of the
    0.4 m/s sinusoid (the reading of a continuous F-v loop), N."""
    model = _core.monotube(damper)
    t, x, v, f = sine(TOP_SPEED, 2, 4000)
    force = np.asarray(_core.simulate(model, t, x, v)["force"]) + gas_offset(damper)
    sel = (t >= t[-1] - 1.0 / f) & (np.abs(v) <= LOW_SPEED)
    return float(np.max(np.abs(force[sel])))


def opening_pressure(valve: dict[str, Any]) -> float:
    """Pressure difference (Pa) at which a force-method stack lifts off its
    seat (0 without preload)."""
    dp, lift = build_stack(valve).lift_table(3e6, 301)
    dp, lift = np.asarray(dp), np.asarray(lift)
    return float(dp[np.argmax(lift > 0.0) - 1]) if np.any(lift > 0.0) else math.inf


def damping_curve(damper: dict[str, Any], speeds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Peak-velocity damping curve: (rebound forces, compression forces), N."""
    pairs = [sine_peaks(damper, float(v)) for v in speeds]
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])


def with_clamp_radius(damper: dict[str, Any], b: float) -> dict[str, Any]:
    d = copy.deepcopy(damper)
    for key in ("rebound_valve", "compression_valve"):
        d[key]["clamp_radius"] = b
        # Shims inside the clamp are part of it.
        d[key]["shims"] = [s for s in d[key]["shims"] if s["outer_radius"] > 1.001 * b]
    return d


def with_thickness(damper: dict[str, Any], t: float) -> dict[str, Any]:
    d = copy.deepcopy(damper)
    for key in ("rebound_valve", "compression_valve"):
        for s in d[key]["shims"]:
            s["thickness"] = t
    return d


SPEEDS = np.array([0.05, 0.1, 0.2, 0.3, 0.4])
#: Damper 1's curves, finer at low speed to show the knee.
SPEEDS_1 = np.array([0.02, 0.05, 0.08, 0.1, 0.13, 0.2, 0.3, 0.4])
CLAMP_RADII = (0.0060, 0.0070, 0.0080)  # m, damper 2 (nominal 7 mm)
THICKNESSES = (0.00025, 0.00030, 0.00035)  # m (nominal 0.3 mm)


def sensitivity_figure(
    title: str,
    curves: list[tuple[str, np.ndarray, np.ndarray]],
    speeds: np.ndarray = SPEEDS,
    measured: list[tuple[str, list[tuple[float, float]]]] | None = None,
) -> Figure:
    fig = Figure(figsize=(6.5, 4.5))
    ax = fig.subplots()
    colours = [style.COMPRESSION_COLOR, style.PEAK_LINE_COLOR, style.REBOUND_COLOR]
    for (label, fr, fc), col in zip(curves, colours, strict=False):
        ax.plot(
            np.concatenate((-speeds[::-1], speeds)),
            np.concatenate((fc[::-1], fr)),
            "o-",
            color=col,
            label=label,
        )
    for (label, points), col in zip(measured or [], colours, strict=False):
        ax.plot(
            [v for v, _ in points],
            [f for _, f in points],
            "s",
            mfc="none",
            mec=col,
            ms=9,
            mew=1.5,
            label=label,
        )
    ax.axhline(0.0, color=style.ZERO_LINE_COLOR, lw=0.6)
    ax.set_xlabel(style.VELOCITY_LABEL)
    ax.set_ylabel("damping force [N]")
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def peak_flows(damper: dict[str, Any], v_peak: float) -> dict[str, float]:
    """Flows (m³/s, magnitudes) at the rebound peak velocity of the last cycle."""
    model = _core.monotube(damper)
    t, x, v, f = sine(v_peak, 2, 600)
    out = _core.simulate(model, t, x, v)["outputs"]
    i = int(np.argmax(np.where(t >= t[-1] - 1.0 / f, v, -np.inf)))
    return {k[5:]: abs(float(out[k][i])) for k in out if k.startswith("flow_")}


def annulus_area(damper: dict[str, Any]) -> float:
    """Rebound-chamber annulus ``S1``, m²."""
    return math.pi / 4.0 * (damper["piston_diameter"] ** 2 - damper["rod_diameter"] ** 2)


def _fmt(x: float, digits: int = 3) -> str:
    return f"{x:.{digits}g}"


def main() -> int:
    rows = paper_comparison()
    by = {(r.configuration, r.quantity): r for r in rows}
    sections = damper1_sections()
    closed = sections["damper 1, needle closed"]
    opened = sections["damper 1, needle open"]
    figures_dir = ROOT / "docs" / "validation" / "figures"
    figures_dir.mkdir(parents=True, exist_ok=True)
    # Damper 1 damping curves, needle closed and open, with the paper's forces.
    curves1 = []
    measured = []
    for config, d in sections.items():
        fr, fc = damping_curve(d, SPEEDS_1)
        curves1.append((f"{config}: model", fr, fc))
        low = by[(config, "low-speed maximum")].paper_N
        comp = by[(config, "compression at 0.4 m/s")].paper_N
        reb = by[(config, "rebound at 0.4 m/s")].paper_N
        measured.append(
            (f"{config}: paper", [(LOW_SPEED, low), (-TOP_SPEED, -comp), (TOP_SPEED, reb)])
        )
    fig = sensitivity_figure(
        "seed 004 damper 1 (Fig. 7): model and the paper's measured forces",
        curves1,
        SPEEDS_1,
        measured,
    )
    fig.savefig(figures_dir / "seed004_damper1_curves.png", dpi=110)
    d2 = damper_section("seed004_damper2_open.toml")
    clamp = [
        (f"clamp radius {1e3 * b:.1f} mm", *damping_curve(with_clamp_radius(d2, b), SPEEDS))
        for b in CLAMP_RADII
    ]
    fig = sensitivity_figure("seed 004 damper 2, clamp radius (Fig. 8): model", clamp)
    fig.savefig(figures_dir / "seed004_clamp_radius.png", dpi=110)
    thick = [
        (f"shims {1e3 * t:.2f} mm", *damping_curve(with_thickness(d2, t), SPEEDS))
        for t in THICKNESSES
    ]
    fig = sensitivity_figure("seed 004 damper 2, shim thickness (Fig. 9): model", thick)
    fig.savefig(figures_dir / "seed004_shim_thickness.png", dpi=110)

    # Diagnostics quoted in the text.
    a_ann = annulus_area(closed)
    dp_r = opening_pressure(closed["rebound_valve"])
    dp_c = opening_pressure(closed["compression_valve"])
    f_r = a_ann * dp_r + closed["piston_friction"]
    oil = closed["oil"]
    rho = oil["density"] / (
        1.0 + oil["thermal_expansion"] * (oil["temperature"] - oil["density_temperature"])
    )
    cda_bleed = closed["bleed"]["discharge_coefficient"] * closed["bleed"]["area"]
    v_knee = cda_bleed * math.sqrt(2.0 * dp_r / rho) / a_ann  # the bleed alone to dp_r
    flows_open = peak_flows(opened, TOP_SPEED)
    needle_share = flows_open["needle"] / sum(flows_open.values())
    ratio = {
        kind: (
            by[("damper 1, needle closed", q)].paper_N / by[("damper 1, needle open", q)].paper_N,
            by[("damper 1, needle closed", q)].model_N / by[("damper 1, needle open", q)].model_N,
        )
        for kind, q in (
            ("rebound", "rebound at 0.4 m/s"),
            ("compression", "compression at 0.4 m/s"),
        )
    }
    loop_c = loop_low_speed_maximum(closed)
    loop_o = loop_low_speed_maximum(opened)
    n_area = _core.needle_area(
        opened["needle"]["diameter"], opened["needle"]["clicks"], opened["needle"]["max_clicks"]
    )
    worst = max(abs(r.error) for r in rows)
    worst_low = max(abs(r.error) for r in rows if "low" in r.quantity)

    lines = [
        "# Seed 004 monotube damper: model against the paper",
        "",
        "Generated by `examples/validation/seed004_monotube.py` (do not edit by hand).",
        "",
        "Test: ±15 mm sinusoid (the paper's 30 mm stroke), peak velocity 0.05 m/s",
        "(low speed) and 0.4 m/s (4.25 Hz); forces at the peak velocity of the second",
        "cycle with the static gas force at mid stroke, `A_rod (p0 − p_atm)`, removed.",
        "The low-speed maximum (section 5.1, |v| ≤ 0.05 m/s) is the larger of the",
        "rebound and compression forces at 0.05 m/s. Build sheets:",
        "`examples/dampers/seed004_damper1_closed.toml` and `..._open.toml`, which",
        "differ in the needle clicks only.",
        "",
        "| configuration | quantity | paper [N] | model [N] | error |",
        "|---|---|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r.configuration} | {r.quantity} | {r.paper_N:.0f} | {r.model_N:.0f} "
            f"| {100 * r.error:+.1f} % |"
        )
    lines += [
        "",
        f"Largest error: {100 * worst:.1f} % (low speed: {100 * worst_low:.1f} %); the",
        "paper claims 3 %.",
        "",
        "## The chosen parameters",
        "",
        "The paper leaves out the bleed (additional orifice) area, the shim",
        "preloads y0 (Eq. 18) and the valve discharge coefficients, and tuned its own",
        "needle discharge coefficients (0.65 compression, 0.48 rebound). These seven",
        "numbers are fitted at once to the six forces, needle closed and open with",
        "one set, by `examples/validation/seed004_fit.py`: differential evolution",
        "(seeded) and a Nelder-Mead polish minimise the largest relative error,",
        "with every discharge coefficient kept in 0.5-0.9 and y0 in 0-0.4 mm.",
        "",
        "| parameter | value |",
        "|---|---:|",
        f"| bleed area (C_d {closed['bleed']['discharge_coefficient']:g}) "
        f"| {_fmt(1e6 * closed['bleed']['area'])} mm² |",
        f"| needle C_d, rebound / compression | {closed['needle']['cd_rebound']:g} / "
        f"{closed['needle']['cd_compression']:g} |",
        f"| valve C_d, rebound / compression "
        f"| {closed['rebound_valve']['discharge_coefficient']:g} / "
        f"{closed['compression_valve']['discharge_coefficient']:g} |",
        f"| y0, rebound / compression | {_fmt(1e6 * closed['rebound_valve']['preload'])} / "
        f"{_fmt(1e6 * closed['compression_valve']['preload'])} µm |",
        f"| opening pressure, rebound / compression stack | {dp_r / 1e5:.1f} / "
        f"{dp_c / 1e5:.1f} bar |",
        "",
        "The fit ends on the bounds for the needle (0.9 both ways) and the",
        "rebound valve (0.5): it wants more needle flow and less valve flow than",
        "plausible coefficients allow (next section). The oil (Castrol Fork Oil 10W",
        "from a typical datasheet), the floating piston (0.05 kg, the paper's 30 N",
        "friction) and the band gap (20 µm over 8 mm, a negligible leak) are chosen,",
        "not fitted.",
        "",
        f"With these preloads the rebound stack opens at {dp_r / 1e5:.1f} bar, about",
        f"{f_r:.0f} N: with the needle closed the low-speed force is carried by the",
        "bleed alone and the rebound knee lies above the low-speed phase (the",
        "curves below). Section 5.1's knee 'clearly visible' with the needle closed",
        f"is there, at about {v_knee:.2f} m/s; forcing it into the low-speed phase costs far",
        "more than it gains (below).",
        "",
        "## What still limits it",
        "",
        "The needle's effect at 0.4 m/s. The paper's forces drop by a factor",
        f"{ratio['rebound'][0]:.2f} in rebound and {ratio['compression'][0]:.2f} in "
        "compression when the needle",
        f"opens; the model's drop by {ratio['rebound'][1]:.2f} and "
        f"{ratio['compression'][1]:.2f}. At 30 of 30 clicks",
        f"Eq. 8 gives the needle {1e6 * n_area:.2f} mm² (three quarters of the 2 mm "
        "bore), which with",
        f"C_d 0.9 carries {100 * needle_share:.0f} % of the rebound flow at 0.4 m/s "
        "with the needle open.",
        "The shim valve's flow grows faster than √Δp (its lift grows with Δp above",
        "the opening pressure), so taking the needle's share away raises the",
        "pressure less than the paper measured. The minimax fit therefore splits",
        "the rebound pair evenly, too low with the needle closed and too high with",
        "it open; the low-speed pair and the compression pair fit within 5 %.",
        "The paper's own 0.48/0.65 would make it worse; and its Eq. 4 prints",
        "`sqrt(Δp/ρ)` without Bernoulli's 2 (the model keeps the 2): if the paper's",
        "coefficients belong to that form they are 0.34/0.46 here.",
        "",
        "## Checks on the reading of section 5",
        "",
        "Each refit below is `seed004_fit.py` with the option given; the numbers",
        "are its largest error.",
        "",
        "- Gas force removed. Taking the forces as the load cell reads them, gas",
        "  force left in (the low-speed maximum then on the rebound side), the best",
        "  fit misses by 37 % (`--gas-in`): the paper's forces are damping forces.",
        "- Low-speed maximum from the peak-velocity curve. Read instead off the",
        "  0.4 m/s loop (largest |F| at |v| ≤ 0.05 m/s, near the stroke ends,",
        "  where the gas spring and the pressure lag add to the force), these",
        f"  sheets give {loop_c:.0f} N closed and {loop_o:.0f} N open, and the best fit under",
        "  that reading misses by 18 % (`--reading loop`).",
        "- Knee inside the low-speed phase: requiring the rebound stack to open by",
        "  2.5 bar (about 350 N with the needle closed) leaves the 0.4 m/s rebound",
        "  forces 19-31 % low (`--max-rebound-opening 2.5e5`).",
        "- The needle area. Section 4 gives the needle orifice as 2 mm 'when it is",
        "  fully opened', while Eq. 8 at 30 of 30 clicks opens three quarters of",
        "  that bore. Letting the open needle pass the whole bore (3.14 mm²), the",
        "  fit reaches 6.9 % (`--full-bore-needle`); the sheets keep Eq. 8 as",
        "  printed.",
        "",
        "## Damper 1 and the sensitivity (damper 2)",
        "",
        "![damper 1](figures/seed004_damper1_curves.png)",
        "",
        "![clamp radius](figures/seed004_clamp_radius.png)",
        "",
        "![shim thickness](figures/seed004_shim_thickness.png)",
        "",
        "Damper 2 uses damper 1's chosen values (the paper reports no force for",
        "it). A larger clamp radius stiffens the stack and raises the damping force",
        "(Fig. 8); thicker shims raise it too (Fig. 9), stiffness growing like t³.",
        "",
    ]
    out = ROOT / "docs" / "validation" / "seed004_monotube.md"
    out.write_text("\n".join(lines), encoding="utf-8")
    for r in rows:
        print(
            f"{r.configuration:26s} {r.quantity:24s} {r.paper_N:6.0f} {r.model_N:7.0f}"
            f" {100 * r.error:+6.1f} %"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
