"""Round trip of the modified Bouc-Wen model (Spencer et al. 1997) with ``n`` and
``η`` identified.

The model is simulated with known parameters on part of seed 002's test grid
(0.5-2.5 Hz × 5-20 mm) at 0 and 1 A and on a step-response record (the
``step-response`` protocol: the current switched 0 ↔ 1 A mid-stroke, at the
velocity peaks, where the force responds most), 1 % noise is added, and the
model is fitted from the data-derived start with the default keys: ``n`` and
``eta`` free (``n`` starts at 2, ``η`` at 190 s⁻¹, both away from the truth),
``A`` held as the gauge of ``z``. Every parameter is recovered within 2 % or
within its confidence interval; with 13 parameters checked at once "within its
CI" is 3.3 standard errors (Šidák, as in tests/test_identify_roundtrip.py).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import tomllib
from conftest import EXAMPLES
from test_identify_synthetic import sine_record

from damperlab.identify import fit
from damperlab.identify.bouc_wen_fit import (
    DEFAULT_FREE,
    default_free,
    shape_coordinates,
    shape_parameters,
)
from damperlab.identify.keys import get_value
from damperlab.identify.records import fit_data
from damperlab.identify.toml_text import dump_toml
from damperlab.protocols.step_response import step_response_protocol
from damperlab.record import Channel, TestRecord
from damperlab.replay import replay
from damperlab.sheet.loader import parse_sheet

#: Standard errors allowed for the family of parameters of one fit (Šidák, 95 %).
FAMILY_Z = 3.3
#: (amplitude m, frequency Hz) of seed 002's grid used, at each constant current.
GRID = [(0.01, 2.5), (0.005, 1.0), (0.02, 0.5)]
CURRENTS = (0.0, 1.0)


def _truth() -> dict:
    """Spencer et al.'s Table 1 (examples/dampers/semi_active/mr_bouc_wen.toml) with
    the keys the start gets right by construction moved away from it: n = 2.5 (start
    2), η = 120 s⁻¹ (start 190), γ ≠ β (start γ = β), x0 = 10 mm (start 0), and
    c1_b ten times Spencer's so that it changes c1 by 10 % over the current range."""
    truth = tomllib.loads((EXAMPLES / "dampers/semi_active/mr_bouc_wen.toml").read_text())
    truth["damper"].update(
        {"n": 2.5, "eta": 120.0, "gamma": 3.0e6, "beta": 2.0e6, "x0": 0.01, "c1_b": 2950.0}
    )
    return truth


def _measured(sheet_text: str, rec: TestRecord, seed: int) -> TestRecord:
    """``rec`` with the sheet's force, simulated far tighter than the fit's own runs
    (so the data hold no solver error), plus white noise of 1 % of its std."""
    rp = replay(parse_sheet(sheet_text), rec, solver="dopri5", rtol=1e-10, atol=1e-14)
    f = np.asarray(rp.force)
    f = f + 0.01 * np.std(f) * np.random.default_rng(seed).standard_normal(f.size)
    return TestRecord({**rec.channels, "force": Channel("force", "N", f)}, dict(rec.metadata))


def _step_record() -> TestRecord:
    """The step-response protocol at 10 mm / 2.5 Hz: one settled cycle at each current
    between the four mid-stroke switches 0 → 1 → 0 A (rebound, then compression)."""
    drive = step_response_protocol(
        amplitudes_m=0.01,
        frequencies_Hz=2.5,
        current_low_A=0.0,
        current_high_A=1.0,
        settle_cycles=1,
        ramp_cycles=0,
        sample_rate_Hz=1000.0,
    ).generate()
    ch = {
        "time": Channel("time", "s", drive.time),
        "displacement": Channel("displacement", "m", drive.displacement),
        "velocity": Channel("velocity", "m/s", drive.velocity),
        "current": Channel("current", "A", drive.control),
    }
    return TestRecord(ch, {"source": "step response 10 mm 2.5 Hz 0-1 A"})


@pytest.fixture(scope="module")
def records():
    text = dump_toml(_truth())
    recs = [
        _measured(text, sine_record(a, f, current=i), seed=10 * k + j)
        for k, (a, f) in enumerate(GRID)
        for j, i in enumerate(CURRENTS)
    ]
    recs.append(_measured(text, _step_record(), seed=99))
    return recs


@pytest.fixture(scope="module")
def result(records):
    return fit("bouc_wen", records)


def test_n_and_eta_are_free_by_default_eta_only_with_current_steps(records):
    fd = fit_data(records, True)
    assert default_free(fd) == (*DEFAULT_FREE, "eta")
    assert "n" in DEFAULT_FREE and "a" not in DEFAULT_FREE
    # At constant current the effective current is the command: eta is held.
    assert default_free(fd[:-1]) == DEFAULT_FREE


def test_shape_coordinates_invert():
    gamma, beta = shape_parameters(301.0, *shape_coordinates(301.0, 3.0e6, 2.0e6, 2.5), 2.5)
    assert gamma == pytest.approx(3.0e6, rel=1e-12)
    assert beta == pytest.approx(2.0e6, rel=1e-12)
    # z_max = (A/(β+γ))^(1/n): Spencer's shape gives 6.4 mm.
    lz, rho = shape_coordinates(301.0, 3.63e6, 3.63e6, 2.0)
    assert np.exp(lz) == pytest.approx(6.44e-3, rel=1e-3) and rho == 0.0


def test_bouc_wen_round_trip_with_n_and_eta(result):
    truth = _truth()
    assert result.converged, result.stages
    keys = {p.key for p in result.params}
    assert keys == {f"damper.{k}" for k in (*DEFAULT_FREE, "eta")}
    # A held, and the fit says why.
    assert any("gauge" in s and "a = 301 held" in s for s in result.stages), result.stages
    assert tomllib.loads(result.sheet_text)["damper"]["a"] == 301.0
    bad = []
    for p in result.params:
        true = get_value(truth, p.key)
        ok_rel = abs(p.value - true) <= 0.02 * abs(true)
        ok_ci = abs(p.value - true) <= FAMILY_Z * p.std_error
        if not (ok_rel or ok_ci):
            bad.append(
                f"{p.key}: true {true:.5g}, fitted {p.value:.5g}, std error {p.std_error:.3g}"
            )
    assert not bad, "\n".join(bad)
    # The data pin n and eta (the CI rule does not pass them by wide intervals), and
    # both moved from their start to the truth.
    n, eta = result.param("damper.n"), result.param("damper.eta")
    assert n.std_error < 0.02 * n.value and eta.std_error < 0.01 * eta.value
    assert n.initial == 2.0 and n.value == pytest.approx(2.5, rel=0.02)
    assert eta.initial == 190.0 and eta.value == pytest.approx(120.0, rel=0.02)
    # Noise floor: 1 % of the force's std is ~0.3 % of its range.
    assert result.overall["nrmse"] < 0.004


def test_user_free_keys_keep_the_plain_coordinates(records):
    """With γ held the shape coordinates do not apply: the fit runs on the keys
    themselves and still recovers the others from a start 10 % off."""
    truth = _truth()
    init = copy.deepcopy(truth)
    free = ["alpha_a", "alpha_b", "n", "eta"]
    for k in free:
        init["damper"][k] *= 1.1
    r = fit("bouc_wen", records, init=init, free=free)
    assert r.converged
    assert "shape" not in r.message and "ln z_max" not in r.message
    for p in r.params:
        true = get_value(truth, p.key)
        assert abs(p.value - true) <= max(0.02 * abs(true), FAMILY_Z * p.std_error), p
