"""FMPy checks in a subprocess each (a logger callback in one FMU followed by the
default logger in another has been seen to crash FMPy in one process): the code
shared by the FMU test files."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

from damperlab.fmu import locate_library

#: Opens an extracted FMU with FMPy's low-level classes (prepended to each check).
PRELUDE = """
import json, sys
import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

def open_fmu(path, name="damper", guid=None):
    md = read_model_description(path)
    d = extract(path)
    cls = FMU2Slave if md.fmiVersion == "2.0" else FMU3Slave
    token = md.guid if md.fmiVersion == "2.0" else md.instantiationToken
    fmu = cls(guid=guid or token, unzipDirectory=d,
              modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return md, fmu, vr

def start(md, fmu):
    fmu.instantiate()
    if md.fmiVersion == "2.0":
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    else:
        fmu.enterInitializationMode(startTime=0.0)

def set_real(md, fmu, vrs, values):
    (fmu.setReal if md.fmiVersion == "2.0" else fmu.setFloat64)(vrs, values)

def get_real(md, fmu, vrs):
    return (fmu.getReal if md.fmiVersion == "2.0" else fmu.getFloat64)(vrs)
"""


def run_check(code: str, **args) -> dict:
    """Runs PRELUDE + code in a fresh interpreter with ``ARGS`` (JSON on stdin), returns
    the JSON of its last output line."""
    src = PRELUDE + "\nARGS = json.loads(sys.stdin.read())\n" + textwrap.dedent(code)
    r = subprocess.run(
        [sys.executable, "-c", src],
        input=json.dumps(args),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, f"check crashed (rc {r.returncode}):\n{r.stdout}\n{r.stderr}"
    return json.loads(r.stdout.strip().splitlines()[-1])


def library_or_skip():
    """The FMU library, or a pytest skip when it is not built."""
    import pytest

    try:
        return locate_library()
    except FileNotFoundError as e:
        pytest.skip(str(e))
