"""Study specs: the YAML describing a parameter sweep, validated and resolved.

:mod:`~bevel_taichi.spec.schema` holds the schema (pydantic models) and the
resolved :class:`Study`; :mod:`~bevel_taichi.spec.source` reads YAML and
reports every problem at its file, line and key (:func:`load_study`).
"""

from .schema import (AnalysisSpec, BifurcationKind, CalibrateSpec, CalibrationTarget, ContinuationSpec, ExecutorSpec,
                     ExpectedPoint, ExpectSpec, IntegrationSpec, Linspace, PhysicalSpec, Study, StudySpec)
from .source import load_study

__all__ = ["AnalysisSpec", "BifurcationKind", "CalibrateSpec", "CalibrationTarget", "ContinuationSpec", "ExecutorSpec",
           "ExpectSpec", "ExpectedPoint", "IntegrationSpec", "Linspace", "PhysicalSpec", "Study", "StudySpec",
           "load_study"]
