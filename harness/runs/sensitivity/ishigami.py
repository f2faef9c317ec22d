"""The Ishigami function (Ishigami & Homma 1990), the standard check of a sensitivity code:
f(x) = sin x1 + a sin² x2 + b x3⁴ sin x1 on [−π, π]³, a = 7, b = 0.1, whose Sobol indices are
known in closed form (Saltelli et al. 2008, §4.6; Sobol' & Levitan 1999):

    V  = a²/8 + b π⁴/5 + b² π⁸/18 + 1/2
    V1 = (1 + b π⁴/5)² / 2,   V2 = a²/8,   V3 = 0
    VT1 = V1 + 8 b² π⁸/225,   VT2 = V2,    VT3 = 8 b² π⁸/225

It flies through the same code path as the drops (`SensitivityRun`, the farm, the checkpoint,
the analysis), so tests/runs/test_sensitivity.py and scripts/bench_sensitivity.py check the
whole path against these numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from harness.config.study import Study
from harness.runs.sensitivity.problem import Parameter, Problem

A, B = 7.0, 0.1
PROBLEM = Problem(tuple(Parameter(f"x{i}", -math.pi, math.pi, "", "Ishigami") for i in (1, 2, 3)))
OUTPUT = "y"


def ishigami(x1: float, x2: float, x3: float) -> float:
    return math.sin(x1) + A * math.sin(x2) ** 2 + B * x3**4 * math.sin(x1)


def analytic_indices() -> dict[str, tuple[float, float, float]]:
    """{"S1": (S1 of x1, x2, x3), "ST": (...)}: the closed forms of the module docstring."""
    pi4, pi8 = math.pi**4, math.pi**8
    v = A**2 / 8 + B * pi4 / 5 + B**2 * pi8 / 18 + 0.5
    v1, v2 = (1 + B * pi4 / 5) ** 2 / 2, A**2 / 8
    vt3 = 8 * B**2 * pi8 / 225
    return {"S1": (v1 / v, v2 / v, 0.0), "ST": ((v1 + vt3) / v, v2 / v, vt3 / v)}


@dataclass(frozen=True)
class IshigamiTask:
    """Row `index` of a sample: its x1, x2, x3 (rad)."""

    index: int
    x: tuple[float, ...]


def ishigami_task(index: int, values: dict[str, float]) -> IshigamiTask:
    return IshigamiTask(index, tuple(values[name] for name in PROBLEM.names))


def fly_ishigami(study: Study, task: IshigamiTask) -> dict[str, object]:
    """Worker side: one row's value (the study is the farm's, unused)."""
    return {OUTPUT: ishigami(*task.x)}
