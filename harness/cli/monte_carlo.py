"""`pullup-jsb monte-carlo`: robustness runs (paper §4.2), samples.csv, envelope.png, Table 9."""

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from harness.cli import app
from harness.cli.common import (
    AcmiOption,
    AircraftOption,
    ForceOption,
    GainsOption,
    LawOption,
    PolicyOption,
    SchedulerOption,
    StudyOption,
    WorkersOption,
    console,
    out_untouched,
    print_sources,
    titled_table,
    user_errors,
)
from harness.cli.view import print_view_hint
from harness.config.noise_mode import NoiseMode

if TYPE_CHECKING:  # the library is imported by the command itself, when it runs
    from rich.progress import Progress
    from rich.table import Table

    from harness.runs.monte_carlo import Extreme, MonteCarloResult

# (metric key, Table 9 label, key of the paper's value in [monte_carlo.paper])
TABLE9_ROWS = (
    ("az_max_mps2", "a_z,max (m/s²)", "az_max_mps2"),
    ("vi_max_mps", "V_I,max (m/s)", "vi_max_mps"),
    ("hd_max_m", "H_d,max (m)", "hd_max_m"),
    ("alpha_max_deg", "α_max (°)", "alpha_max_deg"),
)
WORST_SHOWN = 10  # failed runs listed at most


@app.command("monte-carlo")
@user_errors(interrupted=out_untouched)
def monte_carlo(
    gains: GainsOption = None,
    law: LawOption = None,
    policy: PolicyOption = None,
    runs: Annotated[
        int | None, typer.Option("-n", "--runs", help="Number of runs (default: the study's).")
    ] = None,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    seed: Annotated[
        int, typer.Option(help="Monte Carlo seed: sample i is drawn from (seed, i).")
    ] = 0,
    noise: Annotated[
        NoiseMode,
        typer.Option(
            help="Sensor noise: awgn (the paper's SNR as MATLAB awgn), snr-measured, mems, off."
        ),
    ] = NoiseMode.awgn,
    study: StudyOption = None,
    aircraft: AircraftOption = None,
    calibration: Annotated[
        Path | None,
        typer.Option(
            help="calibration.json of pullup-jsb calibrate: draw its factors from "
            "their intervals instead of the paper's ±20 % on the aerodynamics."
        ),
    ] = None,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("runs/monte-carlo"),
    force: ForceOption = False,
    acmi: AcmiOption = None,
    mc_index: Annotated[
        int | None, typer.Option(help="--acmi: the sample whose recorded trace to write.")
    ] = None,
) -> None:
    """Fly N drops with every factor of the paper's §4.2 drawn at random (parameter spread, wind,
    Dryden turbulence, sensor noise); write samples.csv, summary.json and envelope.png (the
    paper's Fig. 15) into OUT and print Table 9 beside the paper's. Re-fly sample I alone with
    `pullup-jsb run-drop --mc-seed SEED --mc-index I --mc-noise NOISE` (or write it for Tacview
    with --acmi FILE --mc-index I)."""
    from harness.api import monte_carlo as fly_monte_carlo

    with _progress() as progress:
        task = progress.add_task("drops", total=None)
        mc = fly_monte_carlo(
            study, gains, law=law, runs=runs, seed=seed, noise=noise.value, workers=workers,
            scheduler=scheduler, aircraft=aircraft, out=out, force=force, policy=policy, acmi=acmi,
            mc_index=mc_index, calibration=calibration,
            on_start=lambda total: progress.update(task, total=total),
            on_done=lambda n: progress.advance(task, n),
        )  # fmt: skip
    result, paths = mc.result, mc.paths
    print_sources(result.study)
    console().print(table9(result))
    console().print(worst_runs(result))
    console().print(f"wall time {result.wall_s:.1f} s")
    for path in paths:
        console().print(f"wrote {path}")
    print_view_hint(out)


def _progress() -> "Progress":
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    return Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console(),
        transient=True,
    )


def table9(result: "MonteCarloResult") -> "Table":
    """The extremes over all runs and over the successful ones beside the paper's (all of its
    runs succeeded), and the success rate with its 95 % Wilson interval."""
    s, paper = result.summary, result.study.monte_carlo.paper
    columns = ("metric", "max, all runs", "run", "max, successful", "run", f"paper ({paper.runs})")
    table = titled_table(f"Table 9: {s.runs} runs, noise {result.job.noise.value}", columns)
    every, ok = _by_metric(s.extremes), _by_metric(s.extremes_successful)
    for key, label, paper_key in TABLE9_ROWS:
        table.add_row(
            label, *every.get(key, NONE), *ok.get(key, NONE), f"{getattr(paper, paper_key):g}"
        )
    rate, interval = f"{s.successes}/{s.runs} = {s.rate:.0%}", f"{s.rate_low:.0%}–{s.rate_high:.0%}"
    table.add_row("success", rate, "", f"95 % CI {interval}", "", f"{paper.success_rate:.0%}")
    return table


NONE = ("—", "—")


def _by_metric(extremes: "Sequence[Extreme]") -> dict[str, tuple[str, str]]:
    return {e.metric: (f"{e.value:.2f}", str(e.index)) for e in extremes}


def worst_runs(result: "MonteCarloResult") -> "Table":
    """The failed runs with their reasons (the first few), else the run of each extreme."""
    table = titled_table("worst runs")
    table.add_column("index", justify="right")
    table.add_column("why")
    failures = result.summary.failures
    for index, reason in failures[:WORST_SHOWN]:
        table.add_row(str(index), f"[red]failed[/]: {reason}")
    if len(failures) > WORST_SHOWN:
        table.add_row("…", f"{len(failures) - WORST_SHOWN} more failed runs in samples.csv")
    for e in result.summary.extremes:
        table.add_row(str(e.index), f"largest {e.metric} = {e.value:.2f}")
    return table
