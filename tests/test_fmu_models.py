"""The FMU of every example sheet of the ``adjustable``, ``bouc_wen``, ``monotube`` and
``hydropneumatic`` models, run by an independent importer (FMPy), against damperlab's
own simulation of the same input.

The FMU library reads the build sheet with its own Rust reader
(``crates/damperlab-fmu/src/sheet_*.rs``); a reader that differs from the Python sheet
loader in a key, a default or a unit builds another damper, and the forces differ.

Every FMPy check runs in its own subprocess (see ``tests/test_fmu_cosim.py``), which
prints one JSON line.

Input convention (docs/fmu.md): FMPy's ``simulate_fmu`` sets the inputs at ``t_k``,
the FMU holds them over ``[t_k, t_{k+1}]`` (no input derivatives) and FMPy records the
outputs after the step, at ``t_{k+1}``. The reference is therefore the core engine run
on the same zero-order hold: every sample repeated just before the next one (a jump
over ``1e-9`` of a step), the recorded force at ``t_{k+1}`` compared with the
engine's at ``t_{k+1} - 1e-9 h``. The engine's Dormand-Prince at its default
tolerance steps across these jumps without seeing them (2e-3 of the peak force off
for the hydropneumatic unit), so the reference runs at rtol 1e-10 (Radau5 at 1e-9
for the stiff monotube): it is the exact answer to the FMU's own tolerance.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmu_subprocess import library_or_skip, run_check

from damperlab import _core
from damperlab.control_channels import control_channels
from damperlab.fmu import export_fmu
from damperlab.protocols import standard_vda
from damperlab.sheet import load_sheet

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

pytest.importorskip("fmpy", reason="FMPy (the reference FMI importer) is not installed")

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "examples" / "dampers"
FMPY = Path(sys.executable).with_name("fmpy")

#: The model kinds whose FMU this file checks.
KINDS = ("adjustable", "bouc_wen", "monotube", "hydropneumatic")

#: One example sheet per kind (the simulation checks).
SHEETS = {
    "adjustable": EXAMPLES / "semi_active" / "cdc_adjustable.toml",
    "bouc_wen": EXAMPLES / "semi_active" / "mr_bouc_wen.toml",
    "monotube": EXAMPLES / "seed004_damper1_closed.toml",
    "hydropneumatic": EXAMPLES / "physical" / "hydropneumatic_seed003.toml",
}

#: The reference solver per kind: (solver, rtol, atol).
TIGHT = {"monotube": ("radau5", 1e-9, 1e-12)}
TIGHT_DEFAULT = ("dopri5", 1e-10, 1e-12)


@pytest.fixture(scope="module", autouse=True)
def library() -> Path:
    return library_or_skip()


def example_sheets() -> list[Path]:
    """Every example build sheet of the kinds checked here."""
    out = []
    for p in sorted(EXAMPLES.rglob("*.toml")):
        damper = tomllib.loads(p.read_text(encoding="utf-8")).get("damper", {})
        if damper.get("model") in KINDS:
            out.append(p)
    return out


@pytest.mark.parametrize("version", [2, 3])
def test_every_example_sheet_exports_and_fmpy_validate_reports_no_problems(tmp_path, version):
    sheets = example_sheets()
    kinds = {tomllib.loads(p.read_text())["damper"]["model"] for p in sheets}
    assert kinds == set(KINDS), kinds
    for sheet in sheets:
        fmu = export_fmu(sheet, tmp_path / f"{sheet.stem}{version}.fmu", fmi_version=version)
        r = subprocess.run(
            [str(FMPY), "validate", str(fmu)], capture_output=True, text=True, timeout=60
        )
        assert r.returncode == 0, r.stdout + r.stderr
        assert "No problems found" in r.stdout, (sheet.name, r.stdout)


# --- simulate_fmu against the engine ----------------------------------------------

SIMULATE_FMU = """
from fmpy import simulate_fmu
names = ["time", "displacement", "velocity"] + list(ARGS["controls"])
cols = [ARGS["t"], ARGS["x"], ARGS["v"]] + list(ARGS["controls"].values())
sig = np.array(list(zip(*cols)), dtype=[(n, float) for n in names])
r = simulate_fmu(ARGS["fmu"], start_time=0.0, stop_time=float(ARGS["t"][-1]),
                 step_size=ARGS["h"], output_interval=ARGS["h"], input=sig,
                 output=["force"] + ARGS["outputs"])
print(json.dumps({k: r[k].tolist() for k in ["time", "force"] + ARGS["outputs"]}))
"""

H = 1e-3


def simulate_fmu(fmu: Path, t, x, v, cmd: dict[str, np.ndarray], outputs: list[str]) -> dict:
    """FMPy's ``simulate_fmu`` of the FMU on these samples (a subprocess)."""
    return run_check(
        SIMULATE_FMU,
        fmu=str(fmu),
        t=t.tolist(),
        x=x.tolist(),
        v=v.tolist(),
        controls={k: a.tolist() for k, a in cmd.items()},
        outputs=outputs,
        h=H,
    )


def sine_input() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.arange(0, 0.3 + H / 2, H)
    w = 2 * np.pi * 6.0
    return t, 0.03 * np.sin(w * t), 0.03 * w * np.cos(w * t)


def vda_input() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    vda = standard_vda(
        amplitude=0.005, speeds=[0.13, 0.52, 1.05], cycles=1, pause=0.01, sample_rate=1 / H
    )
    d = vda.generate()
    return d.time, d.displacement, d.velocity


def commands(kind: str, t: np.ndarray) -> dict[str, np.ndarray]:
    """The control inputs of a run, by FMU input name."""
    if kind == "adjustable":
        # Current steps: 0.3 A, 1.6 A from t = 0.1 s, 0.3 A from 0.2 s (both switchings
        # of the response-time module, rebound and compression).
        return {"current": np.where((t >= 0.1) & (t < 0.2), 1.6, 0.3)}
    if kind == "bouc_wen":
        return {"current": 0.8 + 0.6 * np.sin(2 * np.pi * 4.0 * t)}
    if kind == "hydropneumatic":
        # Valve 3 opens (soft spring) at 0.15 s; bypass 1 closes (high damping) at 0.1 s.
        return {"valve_3": np.where(t >= 0.15, 1.0, 0.0), "bypass_1": np.where(t < 0.1, 1.0, 0.0)}
    return {}


def held(t: np.ndarray, arrays: list[np.ndarray]) -> tuple[np.ndarray, list[np.ndarray]]:
    """The zero-order hold of sampled arrays as an engine record: each sample also
    just before the next sample time."""
    eps = 1e-9 * float(np.min(np.diff(t)))
    tt = np.empty(2 * len(t) - 1)
    tt[0::2] = t
    tt[1::2] = t[1:] - eps
    out = []
    for a in arrays:
        b = np.empty(2 * len(t) - 1)
        b[0::2] = a
        b[1::2] = a[:-1]
        out.append(b)
    return tt, out


def held_reference(model, kind: str, t, x, v, cmd: dict[str, np.ndarray]) -> dict:
    """The engine on the FMU's input hold: force and outputs at ``t_0`` and just
    before each ``t_{k+1}`` (what FMPy records at ``t_{k+1}``)."""
    chans = control_channels(model)
    arrays = [x, v] + [cmd.get(c.name, np.full(len(t), c.default)) for c in chans]
    tt, a = held(t, arrays)
    solver, rtol, atol = TIGHT.get(kind, TIGHT_DEFAULT)
    r = _core.simulate(
        model,
        tt,
        a[0],
        a[1],
        a[2] if chans else None,
        solver=solver,
        rtol=rtol,
        atol=atol,
        controls=a[3:] or None,
    )

    def at_records(y):
        y = np.asarray(y)
        return np.concatenate([y[:1], y[1::2]])

    return {
        "force": at_records(r["force"]),
        "outputs": {k: at_records(o) for k, o in r["outputs"].items()},
    }


CASES = [(k, 2, "sine") for k in KINDS] + [(k, 3, "sine") for k in KINDS]
CASES += [(k, 2, "vda") for k in KINDS]


@pytest.mark.parametrize(("kind", "version", "signal"), CASES)
def test_simulate_fmu_matches_damperlab_on_the_same_held_input(tmp_path, kind, version, signal):
    sheet = SHEETS[kind]
    t, x, v = sine_input() if signal == "sine" else vda_input()
    cmd = commands(kind, t)
    model = load_sheet(sheet).build()
    outputs = {"adjustable": ["effective_current"], "bouc_wen": ["effective_current"]}.get(kind, [])
    fmu = export_fmu(sheet, tmp_path / f"{kind}.fmu", fmi_version=version)
    got = simulate_fmu(fmu, t, x, v, cmd, outputs)
    np.testing.assert_allclose(got["time"], t, atol=1e-9)
    ref = held_reference(model, kind, t, x, v, cmd)
    force = np.array(got["force"])
    scale = np.max(np.abs(ref["force"]))
    # The FMU integrates with the model's solver at rtol 1e-6 (Radau5 3e-5, atol 1e-6 for
    # the monotube): within 1e-4 of the peak force, sample for sample.
    np.testing.assert_allclose(force, ref["force"], rtol=0, atol=1e-4 * scale)
    assert np.median(np.abs(force - ref["force"])) < 1e-5 * scale
    for name in outputs:
        r = ref["outputs"][name]
        np.testing.assert_allclose(got[name], r, rtol=0, atol=1e-4 * np.max(np.abs(r)))
    # The hold matters: the engine on the linearly interpolated samples is another input.
    lin = _core.simulate(
        model,
        t,
        x,
        v,
        cmd[control_channels(model)[0].name] if control_channels(model) else None,
        controls=[cmd.get(c.name, np.full(len(t), c.default)) for c in control_channels(model)[1:]]
        or None,
    )["force"]
    assert np.max(np.abs(force - np.asarray(lin))) > 1e-2 * scale


# --- the defaults of the Rust readers ----------------------------------------------

#: Sheets that leave out what the examples give, so that every default counts: each
#: built by the Python loader and by the FMU must be the same damper.
ADJUSTABLE_TABLE = """schema = 1
[damper]
name = "Adjustable, current table, no hysteresis, friction or response module"
model = "adjustable"
[damper.static]
velocity = [-1.0, -0.2, 0.0, 0.2, 1.0]
currents = [0.0, 0.8, 1.6]
forces = [[-1800.0, -600.0, 0.0, 900.0, 2900.0],
          [-1200.0, -420.0, 0.0, 600.0, 2000.0],
          [-700.0, -250.0, 0.0, 330.0, 1100.0]]
"""


def to_toml(d: dict, prefix: str = "") -> str:
    """A build sheet dict as TOML (numbers, strings, lists of numbers, tables and
    arrays of tables: what the sheets here hold)."""
    lines, tables = [], []
    for k, val in d.items():
        if isinstance(val, dict):
            tables.append((k, val))
        elif isinstance(val, list) and val and isinstance(val[0], dict):
            tables.append((k, val))
        else:
            lines.append(f"{k} = {json.dumps(val)}")
    out = "\n".join(lines) + "\n"
    for k, val in tables:
        path = f"{prefix}{k}"
        for item in val if isinstance(val, list) else [val]:
            head = f"[[{path}]]" if isinstance(val, list) else f"[{path}]"
            out += f"{head}\n" + to_toml(item, f"{path}.")
    return out


def sheet_without(path: Path, change) -> str:
    """The sheet at ``path`` with ``change(damper)`` applied to its ``[damper]`` dict."""
    data = tomllib.loads(path.read_text())
    change(data["damper"])
    return to_toml(data)


def bouc_wen_defaults(d: dict) -> None:
    # x0 = 0, a = 1 (the example has 301), n = 2.
    for k in ("x0", "a", "n"):
        d.pop(k)


def monotube_defaults(d: dict) -> None:
    """Without band, bleed, needle, piston friction and its smoothing, the oil's
    optional properties and the floating piston's friction; the rebound stack as a
    beam, the compression stack without backing and with its own lift table."""
    for k in ("band", "bleed", "needle", "piston_friction", "friction_smoothing_velocity"):
        d.pop(k, None)
    d["oil"] = {"temperature": d["oil"]["temperature"], "bulk_modulus": 1.5e9}
    d["floating_piston"].pop("friction", None)
    d["rebound_valve"]["shim_model"] = "beam"
    d["compression_valve"].pop("backing", None)
    d["compression_valve"]["table"] = {"max_pressure": 4.0e6, "points": 40}


DEFAULT_SHEETS = {
    "adjustable": lambda: ADJUSTABLE_TABLE,
    "bouc_wen": lambda: sheet_without(SHEETS["bouc_wen"], bouc_wen_defaults),
    "monotube": lambda: sheet_without(SHEETS["monotube"], monotube_defaults),
}


@pytest.mark.parametrize("kind", sorted(DEFAULT_SHEETS))
def test_sheets_that_lean_on_defaults_build_the_same_damper(tmp_path, kind):
    text = DEFAULT_SHEETS[kind]()
    sheet = tmp_path / f"{kind}.toml"
    sheet.write_text(text)
    model = load_sheet(sheet).build()  # valid for the Python loader
    t, x, v = sine_input()
    t, x, v = t[:151], x[:151], v[:151]
    cmd = commands(kind, t)
    fmu = export_fmu(sheet, tmp_path / f"{kind}.fmu", fmi_version=2)
    got = simulate_fmu(fmu, t, x, v, cmd, [])
    force = np.array(got["force"])
    ref = held_reference(model, kind, t, x, v, cmd)["force"]
    scale = np.max(np.abs(ref))
    if model.n_states == 0:
        # Algebraic: the force of the held inputs, to 1e-6.
        np.testing.assert_allclose(force, ref, rtol=1e-6, atol=1e-6 * scale)
    else:
        np.testing.assert_allclose(force, ref, rtol=0, atol=1e-4 * scale)


# --- response time of the adjustable model ----------------------------------------

CURRENT_STEPS = """
md, fmu, vr = open_fmu(ARGS["fmu"])
start(md, fmu)
set_real(md, fmu, [vr["displacement"], vr["velocity"], vr["current"]],
         [ARGS["x"], ARGS["v"], ARGS["i0"]])
fmu.exitInitializationMode()
h, t = ARGS["h"], 0.0
out = [[t] + list(get_real(md, fmu, [vr["force"], vr["effective_current"]]))]
for k in range(ARGS["n"]):
    for t_s, i in ARGS["steps"]:
        if abs(t - t_s) < 1e-9:
            set_real(md, fmu, [vr["current"]], [i])
    fmu.doStep(t, h)
    t = (k + 1) * h
    out.append([t] + list(get_real(md, fmu, [vr["force"], vr["effective_current"]])))
fmu.terminate()
fmu.freeInstance()
print(json.dumps({"rows": out}))
"""


def cdc_force(x: float, v: float, i: float) -> float:
    """Seed 001 Eq. 1-5 with the values of cdc_adjustable.toml, in rebound (v > 0,
    x > 0)."""
    d = tomllib.loads(SHEETS["adjustable"].read_text())["damper"]
    st, hy, fr = d["static"], d["hysteresis"], d["friction"]
    a, b = st["k_rebound"]
    f_m = np.interp(v, st["velocity"], st["force"])
    z = np.tanh(hy["beta"] * v + hy["delta"] * np.sign(x))
    return float(
        f_m * (a * i + b)
        + (hy["alpha_0"] + hy["alpha_1"] * i) * z
        + hy["stiffness"] * x
        + fr["force"] * np.tanh(v / fr["smoothing_velocity"])
    )


@pytest.mark.parametrize("version", [2, 3])
def test_a_current_step_through_the_adjustable_fmu_shows_its_response_time(tmp_path, version):
    """CDC valve (K_I falls with current): a current rise softens it (rebound
    hard-to-soft, T0 = 2 ms, Tz = 3 ms), the fall hardens it (soft-to-hard, 4 ms,
    5 ms). At constant velocity the force follows the effective current,
    ``i_e = i_1 + (i_0 - i_1) exp(-(t - t_s - T0) / Tz)`` after the dead time, and
    reaches 90 % of its change at ``t_s + T0 + Tz ln 10``."""
    fmu = export_fmu(SHEETS["adjustable"], tmp_path / "a.fmu", fmi_version=version)
    x, v, h = 0.01, 0.3, 2.5e-4
    t_up, t_down, i0, i1 = 0.020, 0.080, 0.3, 1.6  # each settled before the next
    got = run_check(
        CURRENT_STEPS,
        fmu=str(fmu),
        x=x,
        v=v,
        i0=i0,
        h=h,
        n=520,
        steps=[[t_up, i1], [t_down, i0]],
    )
    t, force, ie = np.array(got["rows"]).T
    f0, f1 = cdc_force(x, v, i0), cdc_force(x, v, i1)
    assert f1 < 0.6 * f0  # the rise softens the valve
    for t_s, (ia, ib), (t0, tz), (fa, fb) in (
        (t_up, (i0, i1), (0.002, 0.003), (f0, f1)),
        (t_down, (i1, i0), (0.004, 0.005), (f1, f0)),
    ):
        window = (t > t_s - 5e-3) & (t < t_s + 0.04 - 1e-9)
        # Nothing moves before the dead time has passed (to the solver's rtol 1e-6:
        # the lag before the second step has settled that far).
        before = window & (t < t_s + t0 - 1e-9)
        np.testing.assert_allclose(force[before], fa, rtol=1e-6)
        np.testing.assert_allclose(ie[before], ia, rtol=1e-6)
        # Then the first-order lag of that switching.
        after = window & (t >= t_s + t0 - 1e-9)
        expect = ib + (ia - ib) * np.exp(-(t[after] - t_s - t0) / tz)
        np.testing.assert_allclose(ie[after], expect, atol=3e-4 * abs(ib - ia))
        # The force is linear in the effective current: 90 % response time.
        frac = (force[window] - fa) / (fb - fa)
        t90 = np.interp(0.9, frac, t[window]) - t_s
        assert t90 == pytest.approx(t0 + tz * np.log(10.0), abs=5e-5)
        np.testing.assert_allclose(
            force[after], fa + (fb - fa) * (ie[after] - ia) / (ib - ia), rtol=1e-9
        )
