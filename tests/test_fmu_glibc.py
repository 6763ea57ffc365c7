"""The FMU library loads on glibc 2.28 hosts (RHEL 8): no symbol needs a newer
glibc (``objdump -T``), see crates/damperlab-fmu/src/glibc_compat.rs."""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest

from damperlab.fmu import locate_library

FLOOR = (2, 28)


def _versions() -> list[tuple[int, ...]]:
    if shutil.which("objdump") is None:
        pytest.skip("objdump is not installed")
    out = subprocess.run(
        ["objdump", "-T", str(locate_library())], capture_output=True, text=True, check=True
    ).stdout
    return [tuple(int(p) for p in m.split(".")) for m in re.findall(r"GLIBC_([0-9.]+)", out)]


def test_no_symbol_needs_a_glibc_newer_than_2_28():
    versions = _versions()
    assert versions, "no versioned glibc symbol found: is this a glibc build?"
    newest = max(versions)
    assert newest <= FLOOR, f"the library needs GLIBC_{'.'.join(map(str, newest))}"


def test_the_pinned_math_gives_the_same_numbers():
    # The GLIBC_2.2.5 pow/exp/log the library links agree with Python's (the
    # interpreter's libm) to a few ulp: the FMU's physics is not changed by the pin.
    import ctypes
    import math

    lib = ctypes.CDLL(str(locate_library()))
    for name, args, ref in [
        ("__wrap_pow", (1.7, 2.3), math.pow(1.7, 2.3)),
        ("__wrap_exp", (-3.2,), math.exp(-3.2)),
        ("__wrap_log", (12.5,), math.log(12.5)),
    ]:
        f = getattr(lib, name)
        f.restype = ctypes.c_double
        f.argtypes = [ctypes.c_double] * len(args)
        assert math.isclose(f(*args), ref, rel_tol=4e-16), name
