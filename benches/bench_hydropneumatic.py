"""Hydropneumatic unit benchmarks (seed 003): simulated seconds per wall second.

- the incremental compression test (seed 003 section 4: 3 steps down, 3 up, valve 3
  closed on the ramps and the first hold, open in the second), through the virtual bench;
- a 60 s random stroke (band-limited 0.2-8 Hz, 6 mm rms, 1 kHz) through the Rust engine,
  with valve 3 switched every 1.5 s (bypass valves at the sheet's setting), and with all
  three valves switching (bypass valves 1 and 2 also, every 1.1 s and 0.7 s: spring and
  damping changing as a semi-active controller would). Each switch costs the adaptive
  solver some 400 right-hand-side evaluations (the progress rate jumps when the command
  crosses 0.5 and when the valve is fully open or closed).

Target: at least 500 times real time.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import damperlab as dl
from damperlab import _core
from damperlab.protocols.incremental_compression import IncrementalCompressionUnit

SHEET = (
    Path(__file__).resolve().parents[1] / "examples/dampers/physical/hydropneumatic_seed003.toml"
)


def best_of(fn, repeats: int = 3) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def random_stroke(duration: float = 60.0, fs: float = 1000.0, rms: float = 0.006, seed: int = 0):
    """Periodic band-limited random displacement, its exact velocity, the valve 3 command
    and the bypass valve commands (channels 1 and 2)."""
    n = int(duration * fs)
    t = np.arange(n) / fs
    f = np.fft.rfftfreq(n, 1 / fs)
    rng = np.random.default_rng(seed)
    spec = np.where((f >= 0.2) & (f <= 8.0), np.exp(2j * np.pi * rng.random(f.size)), 0)
    x = np.fft.irfft(spec, n)
    vspec = spec * 2j * np.pi * f
    scale = rms / np.std(x)
    x, v = x * scale, np.fft.irfft(vspec, n) * scale
    u = (np.floor(t / 1.5) % 2).astype(float)
    bypass = [1.0 - (np.floor(t / period) % 2) for period in (1.1, 0.7)]
    return t, x - x[0], v, u, bypass


def run(machine: str) -> list[dict]:
    sheet = dl.load_sheet(SHEET)
    model = sheet.build()
    unit = IncrementalCompressionUnit()
    protocol = unit.generate()
    wall = best_of(lambda: dl.run(sheet, protocol, progress=False))
    rows = [
        {
            "name": "hydropneumatic incremental compression test (seed 003)",
            "value": protocol.duration_s / wall,
            "unit": "simulated s / wall s",
            "machine": machine,
        }
    ]
    t, x, v, u, bypass = random_stroke()
    duration = float(t[-1] - t[0] + (t[1] - t[0]))
    for name, controls in (
        ("valve 3 switching", None),
        ("all three valves switching", bypass),
    ):
        wall = best_of(lambda c=controls: _core.simulate(model, t, x, v, u, controls=c))
        rows.append(
            {
                "name": f"hydropneumatic 60 s random stroke, {name}",
                "value": duration / wall,
                "unit": "simulated s / wall s",
                "machine": machine,
            }
        )
    return rows


if __name__ == "__main__":
    for row in run("local"):
        print(f"{row['name']}: {row['value']:.0f} {row['unit']}")
