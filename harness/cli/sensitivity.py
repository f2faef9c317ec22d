"""`pullup-jsb sensitivity`: which parameters decide the pull-up (Morris, Sobol, delta and
Monte Carlo filtering on SALib), with a progress bar and a table of the leading indices."""

from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from harness.cli import app
from harness.cli.common import (
    AircraftOption,
    ForceOption,
    GainsOption,
    LawOption,
    SchedulerOption,
    StudyOption,
    WorkersOption,
    console,
    print_sources,
    titled_table,
    user_errors,
)
from harness.cli.view import print_view_hint
from harness.config.noise_mode import NoiseMode

if TYPE_CHECKING:  # the library is imported by the command itself, when it runs
    from rich.progress import Progress
    from rich.table import Table

    from harness.runs.sensitivity.job import SensitivityResult


class MethodName(str, Enum):
    morris = "morris"
    sobol = "sobol"
    rsa = "rsa"


def _resume_hint(out: Path | None = None, **_: object) -> str:
    return f"continue with: pullup-jsb sensitivity --out {out} --resume"


@app.command("sensitivity")
@user_errors(interrupted=_resume_hint)
def sensitivity(
    method: Annotated[
        MethodName | None,
        typer.Option(
            help="morris (screening, default), sobol (S1, ST with 95 % intervals) or rsa "
            "(delta and Monte Carlo filtering of given samples; the default with --from-mc)."
        ),
    ] = None,
    n: Annotated[
        int | None,
        typer.Option(
            "-n",
            help="Morris trajectories (default 20), Sobol base samples, a power of two "
            "(default 1024: N (D + 2) drops), rsa rows (default 1000).",
        ),
    ] = None,
    param: Annotated[
        list[str] | None,
        typer.Option(
            "--param",
            help="A parameter to analyse, NAME or NAME=LOW:HIGH (repeatable; default: every "
            "Monte Carlo parameter with its study range).",
        ),
    ] = None,
    second_order: Annotated[
        bool, typer.Option("--second-order", help="sobol: also the S2 of every pair.")
    ] = False,
    gains: GainsOption = None,
    law: LawOption = None,
    study: StudyOption = None,
    aircraft: AircraftOption = None,
    calibration: Annotated[
        Path | None,
        typer.Option(help="calibration.json of `calibrate`: its factors' 95 % intervals."),
    ] = None,
    from_mc: Annotated[
        Path | None,
        typer.Option("--from-mc", help="Analyse the samples.csv of this monte-carlo run."),
    ] = None,
    noise: Annotated[
        NoiseMode | None,
        typer.Option(
            help="Sensor noise as in monte-carlo: awgn (default), snr-measured, mems, off."
        ),
    ] = None,
    seed: Annotated[int | None, typer.Option(help="Seed of the sample (default 0).")] = None,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("runs/sensitivity"),
    resume: Annotated[
        bool,
        typer.Option(
            "--resume", help="Continue the run checkpointed in OUT (its options read back)."
        ),
    ] = False,
    force: ForceOption = False,
) -> None:
    """Share out the variance of each Table 2 metric and of success among the Monte Carlo's
    parameters (and a calibration's factors); write indices.csv, samples.csv,
    convergence.csv/.png, bars_<output>.png and summary.json into OUT (docs/sensitivity.md)."""
    from harness.runs.sensitivity.job import SensitivityJob, run_sensitivity

    job = SensitivityJob(
        method.value if method else None, n, seed, second_order, tuple(param or ()),
        noise.value if noise else None, law, _text(gains), _text(study), _text(calibration),
        _text(from_mc), _text(aircraft),
    )  # fmt: skip
    with _progress() as bar:
        task = bar.add_task("drops", total=None)
        result = run_sensitivity(
            job, out, force, resume, workers, scheduler,
            on_start=lambda total, done: bar.update(task, total=total, completed=done),
            on_done=lambda k: bar.advance(task, k),
        )  # fmt: skip
    print_sources(result.study)
    _render(result, out)


def _text(path: Path | None) -> str | None:
    return str(path) if path is not None else None


def _progress() -> "Progress":
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        "ETA",
        TimeRemainingColumn(),
        console=console(),
        transient=True,
    )


def _render(result: "SensitivityResult", out: Path) -> None:
    f = result.findings
    for output in result.outputs:
        console().print(indices_table(result, output))
    if f.resumed_at is not None:
        console().print(f"resumed at row {f.resumed_at}")
    console().print(f"{len(f.table)} rows, {f.flown} drops flown now, wall time {f.wall_s:.1f} s")
    console().print(f"wrote {out}")
    print_view_hint(out)


COLUMNS = {
    "sobol": (("S1", "S1_conf"), ("ST", "ST_conf")),
    "morris": (("mu_star", "mu_star_conf"), ("sigma", None)),
    "rsa": (("delta", "delta_conf"), ("S1", "S1_conf")),
}


def indices_table(result: "SensitivityResult", output: str) -> "Table":
    """One output's indices, the parameters in decreasing order of the method's main one;
    ± the 95 % half-width; the KS distance of a pass/fail output."""
    from harness.runs.sensitivity.outputs import label

    f = result.findings
    shown = COLUMNS[f.method]
    binary = output in result.binary
    rows = [r for r in f.analysis.rows if r["output"] == output]
    key = shown[-1][0] if f.method == "sobol" else shown[0][0]
    rows.sort(key=lambda r: -_or_low(r[key if not binary or f.method != "rsa" else "ks"]))
    columns = ("parameter", *(c for c, _ in shown), *(("KS", "p") if binary else ()))
    table = titled_table(f"{f.method}: {label(output)}", columns)
    for r in rows:
        cells = [_pm(r[c], r[conf] if conf else None) for c, conf in shown]
        if binary:
            cells += [_pm(r["ks"], None), _pm(r["ks_pvalue"], None)]
        table.add_row(str(r["parameter"]), *cells)
    note = next((r["note"] for r in rows if r["note"]), "")
    if note:
        table.caption = str(note)
    return table


def _or_low(value: object) -> float:
    v = float(value)  # type: ignore[arg-type]
    return v if v == v else -1.0


def _pm(value: object, conf: object) -> str:
    v = float(value)  # type: ignore[arg-type]
    if v != v:
        return "—"
    c = float(conf) if conf is not None else float("nan")  # type: ignore[arg-type]
    return f"{v:.3g} ± {c:.2g}" if c == c else f"{v:.3g}"
