"""Export a damper build sheet as an FMU (FMI 2.0 or 3.0 co-simulation).

The FMU is a zip with no top-level folder::

    modelDescription.xml
    binaries/linux64/damperlab_fmu.so        (FMI 2.0)
    binaries/x86_64-linux/damperlab_fmu.so   (FMI 3.0)
    resources/damper.toml                    (the build sheet, byte for byte)

The shared library is ``crates/damperlab-fmu`` (C ABI, no Python): at
instantiation it reads ``resources/damper.toml``, checks the GUID (2.0) or
instantiation token (3.0) against it and builds the model. The token is
``{8-4-4-4-12}`` hex of two 64-bit FNV-1a hashes (offset bases
``0xcbf29ce484222325`` and ``0x84222325cbf29ce4``) of ``"damperlab-fmu-v1\\n"``
followed by the sheet bytes: :func:`instantiation_token` here and
``crates/damperlab-fmu/src/token.rs`` compute the same.

Variables (value references fixed by ``crates/damperlab-fmu/src/cosim.rs``):
``force`` [N] output (1), ``displacement`` [m] (2), ``velocity`` [m/s] (3) and,
for models that read a valve command, its control channel 0 (4, ``current`` [A]
for valve-current models) and further channels (10, 11, ...) inputs,
``force_scale`` [-] tunable parameter (5, default 1, multiplies the force),
``oil_temperature`` [K] fixed parameter of the twin-tube and monotube models (6,
default the sheet's; the library rebuilds the model for it before the first
step), the model's named outputs (100 + i) and, in FMI 3.0, ``time`` [s] (0,
independent).
See docs/fmu.md.

The library is ``target/release/libdamperlab_fmu.so`` of this source tree
(``make install`` builds it), or the file named by ``DAMPERLAB_FMU_LIB``.
"""

from __future__ import annotations

import math
import os
import zipfile
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from xml.sax.saxutils import quoteattr

from damperlab.control_channels import ControlChannel, control_channels
from damperlab.sheet import load_sheet

#: Model kinds the FMU library reads from a build sheet (crates/damperlab-fmu/src/sheet.rs).
SUPPORTED_KINDS = (
    "linear",
    "lookup",
    "quadrant",
    "semi_active_linear",
    "twin_tube",
    "adjustable",
    "bouc_wen",
    "monotube",
    "hydropneumatic",
)

#: Binary name inside the FMU (``modelIdentifier``).
MODEL_IDENTIFIER = "damperlab_fmu"

#: Platform folder of the binary, per FMI version.
PLATFORM_FOLDER = {2: "binaries/linux64", 3: "binaries/x86_64-linux"}

_TOKEN_PREFIX = b"damperlab-fmu-v1\n"
_FNV_PRIME = 0x100000001B3
_MASK = (1 << 64) - 1

#: SI base-unit exponents of the units the models use (FMI UnitDefinitions).
BASE_UNITS: dict[str, dict[str, int]] = {
    "s": {"s": 1},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "A": {"A": 1},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "N*s/m": {"kg": 1, "s": -1},
    "N/m": {"kg": 1, "s": -2},
    "m^3": {"m": 3},
    "K": {"K": 1},
}

_LOG_CATEGORIES = ("logStatusWarning", "logStatusError", "logStatusFatal", "logAll", "logEvents")


@dataclass(frozen=True)
class FmuVariable:
    """One variable of the exported FMU."""

    name: str
    value_reference: int
    causality: str
    unit: str
    description: str
    start: float | None = None
    variability: str = "continuous"


def instantiation_token(sheet_bytes: bytes) -> str:
    """GUID / instantiation token of an FMU carrying this sheet (see module docstring)."""

    def fnv1a(offset: int) -> int:
        h = offset
        for b in _TOKEN_PREFIX + sheet_bytes:
            h ^= b
            h = (h * _FNV_PRIME) & _MASK
        return h

    hx = f"{fnv1a(0xCBF29CE484222325):016x}{fnv1a(0x84222325CBF29CE4):016x}"
    return "{" + f"{hx[0:8]}-{hx[8:12]}-{hx[12:16]}-{hx[16:20]}-{hx[20:32]}" + "}"


def locate_library() -> Path:
    """The FMU shared library: ``$DAMPERLAB_FMU_LIB`` or this tree's ``target/release``."""
    env = os.environ.get("DAMPERLAB_FMU_LIB")
    if env:
        p = Path(env)
        if not p.is_file():
            raise FileNotFoundError(f"DAMPERLAB_FMU_LIB={env}: no such file")
        return p
    p = Path(__file__).resolve().parents[2] / "target" / "release" / "libdamperlab_fmu.so"
    if not p.is_file():
        raise FileNotFoundError(
            f"{p} does not exist: build it with `make install` "
            "(or `cargo build --release -p damperlab-fmu`), or set DAMPERLAB_FMU_LIB"
        )
    return p


#: Model kinds whose sheet gives ``damper.oil.temperature`` (K), exposed as the
#: fixed parameter ``oil_temperature`` (``crates/damperlab-fmu/src/sheet.rs``).
OIL_TEMPERATURE_KINDS = ("twin_tube", "monotube")


def fmu_variables(
    outputs: list[tuple[str, str]],
    uses_control: bool,
    controls: list[ControlChannel] | None = None,
    oil_temperature: float | None = None,
) -> list[FmuVariable]:
    """The FMU's variables (without ``time``) for a model with these outputs and
    control channels (channel 0 at value reference 4, named ``current`` for a
    valve-current model; channel ``k >= 1`` at ``10 + k - 1``) and, for a model
    with an oil temperature (K), the fixed parameter ``oil_temperature``."""
    if uses_control and not controls:
        controls = [ControlChannel("current", "A", 0.0, "valve command current")]
    controls = controls or []
    v = [
        FmuVariable("force", 1, "output", "N", "damper force, positive in tension (rebound)"),
        FmuVariable("displacement", 2, "input", "m", "stroke, positive in extension", 0.0),
        FmuVariable("velocity", 3, "input", "m/s", "stroke velocity, positive in extension", 0.0),
    ]
    for k, ch in enumerate(controls):
        vr = 4 if k == 0 else 10 + k - 1
        v.append(FmuVariable(ch.name, vr, "input", ch.unit, ch.description, ch.default))
    v.append(
        FmuVariable("force_scale", 5, "parameter", "", "factor on the force output", 1.0, "tunable")
    )
    if oil_temperature is not None:
        v.append(
            FmuVariable(
                "oil_temperature",
                6,
                "parameter",
                "K",
                "oil temperature (set before leaving initialization: the model is rebuilt)",
                float(oil_temperature),
                "fixed",
            )
        )
    for i, (name, unit) in enumerate(outputs):
        v.append(FmuVariable(name, 100 + i, "output", unit, f"model output {name}"))
    return v


def _unit_definitions(units: set[str]) -> str:
    lines = ["  <UnitDefinitions>"]
    for u in sorted(units):
        base = BASE_UNITS.get(u)
        if base:
            attrs = " ".join(f'{k}="{e}"' for k, e in base.items())
            lines.append(f"    <Unit name={quoteattr(u)}>\n      <BaseUnit {attrs}/>\n    </Unit>")
        else:
            lines.append(f"    <Unit name={quoteattr(u)}/>")
    lines.append("  </UnitDefinitions>")
    return "\n".join(lines)


def _fmt(x: float) -> str:
    return repr(float(x))


def model_description(
    name: str,
    description: str,
    variables: list[FmuVariable],
    token: str,
    fmi_version: int,
    step: float,
    generation_time: str,
) -> str:
    """The ``modelDescription.xml`` text."""
    units = {v.unit for v in variables if v.unit}
    if fmi_version == 3:
        units.add("s")
    head = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<fmiModelDescription fmiVersion="{fmi_version}.0" modelName={quoteattr(name)} '
        + (f"guid={quoteattr(token)} " if fmi_version == 2 else "")
        + (f"instantiationToken={quoteattr(token)} " if fmi_version == 3 else "")
        + f'description={quoteattr(description)} generationTool="damperlab" '
        f'generationDateAndTime="{generation_time}" variableNamingConvention="flat"'
        + (' numberOfEventIndicators="0"' if fmi_version == 2 else "")
        + ">"
    )
    common_cs = (
        f'modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" '
        'canBeInstantiatedOnlyOncePerProcess="false" maxOutputDerivativeOrder="0"'
    )
    if fmi_version == 2:
        cs = (
            f'  <CoSimulation {common_cs} canInterpolateInputs="true" '
            'canRunAsynchronuously="false" canNotUseMemoryManagementFunctions="true" '
            'canGetAndSetFMUstate="false" canSerializeFMUstate="false" '
            'providesDirectionalDerivative="false"/>'
        )
    else:
        cs = (
            f'  <CoSimulation {common_cs} hasEventMode="false" '
            'canGetAndSetFMUState="false" canSerializeFMUState="false" '
            'providesDirectionalDerivatives="false" providesAdjointDerivatives="false" '
            'providesPerElementDependencies="false" providesIntermediateUpdate="false" '
            'canReturnEarlyAfterIntermediateUpdate="false" mightReturnEarlyFromDoStep="false"/>'
        )
    logs = "\n".join(f'    <Category name="{c}"/>' for c in _LOG_CATEGORIES)
    parts = [
        head,
        cs,
        _unit_definitions(units),
        f"  <LogCategories>\n{logs}\n  </LogCategories>",
        f'  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="{_fmt(step)}"/>',
        "  <ModelVariables>",
    ]
    outputs = [v for v in variables if v.causality == "output"]
    if fmi_version == 2:
        for v in variables:
            initial = {"output": ' initial="calculated"', "parameter": ' initial="exact"'}.get(
                v.causality, ""
            )
            real = "<Real" + (f" unit={quoteattr(v.unit)}" if v.unit else "")
            real += f' start="{_fmt(v.start)}"/>' if v.start is not None else "/>"
            parts.append(
                f"    <ScalarVariable name={quoteattr(v.name)} "
                f'valueReference="{v.value_reference}"'
                f' causality="{v.causality}" variability="{v.variability}"{initial}'
                f" description={quoteattr(v.description)}>\n      {real}\n    </ScalarVariable>"
            )
        index = {v.value_reference: i + 1 for i, v in enumerate(variables)}
        unknowns = "\n".join(
            f'      <Unknown index="{index[v.value_reference]}"/>' for v in outputs
        )
        parts += [
            "  </ModelVariables>",
            "  <ModelStructure>",
            f"    <Outputs>\n{unknowns}\n    </Outputs>",
            f"    <InitialUnknowns>\n{unknowns}\n    </InitialUnknowns>",
            "  </ModelStructure>",
        ]
    else:
        parts.append(
            '    <Float64 name="time" valueReference="0" causality="independent" '
            'variability="continuous" unit="s" description="simulation time"/>'
        )
        for v in variables:
            attrs = (
                f'name={quoteattr(v.name)} valueReference="{v.value_reference}" '
                f'causality="{v.causality}" variability="{v.variability}"'
            )
            if v.causality == "parameter":
                attrs += ' initial="exact"'
            if v.unit:
                attrs += f" unit={quoteattr(v.unit)}"
            if v.start is not None:
                attrs += f' start="{_fmt(v.start)}"'
            parts.append(f"    <Float64 {attrs} description={quoteattr(v.description)}/>")
        parts.append("  </ModelVariables>")
        parts.append("  <ModelStructure>")
        parts += [f'    <Output valueReference="{v.value_reference}"/>' for v in outputs]
        parts += [f'    <InitialUnknown valueReference="{v.value_reference}"/>' for v in outputs]
        parts.append("  </ModelStructure>")
    parts.append("</fmiModelDescription>\n")
    return "\n".join(parts)


def export_fmu(
    sheet_path: str | Path,
    out: str | Path,
    fmi_version: int = 2,
    step: float = 1e-3,
) -> Path:
    """Writes the FMU of a build sheet to ``out`` and returns its path.

    ``fmi_version`` is 2 or 3; ``step`` (s, > 0) is the DefaultExperiment step size.
    Raises ``SheetError`` for an invalid sheet, ``ValueError`` for an unsupported
    model kind or bad argument, ``FileNotFoundError`` when the library is missing.
    """
    if fmi_version not in (2, 3):
        raise ValueError(f"fmi_version: {fmi_version!r} must be 2 or 3")
    if not (isinstance(step, (int, float)) and math.isfinite(step) and step > 0):
        raise ValueError(f"step: {step!r} s must be a finite number > 0")
    sheet = load_sheet(sheet_path)
    if sheet.model_kind not in SUPPORTED_KINDS:
        raise ValueError(
            f"damper.model: '{sheet.model_kind}' cannot be exported as an FMU yet "
            f"(supported: {', '.join(SUPPORTED_KINDS)})"
        )
    model = sheet.build()
    sheet_bytes = Path(sheet_path).read_bytes()
    token = instantiation_token(sheet_bytes)
    oil_temperature = None
    if sheet.model_kind in OIL_TEMPERATURE_KINDS:
        oil_temperature = float(sheet.damper["oil"]["temperature"])
    variables = fmu_variables(
        list(model.outputs), bool(model.uses_control), control_channels(model), oil_temperature
    )
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    description = str(sheet.damper.get("description", f"damperlab {sheet.model_kind} damper"))
    xml = model_description(
        sheet.name, description, variables, token, fmi_version, float(step), stamp
    )
    library = locate_library()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", xml)
        z.write(library, f"{PLATFORM_FOLDER[fmi_version]}/{MODEL_IDENTIFIER}.so")
        z.writestr("resources/damper.toml", sheet_bytes)
    return out
