"""FMU export: zip layout, modelDescription.xml from the model, token, `fmpy validate`.

Each FMPy call runs in its own subprocess (one FMPy process per check).
"""

from __future__ import annotations

import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

from damperlab.errors import SheetError
from damperlab.fmu import (
    PLATFORM_FOLDER,
    SUPPORTED_KINDS,
    export_fmu,
    instantiation_token,
    locate_library,
)

REPO = Path(__file__).resolve().parents[1]
SHEETS = REPO / "examples" / "dampers"
FMPY = Path(sys.executable).with_name("fmpy")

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
    try:
        return locate_library()
    except FileNotFoundError as e:
        pytest.skip(str(e))


def example_sheets(tmp: Path) -> list[Path]:
    (tmp / "semi_active.toml").write_text(SEMI_ACTIVE)
    (tmp / "series.toml").write_text(SERIES)
    return [
        SHEETS / "linear_passenger.toml",
        SHEETS / "linear_gas_friction.toml",
        SHEETS / "lookup_compact_rear.toml",
        SHEETS / "quadrant_passenger.toml",
        SHEETS / "twin_tube_compact_rear.toml",
        tmp / "semi_active.toml",
        tmp / "series.toml",
    ]


def test_token_matches_the_rust_formula():
    # The same reference value is asserted in crates/damperlab-fmu/src/token.rs.
    t = instantiation_token(b"schema = 1\n")
    assert t == "{38dca935-3ac8-6729-8d01-dd1db2aa6ba4}"
    assert t == instantiation_token(b"schema = 1\n")
    assert t != instantiation_token(b"schema = 1\n\n")


@pytest.mark.parametrize("version", [2, 3])
def test_zip_layout_and_model_description(tmp_path, version):
    sheet = tmp_path / "semi_active.toml"
    sheet.write_text(SEMI_ACTIVE)
    fmu = export_fmu(sheet, tmp_path / "d.fmu", fmi_version=version, step=5e-4)
    with zipfile.ZipFile(fmu) as z:
        names = sorted(z.namelist())
        assert names == sorted(
            [
                "modelDescription.xml",
                f"{PLATFORM_FOLDER[version]}/damperlab_fmu.so",
                "resources/damper.toml",
            ]
        )
        assert all("\\" not in n for n in names)
        assert z.read("resources/damper.toml") == sheet.read_bytes()
        root = ET.fromstring(z.read("modelDescription.xml"))
    assert root.get("fmiVersion") == f"{version}.0"
    token = root.get("guid" if version == 2 else "instantiationToken")
    assert token == instantiation_token(sheet.read_bytes())
    assert root.find("DefaultExperiment").get("stepSize") == "0.0005"
    units = {u.get("name") for u in root.find("UnitDefinitions")}
    assert {"N", "m", "m/s", "A", "N*s/m"} <= units
    if version == 2:
        vars_ = {
            v.get("name"): (v.get("causality"), v.find("Real").get("start"))
            for v in root.find("ModelVariables")
        }
        n_outputs = len(root.find("ModelStructure/Outputs"))
    else:
        vars_ = {
            v.get("name"): (v.get("causality"), v.get("start")) for v in root.find("ModelVariables")
        }
        n_outputs = len(root.findall("ModelStructure/Output"))
        assert vars_["time"] == ("independent", None)
    assert vars_["force"] == ("output", None)
    assert vars_["current"] == ("input", "0.0")
    assert vars_["force_scale"] == ("parameter", "1.0")
    assert vars_["effective_current"][0] == "output"
    assert vars_["damping_coefficient"][0] == "output"
    assert n_outputs == 3


def test_bad_arguments_are_named(tmp_path):
    sheet = SHEETS / "linear_passenger.toml"
    with pytest.raises(ValueError, match="fmi_version"):
        export_fmu(sheet, tmp_path / "a.fmu", fmi_version=4)
    with pytest.raises(ValueError, match="step"):
        export_fmu(sheet, tmp_path / "a.fmu", step=-1e-3)
    # Every model kind of the sheet loader is exported (no sheet is refused for its kind).
    from damperlab.sheet.loader import MODELS

    assert set(MODELS) <= set(SUPPORTED_KINDS)
    bad = tmp_path / "bad.toml"
    bad.write_text(SERIES.replace("c = 1500.0", "c = -1500.0"))
    with pytest.raises(SheetError, match="damper.c: -1500"):
        export_fmu(bad, tmp_path / "a.fmu")


@pytest.mark.parametrize("version", [2, 3])
def test_fmpy_validate_reports_no_problems(tmp_path, version):
    pytest.importorskip("fmpy", reason="FMPy (the reference FMI importer) is not installed")
    for sheet in example_sheets(tmp_path):
        fmu = export_fmu(sheet, tmp_path / f"{sheet.stem}{version}.fmu", fmi_version=version)
        r = subprocess.run(
            [str(FMPY), "validate", str(fmu)], capture_output=True, text=True, timeout=60
        )
        assert r.returncode == 0, r.stdout + r.stderr
        assert "No problems found" in r.stdout, r.stdout
