"""Result objects of the identification: :class:`FitResult` and :class:`CompareResult`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from damperlab.record import TestRecord


def _num(v: float | None) -> float | None:
    return None if v is None or not math.isfinite(v) else float(v)


@dataclass(frozen=True)
class ParameterEstimate:
    """One fitted build-sheet number, with its 95 % confidence interval from the
    Jacobian at the solution (``cov = s²(JᵀJ)⁻¹``, ``±1.96·σ``; None where the
    estimator gives none, e.g. a parameter fixed by a module stage)."""

    key: str
    value: float
    initial: float
    std_error: float | None = None
    ci95_low: float | None = None
    ci95_high: float | None = None
    stage: str = ""

    @classmethod
    def from_fit(
        cls, key: str, value: float, initial: float, std_error: float, stage: str = ""
    ) -> ParameterEstimate:
        """An estimate with its standard error and the 95 % interval ``±1.96·σ``."""
        value, std_error = float(value), float(std_error)
        return cls(
            key=key,
            value=value,
            initial=float(initial),
            std_error=std_error,
            ci95_low=value - 1.96 * std_error,
            ci95_high=value + 1.96 * std_error,
            stage=stage,
        )

    def to_summary(self) -> dict[str, Any]:
        return {
            "key": self.key,
            "value": self.value,
            "initial": _num(self.initial),
            "std_error": _num(self.std_error),
            "ci95": None
            if self.ci95_low is None or self.ci95_high is None
            else [_num(self.ci95_low), _num(self.ci95_high)],
            "stage": self.stage,
        }


@dataclass(frozen=True)
class RecordMetrics:
    """The metrics of one record (see :mod:`damperlab.identify.metrics`)."""

    label: str
    metrics: dict[str, float]
    samples: int


@dataclass(frozen=True)
class FitResult:
    """A fitted model: build sheet, parameters with CIs, metrics, convergence."""

    model_kind: str
    sheet_text: str
    params: list[ParameterEstimate]
    per_record: list[RecordMetrics]
    overall: dict[str, float]
    converged: bool
    message: str
    nfev: int
    stages: list[str] = field(default_factory=list)
    replays: list[TestRecord] = field(default_factory=list, repr=False)
    name: str = "fit"

    def param(self, key: str) -> ParameterEstimate:
        """The estimate of ``key`` (e.g. ``damper.q1.c1``)."""
        for p in self.params:
            if p.key == key:
                return p
        raise KeyError(
            f"no fitted parameter '{key}' (fitted: {', '.join(p.key for p in self.params)})"
        )

    def to_summary(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "model": self.model_kind,
            "converged": self.converged,
            "message": self.message,
            "function_evaluations": self.nfev,
            "stages": list(self.stages),
            "params": [p.to_summary() for p in self.params],
            "metrics": {
                "overall": dict(self.overall),
                "records": [
                    {"record": r.label, "samples": r.samples, **r.metrics} for r in self.per_record
                ],
            },
        }

    def to_frame(self) -> pd.DataFrame:
        return (
            pd.DataFrame([p.to_summary() | {"ci95": None} for p in self.params])
            .assign(
                ci95_low=[p.ci95_low for p in self.params],
                ci95_high=[p.ci95_high for p in self.params],
            )
            .drop(columns=["ci95"])
        )

    def figures(self) -> dict[str, Any]:
        from damperlab.plots.fit import plot_fit_records

        return plot_fit_records(self.replays, title=f"{self.model_kind} fit")


@dataclass(frozen=True)
class CompareResult:
    """A record replayed through a sheet: metrics of simulated vs measured force."""

    damper: str
    record_label: str
    metrics: dict[str, float]
    replay: TestRecord = field(repr=False)
    name: str = "compare"

    def to_summary(self) -> dict[str, Any]:
        return {"damper": self.damper, "record": self.record_label, "metrics": dict(self.metrics)}

    def to_frame(self) -> pd.DataFrame:
        r = self.replay
        return pd.DataFrame(
            {
                "time_s": r.time,
                "displacement_m": r.displacement,
                "velocity_m_s": r.velocity,
                "force_measured_N": r["force_measured"],
                "force_simulated_N": r.force,
            }
        )

    def figures(self) -> dict[str, Any]:
        from damperlab.plots.fit import plot_fit_records

        return plot_fit_records([self.replay], title=f"{self.damper}")
