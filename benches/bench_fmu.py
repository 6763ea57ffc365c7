"""FMU benchmarks: time of one ``fmi2DoStep`` at a 1 ms communication step.

The exported FMU's library is called directly through ctypes (no FMPy wrapper), with
new inputs set before every step, for 20 000 steps of a 1.5 Hz sine of 40 mm stroke
(peak 0.38 m/s) after 1 000 warm-up steps. Reported per model: the mean and the
worst-case ``fmi2DoStep`` time (the ctypes call overhead, about 0.3 us, included) and
the real-time factor ``step / mean time``, with the 99.9th percentile beside the worst
case (on a desktop OS without real-time scheduling the worst case includes preemption
by other processes, milliseconds on a loaded machine) and the worst case in the
thread's CPU time, which leaves preemption out. Targets (issue 9): mean < 20 us for an
algebraic model, worst case < 200 us for a physical one. The physical models here
are the stateful ones the FMU library builds: the twin-tube Advanced Damper Model
(the heaviest: 4 states, stiff, Radau5), a linear damper with gas, friction and
series stiffness, and the semi-active linear damper with dead time and lag.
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


def time_do_step(fmu: Path, n: int = 20_000, h: float = 1e-3, warmup: int = 1_000) -> dict:
    """Mean and worst ``fmi2DoStep`` wall time, s, over ``n`` steps of size ``h``."""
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
        sheet = (Path(d) / "resources" / "damper.toml").read_bytes()
        callbacks = _Callbacks()
        c = lib.fmi2Instantiate(
            b"bench",
            1,
            instantiation_token(sheet).encode(),
            (Path(d) / "resources").as_uri().encode(),
            ctypes.addressof(callbacks),
            0,
            0,
        )
        if not c:
            raise RuntimeError(f"{fmu}: fmi2Instantiate failed")
        lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
        lib.fmi2EnterInitializationMode(c)
        lib.fmi2ExitInitializationMode(c)
        vrs, vals = vr_arr(2, 3), val_arr()
        w = 2 * math.pi * 1.5
        step, clock, cpu = lib.fmi2DoStep, time.perf_counter_ns, time.thread_time_ns
        times, cpu_times = [], []
        gc.disable()
        for k in range(warmup + n):
            t = k * h
            vals[0], vals[1] = 0.04 * math.sin(w * t), 0.04 * w * math.cos(w * t)
            lib.fmi2SetReal(c, vrs, 2, vals)
            c0, t0 = cpu(), clock()
            status = step(c, t, h, 1)
            t1, c1 = clock(), cpu()
            if status != 0:
                raise RuntimeError(f"{fmu}: fmi2DoStep returned {status} at t = {t} s")
            times.append(t1 - t0)
            cpu_times.append(c1 - c0)
        gc.enable()
        lib.fmi2Terminate(c)
        lib.fmi2FreeInstance(c)
    measured = sorted(times[warmup:])
    mean = sum(measured) / len(measured) * 1e-9
    p999 = measured[int(0.999 * (len(measured) - 1))] * 1e-9
    # The thread's CPU time leaves out preemption by other processes (the wall
    # time's worst case on a shared machine); it includes the clock calls.
    cpu_worst = max(cpu_times[warmup:]) * 1e-9
    return {
        "mean": mean,
        "p999": p999,
        "worst": measured[-1] * 1e-9,
        "cpu_worst": cpu_worst,
        "rtf": h / mean,
    }


def run(machine: str) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        (tmp / "series.toml").write_text(SERIES)
        (tmp / "semi_active.toml").write_text(SEMI_ACTIVE)
        cases = [
            ("lookup (algebraic)", EXAMPLES / "lookup_compact_rear.toml"),
            ("linear + gas + friction + series stiffness (1 state)", tmp / "series.toml"),
            ("semi-active linear, dead time + lag (1 state)", tmp / "semi_active.toml"),
            ("twin-tube physical (4 states, Radau5)", EXAMPLES / "twin_tube_compact_rear.toml"),
        ]
        for label, sheet in cases:
            fmu = export_fmu(sheet, tmp / f"{sheet.stem}.fmu", fmi_version=2, step=1e-3)
            r = time_do_step(fmu)
            for key, value, unit in (
                ("mean", r["mean"] * 1e6, "us"),
                ("99.9th percentile", r["p999"] * 1e6, "us"),
                ("worst case", r["worst"] * 1e6, "us"),
                ("worst case, thread CPU time", r["cpu_worst"] * 1e6, "us"),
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
