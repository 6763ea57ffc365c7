"""FMU benchmarks: time of one ``fmi2DoStep`` at a 1 ms communication step.

The exported FMU's library is called directly through ctypes (no FMPy wrapper), with
new inputs set before every step, for 20 000 steps of a 1.5 Hz sine of 40 mm stroke
(peak 0.38 m/s) after 1 000 warm-up steps. Reported per model: the mean and the
worst-case ``fmi2DoStep`` time (the ctypes call overhead, about 0.3 us, included) and
the real-time factor ``step / mean time``.

The worst case is measured the way worst-case execution times are measured on an
operating system without real-time scheduling: the whole run is repeated three
times with a fresh instance (the FMU is deterministic: every repetition does the
same work step for step), each step's time is the least of its three repetitions,
and the worst case is the largest of those. Preemption, interrupts and a virtual
machine's stolen time hit a step in one repetition, not in all three, so this
leaves them out and keeps the step that is slow because of its own work (here:
a twin-tube step whose Newton iteration fails at a valve's opening and retries
with smaller sub-steps). Beside it the raw worst case of one run (wall and thread
CPU time) and its 99.9th percentile are reported: on a shared machine they include
the noise, as the lookup model shows (a 2 us step whose raw worst case is
hundreds of us). Targets (issue 9): mean < 20 us for an algebraic model, worst
case < 200 us for a physical one. The physical models here are the stateful ones
the FMU library builds: the twin-tube Advanced Damper Model (4 states, stiff,
Radau5 at rtol 1e-6: the stiffest), the seed-004 monotube (4 states, Radau5 at
rtol 3e-5: the heaviest per step), the seed-003 hydropneumatic strut (8 states,
Dormand-Prince), a linear damper with gas, friction and series stiffness, and the
semi-active linear damper with dead time and lag. The seed-004 monotube runs a
second time with the inputs' derivatives set: its floating piston is a lightly
damped oscillator of a few kHz on the oil column, which the held inputs' jump at
every communication point excites and the error control then resolves.
"""

from __future__ import annotations

import ctypes
import gc
import math
import tempfile
import time
import zipfile
from pathlib import Path

from damperlab.fmu import export_fmu, instantiation_token

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "dampers"

SERIES = """schema = 1
[damper]
name = "Linear damper with series stiffness"
model = "linear"
c = 1500.0
[damper.gas]
pressure = 2.5e6
volume = 1.2e-4
rod_diameter = 0.022
[damper.friction]
coulomb = 60.0
[damper.series]
stiffness = 2.0e6
"""

SEMI_ACTIVE = """schema = 1
[damper]
name = "Semi-active linear damper"
model = "semi_active_linear"
c_min = 600.0
c_max = 4500.0
current_max = 1.6
dead_time = 0.006
time_constant = 0.010
"""


class _Callbacks(ctypes.Structure):
    _fields_ = [
        ("logger", ctypes.c_void_p),
        ("allocateMemory", ctypes.c_void_p),
        ("freeMemory", ctypes.c_void_p),
        ("stepFinished", ctypes.c_void_p),
        ("componentEnvironment", ctypes.c_void_p),
    ]


def time_do_step(
    fmu: Path,
    n: int = 20_000,
    h: float = 1e-3,
    warmup: int = 1_000,
    runs: int = 3,
    derivatives: bool = False,
) -> dict:
    """``fmi2DoStep`` times over ``n`` steps of size ``h``, s: mean, worst case
    (per-step least of ``runs`` repetitions), raw worst case and 99.9th percentile
    of the first repetition. With ``derivatives`` the inputs' first derivatives
    are set too (``fmi2SetRealInputDerivatives``), so the FMU follows the sine
    within each step instead of holding the inputs."""
    with tempfile.TemporaryDirectory() as d:
        with zipfile.ZipFile(fmu) as z:
            z.extractall(d)
        lib = ctypes.CDLL(str(Path(d) / "binaries" / "linux64" / "damperlab_fmu.so"))
        lib.fmi2Instantiate.restype = ctypes.c_void_p
        lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p]
        lib.fmi2Instantiate.argtypes += [ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int]
        lib.fmi2Instantiate.argtypes += [ctypes.c_int]
        for f in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate"):
            getattr(lib, f).argtypes = [ctypes.c_void_p]
        lib.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
        lib.fmi2SetupExperiment.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double]
        lib.fmi2SetupExperiment.argtypes += [ctypes.c_double, ctypes.c_int, ctypes.c_double]
        vr_arr = ctypes.c_uint * 2
        val_arr = ctypes.c_double * 2
        lib.fmi2SetReal.argtypes = [ctypes.c_void_p, vr_arr, ctypes.c_size_t, val_arr]
        lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        order_arr = ctypes.c_int * 2
        lib.fmi2SetRealInputDerivatives.argtypes = [ctypes.c_void_p, vr_arr, ctypes.c_size_t]
        lib.fmi2SetRealInputDerivatives.argtypes += [order_arr, val_arr]
        sheet = (Path(d) / "resources" / "damper.toml").read_bytes()
        token = instantiation_token(sheet).encode()
        uri = (Path(d) / "resources").as_uri().encode()
        callbacks = _Callbacks()
        w = 2 * math.pi * 1.5
        inputs = [
            (
                0.04 * math.sin(w * k * h),
                0.04 * w * math.cos(w * k * h),
                -0.04 * w * w * math.sin(w * k * h),
            )
            for k in range(warmup + n)
        ]
        step, clock, cpu = lib.fmi2DoStep, time.perf_counter_ns, time.thread_time_ns
        repetitions = []
        for _ in range(runs):
            c = lib.fmi2Instantiate(b"bench", 1, token, uri, ctypes.addressof(callbacks), 0, 0)
            if not c:
                raise RuntimeError(f"{fmu}: fmi2Instantiate failed")
            lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
            lib.fmi2EnterInitializationMode(c)
            lib.fmi2ExitInitializationMode(c)
            vrs, vals, orders, rates = vr_arr(2, 3), val_arr(), order_arr(1, 1), val_arr()
            times, cpu_times = [], []
            gc.disable()
            for k, (x, v, a) in enumerate(inputs):
                vals[0], vals[1] = x, v
                lib.fmi2SetReal(c, vrs, 2, vals)
                if derivatives:
                    rates[0], rates[1] = v, a
                    lib.fmi2SetRealInputDerivatives(c, vrs, 2, orders, rates)
                c0, t0 = cpu(), clock()
                status = step(c, k * h, h, 1)
                t1, c1 = clock(), cpu()
                if status != 0:
                    raise RuntimeError(f"{fmu}: fmi2DoStep returned {status} at t = {k * h} s")
                times.append(t1 - t0)
                cpu_times.append(c1 - c0)
            gc.enable()
            lib.fmi2Terminate(c)
            lib.fmi2FreeInstance(c)
            repetitions.append((times[warmup:], cpu_times[warmup:]))
    first, first_cpu = repetitions[0]
    least = [min(r[0][k] for r in repetitions) for k in range(n)]
    measured = sorted(first)
    mean = sum(first) / n * 1e-9
    return {
        "mean": mean,
        "worst": max(least) * 1e-9,
        "p999": measured[int(0.999 * (n - 1))] * 1e-9,
        "raw_worst": measured[-1] * 1e-9,
        # The thread's CPU time leaves out preemption by other processes (not
        # interrupts or a virtual machine's stolen time); it includes the clock calls.
        "raw_cpu_worst": max(first_cpu) * 1e-9,
        "rtf": h / mean,
    }


def run(machine: str) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        (tmp / "series.toml").write_text(SERIES)
        (tmp / "semi_active.toml").write_text(SEMI_ACTIVE)
        monotube = EXAMPLES / "seed004_damper1_closed.toml"
        # (label, sheet, whether the inputs' derivatives are set too)
        cases = [
            ("lookup (algebraic)", EXAMPLES / "lookup_compact_rear.toml", False),
            ("linear + gas + friction + series stiffness (1 state)", tmp / "series.toml", False),
            ("semi-active linear, dead time + lag (1 state)", tmp / "semi_active.toml", False),
            (
                "twin-tube physical (4 states, Radau5)",
                EXAMPLES / "twin_tube_compact_rear.toml",
                False,
            ),
            ("monotube physical, seed 004 (4 states, Radau5)", monotube, False),
            (
                "hydropneumatic physical, seed 003 (8 states, Dormand-Prince)",
                EXAMPLES / "physical" / "hydropneumatic_seed003.toml",
                False,
            ),
            ("monotube physical, seed 004, with input derivatives", monotube, True),
        ]
        fmus: dict[Path, Path] = {}
        for label, sheet, derivatives in cases:
            if sheet not in fmus:
                fmus[sheet] = export_fmu(sheet, tmp / f"{sheet.stem}.fmu", fmi_version=2, step=1e-3)
            r = time_do_step(fmus[sheet], derivatives=derivatives)
            for key, value, unit in (
                ("mean", r["mean"] * 1e6, "us"),
                ("worst case (per-step least of 3 runs)", r["worst"] * 1e6, "us"),
                ("99.9th percentile of one run", r["p999"] * 1e6, "us"),
                ("raw worst case of one run", r["raw_worst"] * 1e6, "us"),
                ("raw worst case of one run, thread CPU time", r["raw_cpu_worst"] * 1e6, "us"),
                ("real-time factor", r["rtf"], "x"),
            ):
                rows.append(
                    {
                        "name": f"FMU fmi2DoStep at 1 ms, {label}: {key}",
                        "value": value,
                        "unit": unit,
                        "machine": machine,
                    }
                )
    return rows


if __name__ == "__main__":
    for row in run("local"):
        print(f"{row['name']}: {row['value']:.3g} {row['unit']}")
