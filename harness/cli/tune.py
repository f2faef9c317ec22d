"""`pullup-jsb tune`: the paper's improved NSGA-II on the evaluation farm, with a progress bar."""

from __future__ import annotations

import math
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from harness.cli import app
from harness.cli.common import SchedulerOption, StudyOption, WorkersOption, console, user_errors

if TYPE_CHECKING:  # the library is imported by the command itself, when it runs
    from harness.tuning import GenerationReport, TuneResult


class StrategyName(str, Enum):
    A = "A"
    B = "B"


@app.command("tune")
@user_errors
def tune(
    study: StudyOption = None,
    strategy: Annotated[
        StrategyName, typer.Option(help="A: standard NSGA-II; B: the paper's adaptive one.")
    ] = StrategyName.B,
    priority: Annotated[
        str, typer.Option(help="Importance vector of the study: paper, C, D, E or F.")
    ] = "paper",
    pop: Annotated[int | None, typer.Option(help="Population (default: the study's).")] = None,
    gens: Annotated[int | None, typer.Option(help="Generations (default: the study's).")] = None,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    seed: Annotated[int, typer.Option(help="Random seed of the run.")] = 1,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("runs/tune"),
    resume: Annotated[
        bool, typer.Option("--resume", help="Continue the run checkpointed in OUT.")
    ] = False,
) -> None:
    """Tune the six pitch-PID genes; write history.csv, runtime.csv, pareto.csv,
    best_gains.json, checkpoint.json and the Fig. 7, 8, 10 plots into OUT."""
    from harness.farm import make_farm
    from harness.study import load_study
    from harness.tuning import TuneConfig, TuneJob

    loaded = load_study(study)
    config = TuneConfig(
        strategy.value,
        priority,
        loaded.ga.population if pop is None else pop,
        loaded.ga.generations if gens is None else gens,
        seed,
    )
    with make_farm(loaded, workers, scheduler) as farm:
        job = TuneJob(loaded, config, farm, out)
        with _progress() as bar:
            task = bar.add_task("tune", total=config.n_generations, gen="", stats="")
            result = job.run(resume, lambda report: _advance(bar, task, report))
    _render(result)


def _progress() -> Progress:
    return Progress(
        TextColumn("[bold]generation {task.fields[gen]}"),
        BarColumn(),
        TextColumn("{task.fields[stats]}"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=console,
    )


def _advance(bar: Progress, task: int, r: GenerationReport) -> None:
    fc = "—" if math.isnan(r.best_fc) else f"{r.best_fc:g}"
    stats = (
        f"evaluations {r.simulations}  cache hits {r.cache_hits}  n(rp=1) {r.n_rp1}  "
        f"best fc {fc}  {r.mode}"
    )
    bar.update(
        task, completed=r.generation + 1, gen=f"{r.generation}/{r.n_generations - 1}", stats=stats
    )


def _render(result: TuneResult) -> None:
    c = result.counters
    hits = c["cache_hits"] / max(1, c["cache_hits"] + c["simulations"])
    if result.resumed_from is not None:
        console.print(f"resumed after generation {result.resumed_from}")
    console.print(
        f"{c['simulations']} drops flown, cache hit rate {hits:.0%}, {c['failures']} failed "
        f"evaluations, {result.elapsed_s:.1f} s"
    )
    if result.best is None:
        console.print("[red]no individual pulled up in its nominal case[/]")
        raise typer.Exit(1)
    else:
        objectives = ", ".join(f"{v:.4g}" for v in result.best_objectives or ())
        console.print(f"best gains {result.best}, objectives (rp, a_z, V_I, H_d, α) {objectives}")
        console.print(f"→ {result.out / 'best_gains.json'}")
    console.print(f"wrote {result.out}")
