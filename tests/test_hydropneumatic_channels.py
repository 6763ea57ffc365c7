"""The seed 003 hydropneumatic unit's three valve commands as control channels:
valve 3 on channel 0 (the record's ``current``), bypass valves 1 and 2 on the
channels ``bypass_1``/``bypass_2`` (defaults: the sheet's settings), each switching
0 -> 0.05 -> 0.95 -> 1 at 0.5, 1, 1.5 response times (seed 003 section 3.1); the
protocols that command them; the FMU inputs."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from damperlab import _core
from damperlab.bench import run
from damperlab.protocols.incremental_compression import IncrementalCompressionUnit
from damperlab.protocols.protocol import Protocol
from damperlab.protocols.segment import Hold, Ramp
from damperlab.protocols.triangle import TriangleUnit, constant_speed
from damperlab.protocols.vda import ProtocolError
from damperlab.record import Channel, TestRecord
from damperlab.replay import replay
from damperlab.sheet.loader import load_sheet, parse_sheet

SHEET = (
    Path(__file__).resolve().parents[1] / "examples/dampers/physical/hydropneumatic_seed003.toml"
)
AREA = 1.934e-3
FLOW = [-2.0e-3, -1.0e-3, -0.3e-3, 0.0, 0.3e-3, 1.0e-3, 2.0e-3]
CLOSED = PchipInterpolator(FLOW, [-5.0e6, -3.0e6, -1.4e6, 0.0, 1.4e6, 3.0e6, 5.0e6])
OPENED = PchipInterpolator(FLOW, [-1.25e6, -0.75e6, -0.35e6, 0.0, 0.35e6, 0.75e6, 1.25e6])
ADIABATIC = {"thermal_time_constant = 4.8   # s (paper": "thermal_time_constant = 1e6   # s (paper"}


def sheet_text(bypass_1: str = "open", bypass_2: str = "open", **changes: str) -> str:
    text = SHEET.read_text()
    changes = {
        'bypass_1 = "open"': f'bypass_1 = "{bypass_1}"',
        'bypass_2 = "open"': f'bypass_2 = "{bypass_2}"',
        **changes,
    }
    for old, new in changes.items():
        assert old in text
        text = text.replace(old, new)
    return text


def sheet(bypass_1: str = "open", bypass_2: str = "open", **changes: str):
    return parse_sheet(sheet_text(bypass_1, bypass_2, **changes))


def test_channels_are_named_with_the_sheet_defaults():
    m = sheet("closed", "open").build()
    ch = m.control_channels
    assert [c[0] for c in ch] == ["valve_3", "bypass_1", "bypass_2"]
    assert [c[2] for c in ch] == [0.0, 0.0, 1.0]
    assert all(c[1] == "" for c in ch)
    assert "current" in ch[0][3] and "low damping" in ch[1][3]
    assert m.n_states == 8


def _multisine(fs: float = 1000.0, duration: float = 4.0):
    t = np.arange(int(duration * fs) + 1) / fs
    comps = [(0.02, 0.75), (0.006, 3.25), (0.002, 7.25)]
    x = sum(a * np.sin(2 * np.pi * f * t) for a, f in comps)
    v = sum(a * 2 * np.pi * f * np.cos(2 * np.pi * f * t) for a, f in comps)
    u = ((t > 1.0) & (t < 2.5)).astype(float)
    return t, x, v, u


#: Force (N) and P_3 (Pa) of the model before the bypass valves became channels
#: (bypass valves fixed by the sheet), Dormand-Prince rtol 1e-9, atol 1e-13, at
#: these samples of :func:`_multisine`.
REFERENCE_SAMPLES = [250, 800, 1200, 1700, 2300, 2600, 3100, 3900]
REFERENCE = {
    ("closed", "open"): (
        [-3561.67135, -16004.7637, -7736.17729, -7458.20776]
        + [-9191.79812, -7557.90271, -4787.62355, -9591.35956],
        [4.0e6, 4.0e6, 4121377.19, 3921246.92, 4817363.55, 4096583.09, 4094117.71, 4090669.98],
    ),
    ("open", "closed"): (
        [-5191.68047, -14048.5302, -7752.16681, -7242.45688]
        + [-10066.1218, -6801.44386, -4059.06447, -8321.75911],
        [4.0e6, 4.0e6, 4111466.74, 3845091.0, 5288878.69, 4256634.77, 4249636.56, 4239849.77],
    ),
}


@pytest.mark.parametrize(("b1", "b2"), list(REFERENCE))
def test_without_the_channels_the_sheet_settings_hold_as_before(b1, b2):
    m = sheet(b1, b2).build()
    t, x, v, u = _multisine()
    tight = {"solver": "dopri5", "rtol": 1e-9, "atol": 1e-13}
    res = _core.simulate(m, t, x, v, u, **tight)
    force, p3 = REFERENCE[b1, b2]
    i = REFERENCE_SAMPLES
    # Two more (constant) progress states change the solver's error norm, no more.
    np.testing.assert_allclose(res["force"][i], force, rtol=0, atol=0.5)
    np.testing.assert_allclose(res["outputs"]["pressure_3"][i], p3, rtol=0, atol=50.0)
    o = res["outputs"]
    assert np.all(o["valve_fraction_1"] == (b1 == "open"))
    assert np.all(o["valve_fraction_2"] == (b2 == "open"))
    # The channels given at the defaults are the same run.
    c = [np.full(t.size, float(b == "open")) for b in (b1, b2)]
    again = _core.simulate(m, t, x, v, u, controls=c, **tight)
    np.testing.assert_array_equal(again["force"], res["force"])
    # Commanding the other setting changes the damping: bypass 1 carries the flow
    # while valve 3 is closed.
    flipped = [1.0 - a for a in c]
    other = _core.simulate(m, t, x, v, u, controls=flipped, **tight)
    assert np.max(np.abs(other["force"] - res["force"])) > 500.0


def test_bypass_switched_by_its_channel_follows_the_response_time_schedule():
    """Constant response time (equal points): f_1 passes 0.05/0.95/1 at 0.5/1/1.5 t_r
    after the command, and the damper drop P_1 - P_2 is the blend at q_1 = q."""
    tr = 0.04
    flat = {
        "response_time = [0.060, 0.050, 0.040, 0.035, 0.034]": (
            f"response_time = [{tr}, {tr}, {tr}, {tr}, {tr}]"
        )
    }
    m = sheet(**flat).build()
    fs = 10000.0
    t = np.arange(int(0.2 * fs) + 1) / fs
    v = np.full(t.size, -0.15)
    x = v * t
    b1 = np.where((t >= 0.02 - 1e-9) & (t < 0.12 - 1e-9), 0.0, 1.0)
    res = _core.simulate(m, t, x, v, np.zeros(t.size), controls=[b1, np.ones(t.size)])
    o = res["outputs"]
    f1 = o["valve_fraction_1"]
    t_close = 0.02 - 0.5 / fs  # the interpolated command crosses 0.5 half a sample early
    t_open = 0.12 - 0.5 / fs
    for k, f in ((0.5, 0.95), (1.0, 0.05), (1.5, 0.0)):
        assert np.interp(t_close + k * tr, t, f1) == pytest.approx(f, abs=2e-3)
    for k, f in ((0.5, 0.05), (1.0, 0.95), (1.5, 1.0)):
        assert np.interp(t_open + k * tr, t, f1) == pytest.approx(f, abs=2e-3)
    assert np.all(f1[t < t_close] == 1.0) and np.all(f1[t > t_open + 1.5 * tr + 1e-3] == 1.0)
    q = AREA * -0.15
    drop = o["pressure_1"] - o["pressure_2"]
    np.testing.assert_allclose(drop, f1 * OPENED(q) + (1 - f1) * CLOSED(q), rtol=1e-6)
    # High damping in compression: the force is lower by A (P_do - P_dc)(q).
    base = _core.simulate(m, t, x, v, np.zeros(t.size))
    jump = AREA * (CLOSED(q) - OPENED(q))
    np.testing.assert_allclose(res["force"] - base["force"], (1 - f1) * jump, atol=1e-3 * -jump)


def test_constraint_and_flow_sum_hold_while_the_valves_switch():
    m = load_sheet(SHEET).build()
    t, x, v, u = _multisine(duration=6.0)
    b1 = (np.floor(t / 0.45) % 2 == 0).astype(float)
    b2 = (np.floor((t - 0.02) / 0.7) % 2 == 1).astype(float)
    u = (np.floor(t / 0.7) % 2 == 1).astype(float)  # valve 3 20 ms before bypass 2
    res = _core.simulate(m, t, x, v, u, controls=[b1, b2])
    o = res["outputs"]
    f1, f2, f3 = (o[f"valve_fraction_{i}"] for i in (1, 2, 3))
    for f in (f1, f2, f3):
        assert ((f > 0.05) & (f < 0.95)).sum() > 100
    assert ((f2 > 0) & (f2 < 1) & (f3 > 0) & (f3 < 1)).sum() > 50
    open_ = f3 > 0
    assert np.max(np.abs(o["constraint_residual"][open_])) < 1e-3  # Pa
    assert np.all(o["flow_2"][~open_] == 0)
    np.testing.assert_allclose(o["flow_1"] + o["flow_2"], AREA * v, rtol=1e-12, atol=1e-15)
    # The flows integrate the speed (default tolerances: rtol 1e-6).
    assert np.max(np.abs(o["displacement_from_flows"] - (x - x[0]))) < 5e-4 * 0.028
    # Bypass response times: the parabola at each damper's drop.
    for i, drop in ((1, o["pressure_1"] - o["pressure_2"]), (2, o["pressure_4"] - o["pressure_3"])):
        dp = np.clip(np.abs(drop), 0.5e6, 4.0e6)
        coef = np.polyfit([0.5e6, 1e6, 2e6, 3e6, 4e6], [0.060, 0.050, 0.040, 0.035, 0.034], 2)
        np.testing.assert_allclose(o[f"valve_{i}_response_time"], np.polyval(coef, dp), rtol=1e-9)


def test_protocol_gathers_the_segments_channel_commands():
    p = Protocol(
        "p",
        (
            Hold(1.0, 0.0),
            Ramp(0.0, -0.01, 0.01, 0.0, controls=(("bypass_1", 0.0, 0.0),)),
            Hold(1.0, -0.01, controls=(("bypass_1", 0.5, 1.0), ("bypass_2", 0.0, 0.3))),
            Hold(1.0, -0.01),
        ),
        sample_rate_Hz=4.0,
    )
    d = p.generate()
    # Before the first command: the first value; not commanded: the last one holds.
    b1 = np.r_[np.zeros(10), np.ones(7)]
    np.testing.assert_array_equal(d.extra_controls["bypass_1"], b1)
    np.testing.assert_array_equal(d.extra_controls["bypass_2"], np.full(17, 0.3))
    assert d.control is None
    assert TriangleUnit().generate().generate().extra_controls == {}


def _triangle_options(speed: float, valve_3: float | None, **more) -> dict:
    amplitude = 0.03
    return {
        "amplitude_m": amplitude,
        "speed_m_s": speed,
        "cycles": 2,
        "reversal_s": min(0.03, amplitude / speed / 4),
        "sample_rate_Hz": 2000.0 if speed > 0.05 else 400.0,
        "current_A": valve_3,
        **more,
    }


@pytest.mark.parametrize("speed", [0.02, 0.2])
@pytest.mark.parametrize("valve_3", [None, 1.0], ids=["stiff", "soft"])
def test_triangle_commands_the_damping_through_the_bypass_channels(speed, valve_3):
    """Seed 003 section 4: triangles at low and high speed, stiff and soft spring,
    low and high damping; the damping set by the bypass channels on the low-damping
    sheet equals the sheet set to high damping."""
    unit = TriangleUnit()
    low_sheet, high_sheet = sheet(**ADIABATIC), sheet("closed", "closed", **ADIABATIC)
    p_low = unit.generate(_triangle_options(speed, valve_3))
    p_high = unit.generate(_triangle_options(speed, valve_3, bypass_1="closed", bypass_2=0.0))
    assert p_high.parameters["bypass_1"] == 0.0 and p_high.parameters["bypass_2"] == 0.0
    rec = run(low_sheet, p_high, progress=False)
    assert np.all(rec["bypass_1"] == 0.0) and np.all(rec["valve_fraction_1"] == 0.0)
    ref = run(high_sheet, p_low, progress=False)
    np.testing.assert_allclose(rec.force, ref.force, rtol=0, atol=1e-6 * np.ptp(ref.force))
    high = constant_speed(rec).damping_force_difference_N
    low = constant_speed(run(low_sheet, p_low, progress=False)).damping_force_difference_N
    assert high > 2 * low > 0
    if valve_3 is None and speed > 0.1:
        # Valve 3 closed: the strut flow passes damper 1 alone (q_1 = q).
        q = AREA * speed
        assert high == pytest.approx(AREA * (CLOSED(q) - CLOSED(-q)), rel=0.01)
        assert low == pytest.approx(AREA * (OPENED(q) - OPENED(-q)), rel=0.01)


def test_triangle_switching_the_bypass_mid_run():
    """``bypass_switch_s``: low damping first, high after the switch; the cycles before
    and after match the fixed settings, the valve closing over 1.5 response times."""
    unit = TriangleUnit()
    low_sheet, high_sheet = sheet(**ADIABATIC), sheet("closed", "closed", **ADIABATIC)
    base = _triangle_options(0.2, None) | {"cycles": 3}
    fixed = unit.generate(base)
    switch = fixed.segments[0].cycle_windows()[1][1] - 0.05  # before cycle 2
    p = unit.generate(
        base | {"bypass_1": "closed", "bypass_2": "closed", "bypass_switch_s": switch}
    )
    assert p.parameters["bypass_switch_s"] == switch
    rec = run(low_sheet, p, progress=False)
    t, b1, f1 = rec.time, rec["bypass_1"], rec["valve_fraction_1"]
    assert np.all(b1[t < switch - 1e-9] == 1.0) and np.all(b1[t >= switch] == 0.0)
    assert np.all(rec["bypass_2"] == b1)
    # Response time 60 ms at the smallest drops, 34 ms at the largest.
    assert np.all(f1[t < switch] == 1.0) and np.all(f1[t > switch + 1.5 * 0.061] == 0.0)
    assert np.sum((f1 > 0.05) & (f1 < 0.95)) > 0.5 * 0.034 * 2000
    results = {
        "low": run(low_sheet, fixed, progress=False),
        "high": run(high_sheet, fixed, progress=False),
    }
    diffs = {}
    for name, cycle in (("low", 1), ("high", 3)):
        c = [c for c in rec.cycles if c.index == cycle]
        got = constant_speed(rec, cycles=c).damping_force_difference_N
        diffs[name] = constant_speed(results[name], cycles=c).damping_force_difference_N
        assert got == pytest.approx(diffs[name], rel=1e-3), name
    assert diffs["high"] > 2 * diffs["low"]
    with pytest.raises(ProtocolError, match="bypass_switch"):
        unit.generate(base | {"bypass_switch_s": 0.5})
    with pytest.raises(ProtocolError, match="before the end"):
        unit.generate(base | {"bypass_1": 1.0, "bypass_switch_s": 100.0})
    with pytest.raises(ProtocolError, match="open, closed"):
        unit.generate(base | {"bypass_1": "half"})


def test_incremental_compression_with_high_damping_by_channel():
    """The incremental compression test (seed 003 ran it at low damping) with the
    bypass valves closed by the protocol: the first ramp's force is lower by
    A (P_dc - P_do)(q) exactly (the gas sees the same flow), the thermal time
    constant is still recovered."""
    unit = IncrementalCompressionUnit()
    s = load_sheet(SHEET)
    opts = {"settle_s": 12.0, "open_s": 6.0, "steps": 1}
    low = run(s, unit.generate(opts), progress=False)
    high = run(
        s, unit.generate(opts | {"bypass_1": "closed", "bypass_2": "closed"}), progress=False
    )
    assert np.all(high["bypass_1"] == 0.0) and np.all(high["bypass_2"] == 0.0)
    assert "bypass_1" not in low
    ramp = next(p for p in high.phases if p.kind == "ramp")
    sl = high.window(ramp.t_start, ramp.t_end)
    q = AREA * high.velocity[sl]
    np.testing.assert_allclose(
        high.force[sl] - low.force[sl],
        AREA * (CLOSED(q) - OPENED(q)),
        rtol=1e-3,
        atol=1e-3,
    )
    assert np.min(high.force[sl] - low.force[sl]) < -100.0
    result = unit.analyse(high)[0]
    assert abs(result.thermal_time_constant_s / 4.8 - 1) < 0.03
    with pytest.raises(ProtocolError, match="protocol.bypass_2"):
        unit.generate({"bypass_2": "shut"})


# --- FMU ---------------------------------------------------------------------------------

FMU_DRIVE = """
import json, sys
import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
ARGS = json.loads(sys.stdin.read())
md = read_model_description(ARGS["fmu"])
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(ARGS["fmu"]),
                modelIdentifier=md.coSimulation.modelIdentifier, instanceName="hp")
vr = {v.name: v.valueReference for v in md.modelVariables}
t = np.array(ARGS["t"])
inputs = {k: np.array(ARGS[k]) for k in ("displacement", "velocity", "valve_3", "bypass_1")}
ins = [vr[k] for k in inputs]
fmu.instantiate()
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.setReal(ins, [a[0] for a in inputs.values()])
fmu.exitInitializationMode()
outs = [vr["force"], vr["valve_fraction_1"], vr["valve_fraction_2"]]
rows = [fmu.getReal(outs)]
for k in range(len(t) - 1):
    h = t[k + 1] - t[k]
    fmu.setReal(ins, [a[k] for a in inputs.values()])
    slopes = [(a[k + 1] - a[k]) / h for a in inputs.values()]
    fmu.setRealInputDerivatives(ins, [1] * len(ins), slopes)
    fmu.doStep(t[k], h)
    rows.append(fmu.getReal(outs))
fmu.terminate()
fmu.freeInstance()
print(json.dumps({"rows": rows}))
"""


@pytest.fixture
def fmu_export():
    """``damperlab.fmu.export_fmu``, with FMPy installed and the FMU library built."""
    pytest.importorskip("fmpy", reason="FMPy (the reference FMI importer) is not installed")
    from damperlab import fmu

    try:
        fmu.locate_library()
    except FileNotFoundError as e:
        pytest.skip(str(e))
    return fmu.export_fmu


def _variables(path: Path) -> dict[str, tuple[str, str, str | None]]:
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    return {
        v.get("name"): (v.get("valueReference"), v.get("causality"), v.find("Real").get("start"))
        for v in root.find("ModelVariables")
    }


def test_fmu_exposes_the_valve_inputs_and_matches_replay(tmp_path, fmu_export):
    closed_2 = tmp_path / "hp.toml"
    closed_2.write_text(sheet_text("open", "closed"))
    fmu = fmu_export(closed_2, tmp_path / "hp.fmu", fmi_version=2)
    var = _variables(fmu)
    assert var["valve_3"] == ("4", "input", "0.0")
    assert var["bypass_1"] == ("10", "input", "1.0")
    assert var["bypass_2"] == ("11", "input", "0.0")
    assert "current" not in var
    # A stroke with valve 3 opened at 0.5 s and bypass 1 closed from 0.3 to 0.9 s
    # (bypass 2 left at its start value, closed).
    fs = 1000.0
    t = np.arange(int(1.2 * fs) + 1) / fs
    w = 2 * np.pi * 1.5
    x, v = 0.025 * np.sin(w * t), 0.025 * w * np.cos(w * t)
    valve_3 = (t >= 0.5).astype(float)
    bypass_1 = np.where((t >= 0.3) & (t < 0.9), 0.0, 1.0)
    args = {"displacement": x, "velocity": v, "valve_3": valve_3, "bypass_1": bypass_1}
    r = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(FMU_DRIVE)],
        input=json.dumps(
            {"fmu": str(fmu), "t": t.tolist()} | {k: a.tolist() for k, a in args.items()}
        ),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    rows = np.array(json.loads(r.stdout.strip().splitlines()[-1])["rows"])
    channels = {
        "time": Channel("time", "s", t),
        "displacement": Channel("displacement", "m", x),
        "velocity": Channel("velocity", "m/s", v),
        "current": Channel("current", "", valve_3),
        "bypass_1": Channel("bypass_1", "", bypass_1),
    }
    ref = replay(parse_sheet(closed_2.read_text()), TestRecord(channels=channels))
    scale = np.max(np.abs(ref.force))
    # Both integrate with Dormand-Prince at rtol 1e-6, atol 1e-9 (the FMU restarting
    # at every 1 ms step).
    np.testing.assert_allclose(rows[:, 0], ref.force, rtol=0, atol=1e-4 * scale)
    # The valve moves up to ~30/s; the step-size control places the switching instant
    # (a kink in d(sigma)/dt) within ~10 us in either.
    np.testing.assert_allclose(rows[:, 1], ref["valve_fraction_1"], rtol=0, atol=2e-3)
    assert np.all(rows[:, 2] == 0.0)
    f1 = rows[:, 1]
    assert np.all(f1[t < 0.3] == 1.0) and np.all(f1[(t > 0.4) & (t < 0.9)] == 0.0)
    assert np.all(f1[t > 1.0] == 1.0)
    # The bypass switching shows in the force: against a run with bypass 1 open.
    open_ref = replay(
        parse_sheet(closed_2.read_text()),
        TestRecord(channels={**channels, "bypass_1": Channel("bypass_1", "", np.ones(t.size))}),
    )
    assert np.max(np.abs(open_ref.force - rows[:, 0])) > 0.05 * scale
