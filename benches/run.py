"""``make bench``: runs every benchmark, prints a table, writes bench-results.json."""

from __future__ import annotations

import os
import sys
from pathlib import Path

# One core, as the targets say: numpy's BLAS threads would otherwise spin on the
# second core and count in the CPU times of both the Rust runs and the baselines.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_analysis  # noqa: E402
import bench_fmu  # noqa: E402
import bench_foundation  # noqa: E402
import bench_hydropneumatic  # noqa: E402
import bench_identify  # noqa: E402
import bench_shim_monotube  # noqa: E402
import bench_twin_tube  # noqa: E402
import bench_vehicle  # noqa: E402
from machine import machine_name  # noqa: E402
from results import merge_rows, print_table  # noqa: E402

BENCHMARKS = [bench_foundation, bench_analysis, bench_vehicle]
BENCHMARKS += [bench_hydropneumatic]
BENCHMARKS += [bench_twin_tube]
BENCHMARKS += [bench_fmu]
BENCHMARKS += [bench_shim_monotube]
BENCHMARKS += [bench_identify]


def main() -> int:
    machine = machine_name()
    rows: list[dict] = []
    for bench in BENCHMARKS:
        print(f"running {bench.__name__} ...", file=sys.stderr)
        rows += bench.run(machine)
    merge_rows(rows)
    print_table(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
