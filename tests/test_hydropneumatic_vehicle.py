"""The hydropneumatic unit in a vehicle, its valves commanded by signals: valve 3
by the damper's ``control``, the bypass valves by ``controls`` (seed 003, issue
"Physical damper models III": "use it in vehicle simulation with the valves
commanded by a controller's signal")."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import EXAMPLES

from damperlab import _core
from damperlab.sheet import load_sheet

SHEET = EXAMPLES / "dampers" / "physical" / "hydropneumatic_seed003.toml"


def _ride(controls=None, control=0.0, t_end=4.0):
    model = load_sheet(SHEET).build()
    damper = {"model": model, "control": control}
    if controls is not None:
        damper["controls"] = controls
    car = _core.Vehicle.quarter_car(m_s=400.0, m_u=45.0, k_s=1.0, k_t=2.5e5, damper=damper)
    t = np.arange(0.0, t_end, 1e-3)
    # A 1.2 Hz road harmonic of 20 mm under the tyre (near the body's bounce).
    out = _core.ride_simulate(car, t, harmonic=([0.02], 1.2, [0.0]))
    return t, out


def test_bypass_commands_set_the_damping_in_the_vehicle():
    t, soft = _ride({"bypass_1": 1.0, "bypass_2": 1.0})
    _, hard = _ride({"bypass_1": 0.0, "bypass_2": 0.0})
    last = t > 2.0

    # High damping (bypasses closed): the velocity term of F ≈ k x + c v + F0 (least
    # squares over the last two seconds) is larger; the gas spring is the same.
    def k_and_c(out):
        x, v = out["damper_x"][0, last], out["damper_v"][0, last]
        f = out["damper_force"][0, last]
        a = np.column_stack([x, v, np.ones_like(x)])
        (k, c, _), *_ = np.linalg.lstsq(a, f, rcond=None)
        return k, c  # rebound (v > 0) force is tension: F = +c v

    (_, c_soft), (_, c_hard) = k_and_c(soft), k_and_c(hard)
    assert c_soft > 0.0
    assert c_hard > 1.5 * c_soft, (c_soft, c_hard)
    # Without controls the sheet's settings hold (the example: bypasses open).
    _, default = _ride()
    np.testing.assert_allclose(default["damper_force"], soft["damper_force"], rtol=0, atol=1e-6)


def test_a_bypass_signal_switches_during_the_ride():
    t = np.arange(0.0, 4.0, 1e-3)
    closing = (t, np.where(t < 2.0, 1.0, 0.0))
    _, switched = _ride({"bypass_1": closing, "bypass_2": 1.0})
    _, soft = _ride({"bypass_1": 1.0, "bypass_2": 1.0})
    before = t < 1.9
    np.testing.assert_allclose(
        switched["damper_force"][0, before], soft["damper_force"][0, before], rtol=0, atol=1e-6
    )
    after = t > 2.5
    diff = switched["damper_force"][0, after] - soft["damper_force"][0, after]
    assert np.max(np.abs(diff)) > 50.0


def test_unknown_channel_is_refused_with_its_name():
    with pytest.raises(Exception, match="bypass_9"):
        _ride({"bypass_9": 1.0})
