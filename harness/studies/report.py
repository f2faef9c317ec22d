"""The reproduction report (`docs/reproduction/REPORT.md`): the findings
(harness/studies/findings.py), the figures (harness/studies/figures.py) and the Markdown
(harness/studies/markdown.py) of a finished `study paper` run, with its CSV tables; the
findings of the plan's compared models beside them (harness/studies/comparison.py)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

import pandas as pd

from harness.common.files import write_csv_atomic, write_text_atomic
from harness.studies.comparison import ModelFindings
from harness.studies.figures import write_figures
from harness.studies.findings import Finding, findings
from harness.studies.markdown import (
    commands_section,
    findings_section,
    header,
    table5_section,
    table6_section,
    table8_section,
    table9_section,
    table10_section,
)
from harness.studies.reproduction import (
    INVOCATIONS,
    RUNS_DIR,
    Compared,
    InvocationLog,
    Plan,
    StudyRun,
    Tables,
    collect_tables,
)

REPORT = "REPORT.md"


def write_tables(t: Tables, models: Sequence[ModelFindings], out: Path) -> None:
    """The report's CSV tables; findings.csv holds every compared model's findings, one row
    per model and finding (column `model`, this report's model first)."""
    items = [{"model": m.model, **asdict(f)} for m in models for f in m.items or ()]
    frames = {
        "table6.csv": t.table6,
        "table6_seeds.csv": t.strategy_seeds,
        "convergence.csv": t.convergence,
        "table8.csv": t.table8,
        "table8_seeds.csv": t.variant_seeds,
        "table5.csv": t.table5,
        "findings.csv": pd.DataFrame(items),
    }
    frames |= {f"table10_{mode}.csv": frame for mode, frame in t.table10.items()}
    frames |= {f"table9_{noise}.csv": frame for noise, frame in t.table9.items()}
    for name, frame in frames.items():
        write_csv_atomic(out / name, frame)


def write_report(study_run: StudyRun) -> Path:
    """Collect the tables, draw the figures, write the CSV tables and REPORT.md; return it."""
    ctx = study_run.ctx
    tables = collect_tables(study_run)
    notes = _log_notes(study_run)
    items = _findings(study_run, tables, notes)
    own = ModelFindings(ctx.plan.model, _study_name(ctx.plan), ctx.out, ctx.plan.source, items)
    models = [own, *(_compared_findings(c) for c in study_run.compared)]
    figures = write_figures(study_run, tables)
    write_tables(tables, models, ctx.out)
    if study_run.log is None:  # --report-only: the invocations as they were
        invocations = InvocationLog(ctx.out / RUNS_DIR / INVOCATIONS).past
    else:
        invocations = study_run.log.update(study_run, finished=True)
    text = (
        "\n\n".join(
            [
                header(study_run, invocations),
                findings_section(models, ctx.out),
                table6_section(tables, figures),
                table8_section(tables, figures),
                table5_section(tables),
                table9_section(tables, figures, ctx.plan.study.monte_carlo.paper.runs),
                table10_section(tables, figures, notes),
                commands_section(study_run, invocations),
            ]
        )
        + "\n"
    )
    path = ctx.out / REPORT
    write_text_atomic(path, text)
    return path


def _findings(study_run: StudyRun, tables: Tables, notes: Sequence[str]) -> tuple[Finding, ...]:
    synthetic = any("synthetic" in note.lower() for note in notes)
    return tuple(findings(tables, study_run.ctx.plan.criteria, synthetic))


def _compared_findings(c: Compared) -> ModelFindings:
    """A compared model's findings from its own sub-runs (None when they have not finished)."""
    name = _study_name(c.plan)
    if c.run is None:
        return ModelFindings(c.entry.model, name, c.out, c.plan.source, None, c.note)
    items = _findings(c.run, collect_tables(c.run), _log_notes(c.run))
    return ModelFindings(c.entry.model, name, c.out, c.plan.source, items)


def _study_name(plan: Plan) -> str:
    """The file name of the study a plan flies."""
    return Path(str(plan.study.source)).name


def _log_notes(study_run: StudyRun) -> list[str]:
    for marker in study_run.markers:
        if marker["name"].startswith("replay-"):
            return list(marker["summary"].get("log_notes", []))
    return []
