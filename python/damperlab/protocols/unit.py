"""The protocol unit: generator, segmenter and analysis of one test.

Every test damperlab knows (standard VDA, GFBA, sweep, step response...) is a
:class:`ProtocolUnit` with three parts:

- :meth:`ProtocolUnit.generate` builds the :class:`~damperlab.protocols.Protocol`
  for the virtual bench and for drive files, with the rig limits checked;
- :meth:`ProtocolUnit.segment` finds the test's cycles and phases in a measured
  record (robust to noise, offsets and a rig that is not exactly on target);
- :meth:`ProtocolUnit.analyse` runs the analyses that apply and returns their
  result objects.

Units are listed in :mod:`damperlab.protocols.registry`.
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar
from typing import Protocol as TypingProtocol

from damperlab.protocols.protocol import Protocol
from damperlab.protocols.rig import RigLimits
from damperlab.record import Cycle, Phase, TestRecord


class AnalysisResult(TypingProtocol):
    """What every analysis returns."""

    #: Short name, used for file names and report sections (e.g. ``"punctual"``).
    name: str

    def to_frame(self) -> Any:  # pandas.DataFrame
        """The result as a table."""

    def to_summary(self) -> dict[str, Any]:
        """The result as JSON-able data (numbers in SI, keys with units)."""

    def figures(self) -> dict[str, Any]:
        """Figures by file name (``"force_velocity.png"``: matplotlib Figure)."""


@dataclass(frozen=True)
class Option:
    """A generator option: SI unit, default, and what it means."""

    default: Any
    unit: str = ""
    doc: str = ""


def number_list(value: Any) -> tuple[float, ...]:
    """An option that is one number or a list of numbers, as a tuple of floats."""
    if isinstance(value, int | float):
        return (float(value),)
    return tuple(float(v) for v in value)


@dataclass
class Segmentation:
    """Cycles and phases found in a record, with warnings on what looked wrong."""

    cycles: list[Cycle] = field(default_factory=list)
    phases: list[Phase] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def apply(self, record: TestRecord) -> TestRecord:
        """A copy of ``record`` (channels shared) carrying these cycles and phases."""
        return dataclasses.replace(
            record,
            channels=dict(record.channels),
            metadata={**record.metadata, "segmentation_warnings": list(self.warnings)},
            cycles=list(self.cycles),
            phases=list(self.phases),
        )


class ProtocolUnit(ABC):
    """Generator, segmenter and analysis of one test protocol."""

    #: The name ``--protocol`` takes.
    name: ClassVar[str]
    #: One line for ``--help`` and reports.
    description: ClassVar[str]
    #: Generator options (SI units).
    options: ClassVar[Mapping[str, Option]] = {}

    def resolve_options(self, given: Mapping[str, Any] | None) -> dict[str, Any]:
        """Defaults updated with ``given``; unknown option names are errors."""
        given = dict(given or {})
        unknown = sorted(set(given) - set(self.options))
        if unknown:
            raise ValueError(
                f"protocol '{self.name}': unknown option(s) {', '.join(unknown)}; "
                f"known: {', '.join(self.options) or 'none'}"
            )
        return {k: given.get(k, o.default) for k, o in self.options.items()}

    @abstractmethod
    def generate(
        self, options: Mapping[str, Any] | None = None, rig: RigLimits | None = None
    ) -> Protocol:
        """The protocol for the virtual bench or a drive file, checked against ``rig``."""

    @abstractmethod
    def segment(self, record: TestRecord) -> Segmentation:
        """The test's cycles and phases found in a (measured) record."""

    @abstractmethod
    def analyse(self, record: TestRecord) -> list[AnalysisResult]:
        """The analyses of a record that carries this protocol's cycles and phases."""

    def detect(self, record: TestRecord) -> float:
        """How well the record looks like this test, 0 (not at all) to 1 (surely)."""
        return 0.0
