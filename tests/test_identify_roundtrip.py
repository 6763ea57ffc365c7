"""Round trips: simulate each model with known parameters under seed 002's test grid
(a subset of 0.5-2.5 Hz × 5-20 mm) and, for the adjustable model, under current
steps; add 1 % noise; fit; recover each parameter within 2 % or within its 95 %
confidence interval. With 16-26 parameters checked at once, "within its CI" uses
3.3 standard errors (95 % for the family of up to 50 parameters, Šidák), not 1.96:
one parameter in twenty would otherwise fall outside by chance."""

from __future__ import annotations

import numpy as np
import pytest
import tomllib
from conftest import EXAMPLES
from test_identify_synthetic import simulated, sine_record

from damperlab.identify import fit
from damperlab.identify.adjustable_fit import normalise_scaled
from damperlab.identify.keys import get_value
from damperlab.identify.toml_text import dump_toml

#: Standard errors allowed for the family of parameters of one fit (Šidák, 95 %).
FAMILY_Z = 3.3
GRID = [(0.005, 0.5), (0.01, 1.5), (0.02, 2.5), (0.015, 1.0)]

QUADRANT = """schema = 1
[damper]
name = "truth"
model = "quadrant"
[damper.q1]
c1 = 9000.0
c2 = 6000.0
c3 = 60.0
c4 = 0.45
[damper.q2]
c1 = 12000.0
c2 = 8000.0
c3 = 80.0
c4 = 0.5
[damper.q3]
c1 = 4000.0
c2 = 20000.0
c3 = -40.0
c4 = 2.0
[damper.q4]
c1 = 5000.0
c2 = 30000.0
c3 = -50.0
c4 = 2.5
"""


def _check(result, truth, keys=None, rel=0.02):
    bad = []
    for p in result.params:
        if keys is not None and p.key not in keys:
            continue
        true = get_value(truth, p.key)
        ok_rel = abs(p.value - true) <= rel * abs(true)
        ok_ci = p.std_error is not None and abs(p.value - true) <= FAMILY_Z * p.std_error
        if not (ok_rel or ok_ci):
            bad.append(
                f"{p.key}: true {true:.5g}, fitted {p.value:.5g}, std error {p.std_error:.3g}"
            )
    assert not bad, "\n".join(bad)


def test_quadrant_round_trip():
    recs = [simulated(QUADRANT, sine_record(a, f), seed=1 + i) for i, (a, f) in enumerate(GRID)]
    r = fit("quadrant", recs)
    assert r.converged
    _check(r, tomllib.loads(QUADRANT))
    assert r.overall["nrmse"] < 0.005


def _adjustable_truth(with_response: bool) -> dict:
    truth = tomllib.loads((EXAMPLES / "dampers/semi_active/cdc_adjustable.toml").read_text())
    st = truth["damper"]["static"]
    st["velocity"] = [-0.3, -0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2, 0.3]
    st["force"] = [-900.0, -760.0, -520.0, -330.0, 0.0, 380.0, 700.0, 1100.0, 1400.0]
    if not with_response:
        del truth["damper"]["response"]
    normalise_scaled(truth, 1.0)  # K_I(I_mid = 1 A) = 1, the fit's normalisation
    return truth


def test_adjustable_round_trip_sines_and_current_steps():
    truth = _adjustable_truth(True)
    text = dump_toml(truth)
    recs = [
        simulated(text, sine_record(a, f, current=i), seed=10 * k + j)
        for k, (a, f) in enumerate([(0.005, 2.5), (0.02, 2.5), (0.02, 0.5)])
        for j, i in enumerate((0.4, 1.6))
    ]
    fs = 2000.0
    for k, offset in enumerate((0.0, 0.065)):
        t = np.arange(0.0, 2 / 1.5, 1 / fs)
        u = np.where(((t + offset) // 0.13) % 2 == 0, 0.4, 1.6)
        rec = sine_record(0.02, 1.5, fs=fs, current=u)
        recs.append(simulated(text, rec, seed=99 + k))
    r = fit(
        "adjustable",
        recs,
        static_form="scaled",
        velocity_grid=truth["damper"]["static"]["velocity"],
    )
    assert r.converged, r.stages
    _check(r, truth)
    assert r.overall["nrmse"] < 0.005


# The Bouc-Wen round trip (n and eta free): tests/test_identify_bouc_wen_roundtrip.py.


def test_bouc_wen_default_start_is_derived_from_the_data():
    text = (EXAMPLES / "dampers/semi_active/mr_bouc_wen.toml").read_text()
    recs = [
        simulated(text, sine_record(0.01, 2.5, current=i), seed=j) for j, i in enumerate((0.0, 1.0))
    ]
    r = fit("bouc_wen", recs)
    assert r.overall["nrmse"] < 0.01
    assert r.param("damper.c0_a").value == pytest.approx(2100.0, rel=0.05)
