"""The exported FMU run by an independent importer (FMPy), against damperlab's own
simulation of the same input.

Every FMPy check runs in its own subprocess (a logger callback in one FMU followed by
the default logger in another has crashed FMPy in one process). The check code prints
one JSON line that the test reads.

Input convention (docs/fmu.md): FMPy's ``simulate_fmu`` sets the inputs at ``t_k``
and records the outputs after the step, at ``t_{k+1}``, so an algebraic model's
recorded force at ``t_{k+1}`` is ``F(x_k, v_k)``: the reference is damperlab's force
shifted by one sample. With input derivatives (FMI 2.0,
``fmi2SetRealInputDerivatives``, driven here through FMPy's ``FMU2Slave``) the inputs
are the straight lines between samples and the force matches sample for sample.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmu_subprocess import library_or_skip, run_check

from damperlab import _core
from damperlab.fmu import export_fmu
from damperlab.protocols import standard_vda
from damperlab.sheet import load_sheet

pytest.importorskip("fmpy", reason="FMPy (the reference FMI importer) is not installed")

REPO = Path(__file__).resolve().parents[1]
SHEETS = REPO / "examples" / "dampers"

SEMI_ACTIVE = """schema = 1
[damper]
name = "Semi-active test damper"
model = "semi_active_linear"
c_min = 600.0
c_max = 4500.0
current_max = 1.6
dead_time = 0.006
time_constant = 0.010
"""

SERIES = """schema = 1
[damper]
name = "Linear damper with series stiffness"
model = "linear"
c = 1500.0
[damper.series]
stiffness = 2.0e6
"""


@pytest.fixture(scope="module", autouse=True)
def library() -> Path:
    return library_or_skip()


@pytest.fixture(scope="module")
def sheets(tmp_path_factory) -> dict[str, Path]:
    tmp = tmp_path_factory.mktemp("sheets")
    (tmp / "semi_active.toml").write_text(SEMI_ACTIVE)
    (tmp / "series.toml").write_text(SERIES)
    return {
        "linear": SHEETS / "linear_passenger.toml",
        "linear_gas": SHEETS / "linear_gas_friction.toml",
        "lookup": SHEETS / "lookup_compact_rear.toml",
        "quadrant": SHEETS / "quadrant_passenger.toml",
        "semi_active": tmp / "semi_active.toml",
        "series": tmp / "series.toml",
        "twin_tube": SHEETS / "twin_tube_compact_rear.toml",
    }


def sine_input(h: float = 1e-3) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.arange(0, 0.3 + h / 2, h)
    w = 2 * np.pi * 6.0
    return t, 0.03 * np.sin(w * t), 0.03 * w * np.cos(w * t)


def vda_input() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    vda = standard_vda(
        amplitude=0.02, speeds=[0.1, 0.5, 1.2], cycles=1, pause=0.02, sample_rate=1000.0
    )
    d = vda.generate()
    return d.time, d.displacement, d.velocity


def reference(sheet: Path, t, x, v, u=None) -> dict:
    return _core.simulate(load_sheet(sheet).build(), t, x, v, u)


SIMULATE_FMU = """
from fmpy import simulate_fmu
t, x, v = (np.array(ARGS[k]) for k in ("t", "x", "v"))
fields = [("time", float), ("displacement", float), ("velocity", float)]
sig = np.array(list(zip(t, x, v)), dtype=fields)
r = simulate_fmu(ARGS["fmu"], start_time=0.0, stop_time=float(t[-1]), step_size=ARGS["h"],
                 output_interval=ARGS["h"], input=sig, output=["force"])
print(json.dumps({"time": r["time"].tolist(), "force": r["force"].tolist()}))
"""


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("kind", ["linear", "linear_gas", "lookup", "quadrant"])
def test_simulate_fmu_matches_damperlab_for_algebraic_models(tmp_path, sheets, kind, version):
    fmu = export_fmu(sheets[kind], tmp_path / "d.fmu", fmi_version=version)
    for t, x, v in (sine_input(), vda_input()):
        ref = reference(sheets[kind], t, x, v)["force"]
        got = run_check(
            SIMULATE_FMU, fmu=str(fmu), t=t.tolist(), x=x.tolist(), v=v.tolist(), h=1e-3
        )
        force = np.array(got["force"])
        assert len(force) == len(t)
        np.testing.assert_allclose(got["time"], t, atol=1e-9)
        # Recorded at t_{k+1} from the inputs set at t_k.
        scale = np.max(np.abs(ref))
        np.testing.assert_allclose(force[1:], ref[:-1], rtol=1e-6, atol=1e-6 * scale)


DRIVE_WITH_DERIVATIVES = """
t, x, v = (np.array(ARGS[k]) for k in ("t", "x", "v"))
u = np.array(ARGS["u"]) if ARGS["u"] is not None else None
md, fmu, vr = open_fmu(ARGS["fmu"])
start(md, fmu)
ins = [vr["displacement"], vr["velocity"]] + ([vr["current"]] if u is not None else [])
def inputs(k):
    return [x[k], v[k]] + ([u[k]] if u is not None else [])
set_real(md, fmu, ins, inputs(0))
fmu.exitInitializationMode()
outs = [vr["force"]] + [vr[n] for n in ARGS["outputs"]]
rows = [get_real(md, fmu, outs)]
for k in range(len(t) - 1):
    h = t[k + 1] - t[k]
    set_real(md, fmu, ins, inputs(k))
    slopes = [(a[k + 1] - a[k]) / h for a in ([x, v] + ([u] if u is not None else []))]
    fmu.setRealInputDerivatives(ins, [1] * len(ins), slopes)
    fmu.doStep(t[k], h)
    rows.append(get_real(md, fmu, outs))
fmu.terminate()
fmu.freeInstance()
print(json.dumps({"rows": rows}))
"""


def test_stateful_models_match_damperlab_within_solver_tolerance(tmp_path, sheets):
    t, x, v = vda_input()
    cases = {
        "series": (None, ["hydraulic_force"]),
        "semi_active": (
            np.where(t > 0.1, 1.2, 0.2) + 0.3 * np.sin(2 * np.pi * 3 * t) ** 2,
            ["effective_current", "damping_coefficient"],
        ),
    }
    for kind, (u, outputs) in cases.items():
        fmu = export_fmu(sheets[kind], tmp_path / f"{kind}.fmu", fmi_version=2)
        ref = reference(sheets[kind], t, x, v, u)
        got = run_check(
            DRIVE_WITH_DERIVATIVES,
            fmu=str(fmu),
            t=t.tolist(),
            x=x.tolist(),
            v=v.tolist(),
            u=None if u is None else u.tolist(),
            outputs=outputs,
        )
        rows = np.array(got["rows"])
        scale = np.max(np.abs(ref["force"]))
        # Both integrate with Dormand-Prince at rtol 1e-6, atol 1e-9.
        np.testing.assert_allclose(rows[:, 0], ref["force"], rtol=0, atol=1e-4 * scale)
        for j, name in enumerate(outputs):
            r = np.asarray(ref["outputs"][name])
            np.testing.assert_allclose(rows[:, 1 + j], r, rtol=0, atol=1e-4 * np.max(np.abs(r)))


CURRENT_STEP = """
md, fmu, vr = open_fmu(ARGS["fmu"])
start(md, fmu)
set_real(md, fmu, [vr["velocity"], vr["current"]], [1.0, 0.0])
fmu.exitInitializationMode()
h, t, out = 1e-3, 0.0, []
for k in range(100):
    if k == 20:
        set_real(md, fmu, [vr["current"]], [1.6])
    fmu.doStep(t, h) if md.fmiVersion == "2.0" else fmu.doStep(t, h)
    t += h
    out.append([t] + list(get_real(md, fmu, [vr["force"], vr["effective_current"]])))
print(json.dumps({"rows": out}))
"""


@pytest.mark.parametrize("version", [2, 3])
def test_current_step_shows_dead_time_and_time_constant(tmp_path, sheets, version):
    fmu = export_fmu(sheets["semi_active"], tmp_path / "s.fmu", fmi_version=version)
    rows = np.array(run_check(CURRENT_STEP, fmu=str(fmu))["rows"])
    t, force, ie = rows.T
    t_step, dead, tau = 0.020, 0.006, 0.010
    # Nothing moves before the dead time has passed.
    assert np.all(force[t <= t_step + dead + 1e-9] == pytest.approx(600.0))
    # First-order lag after the dead time: i_e = 1.6 (1 - exp(-(t - t_step - T0) / Tz)).
    after = t > t_step + dead
    expect = 1.6 * (1 - np.exp(-(t[after] - t_step - dead) / tau))
    np.testing.assert_allclose(ie[after], expect, atol=1e-5)
    # Response time to 63 % of the force change = T0 + Tz.
    f63 = 600.0 + 0.632 * (4500.0 - 600.0)
    t63 = np.interp(f63, force[t > t_step], t[t > t_step]) - t_step
    assert t63 == pytest.approx(dead + tau, abs=1.5e-3)


RANDOM_STEPS = """
md, fmu, vr = open_fmu(ARGS["fmu"])
start(md, fmu)
fmu.exitInitializationMode()
rng = np.random.default_rng(ARGS["seed"])
ins = [vr["displacement"], vr["velocity"]] + ([vr["current"]] if "current" in vr else [])
outs = [vr[n] for n in vr if n not in ("displacement", "velocity", "current", "time")]
t, bad = 0.0, 0
for k in range(10_000):
    h = float(rng.uniform(1e-4, 2e-3))
    vals = [rng.uniform(-0.05, 0.05), rng.uniform(-1.5, 1.5)]
    vals += [rng.uniform(0, 1.6)] if len(ins) == 3 else []
    set_real(md, fmu, ins, vals)
    fmu.doStep(t, h)
    t += h
    bad += int(not np.all(np.isfinite(get_real(md, fmu, outs))))
fmu.terminate()
fmu.freeInstance()
print(json.dumps({"bad": bad, "t": t}))
"""


@pytest.mark.parametrize("kind", ["semi_active", "series", "lookup", "twin_tube"])
def test_ten_thousand_random_steps_no_error_no_nan(tmp_path, sheets, kind):
    fmu = export_fmu(sheets[kind], tmp_path / "r.fmu", fmi_version=2)
    got = run_check(RANDOM_STEPS, fmu=str(fmu), seed=7)
    assert got["bad"] == 0
    assert got["t"] > 5.0


TWO_INSTANCES = """
import threading
results = {}
def run(name, c):
    md, fmu, vr = open_fmu(ARGS["fmu"], name=name)
    start(md, fmu)
    set_real(md, fmu, [vr["velocity"], vr["current"]], [0.5, c])
    fmu.exitInitializationMode()
    t, out = 0.0, []
    for k in range(300):
        fmu.doStep(t, 1e-3)
        t += 1e-3
        out.append(get_real(md, fmu, [vr["force"]])[0])
    fmu.terminate()
    fmu.freeInstance()
    results[name] = out
# Side by side in one thread, interleaved step by step.
md, a, vra = open_fmu(ARGS["fmu"], name="left")
md, b, vrb = open_fmu(ARGS["fmu"], name="")
for f, c in ((a, 0.0), (b, 1.6)):
    start(md, f)
    set_real(md, f, [vra["velocity"], vra["current"]], [0.5, c])
    f.exitInitializationMode()
fa, fb, t = [], [], 0.0
for k in range(300):
    a.doStep(t, 1e-3); b.doStep(t, 1e-3); t += 1e-3
    fa.append(get_real(md, a, [vra["force"]])[0]); fb.append(get_real(md, b, [vrb["force"]])[0])
# And on two threads at once.
ths = [threading.Thread(target=run, args=(n, c)) for n, c in (("soft", 0.0), ("hard", 1.6))]
[th.start() for th in ths]
[th.join() for th in ths]
print(json.dumps({"a": fa, "b": fb, "soft": results["soft"], "hard": results["hard"]}))
"""


def test_two_instances_are_independent(tmp_path, sheets):
    fmu = export_fmu(sheets["semi_active"], tmp_path / "s.fmu", fmi_version=2)
    got = run_check(TWO_INSTANCES, fmu=str(fmu))
    assert got["a"][-1] == pytest.approx(0.5 * 600.0)
    assert got["b"][-1] == pytest.approx(0.5 * 4500.0)
    np.testing.assert_array_equal(got["soft"], got["a"])
    np.testing.assert_array_equal(got["hard"], got["b"])


ILLEGAL = """
from fmpy.fmi1 import FMICallException
res = {}
def expect_error(key, f):
    try:
        f()
        res[key] = "no error"
    except Exception as e:
        res[key] = type(e).__name__
md, fmu, vr = open_fmu(ARGS["fmu"])
fmu.instantiate()
get = fmu.getReal if md.fmiVersion == "2.0" else fmu.getFloat64
expect_error("get_before_init", lambda: get([vr["force"]]))
expect_error("step_before_init", lambda: fmu.doStep(0.0, 1e-3))
expect_error("exit_before_enter", lambda: fmu.exitInitializationMode())
start_ok = True
if md.fmiVersion == "2.0":
    fmu.setupExperiment(startTime=0.0); fmu.enterInitializationMode()
else:
    fmu.enterInitializationMode(startTime=0.0)
fmu.exitInitializationMode()
setter = fmu.setReal if md.fmiVersion == "2.0" else fmu.setFloat64
expect_error("set_output", lambda: setter([vr["force"]], [1.0]))
fmu.doStep(0.0, 1e-3)
fmu.terminate()
expect_error("step_after_terminate", lambda: fmu.doStep(1e-3, 1e-3))
res["get_after_terminate"] = float(get([vr["force"]])[0])
# A step from the wrong time is an error (Error state: only get, reset, free).
fmu.reset()
start(md, fmu)
fmu.exitInitializationMode()
expect_error("wrong_time", lambda: fmu.doStep(0.5, 1e-3))
expect_error("terminate_in_error", lambda: fmu.terminate())
res["get_in_error"] = float(get([vr["force"]])[0])
fmu.reset()
start(md, fmu)
fmu.exitInitializationMode()
fmu.doStep(0.0, 1e-3)
res["after_reset"] = "ok"
fmu.freeInstance()
md, bad, vr = open_fmu(ARGS["fmu"], guid="{00000000-0000-0000-0000-000000000000}")
expect_error("wrong_guid", lambda: bad.instantiate())
print(json.dumps(res))
"""


@pytest.mark.parametrize("version", [2, 3])
def test_illegal_call_sequences_get_errors_not_crashes(tmp_path, sheets, version):
    fmu = export_fmu(sheets["linear"], tmp_path / "l.fmu", fmi_version=version)
    res = run_check(ILLEGAL, fmu=str(fmu))
    for key in (
        "get_before_init",
        "step_before_init",
        "exit_before_enter",
        "set_output",
        "wrong_time",
        "terminate_in_error",
        "step_after_terminate",
    ):
        assert res[key] == "FMICallException", (key, res[key])
    assert res["wrong_guid"] != "no error"
    assert res["get_after_terminate"] == 0.0
    assert res["get_in_error"] == 0.0
    assert res["after_reset"] == "ok"


def test_fmpy_example_runs(tmp_path):
    r = subprocess.run(
        [sys.executable, str(REPO / "examples" / "fmu" / "fmpy_example.py"), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert "peak rebound force" in r.stdout


def test_twin_tube_matches_damperlab_run_step_by_step(tmp_path):
    """The stiff physical model (Radau5 inside each step, carried from step to step:
    step size, Jacobian and LU are kept across communication points). It agrees with
    the continuous damperlab run to 1e-4 of the peak force at every sample; the run
    restarted at every sample (the FMU's old behaviour) loses one sample of accuracy
    at the velocity reversal, where the check valves switch."""
    sheet = SHEETS / "twin_tube_compact_rear.toml"
    if not sheet.is_file():
        pytest.skip(f"{sheet} is absent")
    t, x, v = sine_input()
    model = load_sheet(sheet).build()
    fmu = export_fmu(sheet, tmp_path / "tt.fmu", fmi_version=2)
    got = run_check(
        DRIVE_WITH_DERIVATIVES,
        fmu=str(fmu),
        t=t.tolist(),
        x=x.tolist(),
        v=v.tolist(),
        u=None,
        outputs=["p_rebound"],
    )
    force = np.array(got["rows"])[:, 0]
    ref = _core.simulate(model, t, x, v)["force"]
    stepped = [ref[0]]
    state = None
    for k in range(len(t) - 1):
        r = _core.simulate(model, t, x, v, start=k, stop=k + 2, initial_state=state)
        state = r["final_state"]
        stepped.append(r["force"][1])
    scale = np.max(np.abs(ref))
    np.testing.assert_allclose(force, ref, rtol=0, atol=1e-4 * scale)
    assert np.median(np.abs(force - ref)) < 1e-5 * scale
    # The restarted run is the less accurate one (the FMU is closer to the truth).
    np.testing.assert_allclose(force, stepped, rtol=0, atol=0.02 * scale)


OIL_TEMPERATURE = """
md, fmu, vr = open_fmu(ARGS["fmu"])
start(md, fmu)
t_start = get_real(md, fmu, [vr["oil_temperature"]])[0]
if ARGS["temperature"] is not None:
    set_real(md, fmu, [vr["oil_temperature"]], [ARGS["temperature"]])
set_real(md, fmu, [vr["velocity"]], [0.3])
fmu.exitInitializationMode()
t, h = 0.0, 1e-3
for k in range(20):
    fmu.doStep(t, h)
    t += h
force = get_real(md, fmu, [vr["force"]])[0]
try:
    set_real(md, fmu, [vr["oil_temperature"]], [293.15])
    late = "no error"
except Exception as e:
    late = type(e).__name__
print(json.dumps({"start": t_start, "force": force, "late": late,
                  "now": get_real(md, fmu, [vr["oil_temperature"]])[0]}))
"""


@pytest.mark.parametrize("version", [2, 3])
def test_oil_temperature_is_a_fixed_parameter_that_rebuilds_the_model(tmp_path, version):
    """The twin-tube's oil temperature (K, default the sheet's 313.15) set before
    leaving initialization gives the force of a sheet written at that temperature,
    bit for bit; once stepping it is refused."""
    sheet = SHEETS / "twin_tube_compact_rear.toml"
    text = sheet.read_text()
    hot = tmp_path / "hot.toml"
    hot.write_text(text.replace("temperature = 313.15", "temperature = 353.15"))
    fmu = export_fmu(sheet, tmp_path / "tt.fmu", fmi_version=version)
    fmu_hot = export_fmu(hot, tmp_path / "hot.fmu", fmi_version=version)
    cold = run_check(OIL_TEMPERATURE, fmu=str(fmu), temperature=None)
    tuned = run_check(OIL_TEMPERATURE, fmu=str(fmu), temperature=353.15)
    written = run_check(OIL_TEMPERATURE, fmu=str(fmu_hot), temperature=None)
    assert cold["start"] == 313.15 and written["start"] == 353.15
    assert tuned["force"] == written["force"]
    # Thinner oil, less force (1 % at 0.3 m/s, where the flow is mostly turbulent).
    assert tuned["force"] < 0.995 * cold["force"]
    assert tuned["late"] == "FMICallException" and tuned["now"] == 353.15
