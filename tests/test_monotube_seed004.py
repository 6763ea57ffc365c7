"""Seed 004 section 5 reproduced by the monotube model, and the sensitivity of
Figures 8-9 (see examples/validation/seed004_monotube.py)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _script():
    path = ROOT / "examples" / "validation" / "seed004_monotube.py"
    spec = importlib.util.spec_from_file_location("seed004_monotube", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["seed004_monotube"] = mod
    spec.loader.exec_module(mod)
    return mod


V = _script()


@pytest.fixture(scope="module")
def rows():
    return V.paper_comparison()


def test_every_force_within_10_percent_of_the_paper(rows):
    # Section 5, damper 1: one set of chosen parameters (fitted by
    # examples/validation/seed004_fit.py) for needle closed and open.
    assert len(rows) == 6
    for r in rows:
        assert abs(r.error) < 0.10, (r.configuration, r.quantity, r.model_N, r.paper_N)
    # The low-speed and compression pairs fit closer; the rebound pair at
    # 0.4 m/s is what limits (docs/validation/seed004_monotube.md).
    for r in rows:
        if "rebound" not in r.quantity:
            assert abs(r.error) < 0.06, (r.configuration, r.quantity, r.model_N, r.paper_N)


def test_the_needle_lowers_every_force(rows):
    by = {(r.configuration, r.quantity): r.model_N for r in rows}
    for q in ("low-speed maximum", "compression at 0.4 m/s", "rebound at 0.4 m/s"):
        assert by[("damper 1, needle open", q)] < by[("damper 1, needle closed", q)]
    # With the needle open the low-speed force falls to about a third (369 -> 128 N).
    ratio = (
        by[("damper 1, needle open", "low-speed maximum")]
        / by[("damper 1, needle closed", "low-speed maximum")]
    )
    assert 0.3 < ratio < 0.45, ratio


def test_closed_and_open_sheets_differ_in_the_clicks_only():
    closed = V.damper_section("seed004_damper1_closed.toml")
    opened = V.damper_section("seed004_damper1_open.toml")
    assert (closed["needle"]["clicks"], opened["needle"]["clicks"]) == (0, 30)
    for d in (closed, opened):
        for key in ("name", "description"):
            d.pop(key, None)
        d["needle"].pop("clicks")
    assert closed == opened


@pytest.mark.parametrize(
    "sheet",
    ["seed004_damper1_closed.toml", "seed004_damper1_open.toml", "seed004_damper2_open.toml"],
)
def test_chosen_discharge_coefficients_are_physically_plausible(sheet):
    d = V.damper_section(sheet)
    cds = [
        d["needle"]["cd_rebound"],
        d["needle"]["cd_compression"],
        d["rebound_valve"]["discharge_coefficient"],
        d["compression_valve"]["discharge_coefficient"],
        d["bleed"]["discharge_coefficient"],
    ]
    assert all(0.5 <= cd <= 0.9 for cd in cds), cds
    for key in ("rebound_valve", "compression_valve"):
        assert 0.0 <= d[key]["preload"] <= 0.4e-3


def test_the_document_holds_the_computed_table(rows):
    doc = (ROOT / "docs" / "validation" / "seed004_monotube.md").read_text(encoding="utf-8")
    for r in rows:
        assert f"| {r.paper_N:.0f} | {r.model_N:.0f} |" in doc


def test_larger_clamp_radius_raises_the_damping_force():
    # Fig. 8: a larger clamp radius stiffens the stack.
    d2 = V.damper_section("seed004_damper2_open.toml")
    speeds = np.array([0.3, 0.4])
    forces = [V.damping_curve(V.with_clamp_radius(d2, b), speeds) for b in V.CLAMP_RADII]
    for (r_lo, c_lo), (r_hi, c_hi) in zip(forces, forces[1:], strict=False):
        assert np.all(r_hi > r_lo * 1.02)
        assert np.all(c_hi < c_lo)  # compression forces are negative


def test_thicker_shims_raise_the_damping_force():
    # Fig. 9.
    d2 = V.damper_section("seed004_damper2_open.toml")
    speeds = np.array([0.3, 0.4])
    forces = [V.damping_curve(V.with_thickness(d2, t), speeds) for t in V.THICKNESSES]
    for (r_lo, c_lo), (r_hi, c_hi) in zip(forces, forces[1:], strict=False):
        assert np.all(r_hi > r_lo * 1.02)
        assert np.all(c_hi < c_lo)
