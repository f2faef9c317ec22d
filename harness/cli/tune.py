"""`pullup-jsb tune`: the paper's improved NSGA-II on the evaluation farm, with a progress bar."""

import math
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from harness.cli import app
from harness.cli.common import (
    AircraftOption,
    ForceOption,
    LawOption,
    SchedulerOption,
    StudyOption,
    WorkersOption,
    console,
    print_sources,
    user_errors,
)
from harness.cli.view import print_view_hint

if TYPE_CHECKING:  # the library is imported by the command itself, when it runs
    from rich.progress import Progress

    from harness.tuning.job import GenerationReport, TuneResult


class StrategyName(str, Enum):
    A = "A"
    B = "B"


def _resume_hint(out: Path, **_: object) -> str:
    return f"continue with: pullup-jsb tune --out {out} --resume"


@app.command("tune")
@user_errors(interrupted=_resume_hint)
def tune(
    study: StudyOption = None,
    aircraft: AircraftOption = None,
    strategy: Annotated[
        StrategyName | None,
        typer.Option(help="A: standard NSGA-II; B: the paper's adaptive one (default B)."),
    ] = None,
    priority: Annotated[
        str | None,
        typer.Option(help="Importance vector of the study: paper, C, D, E or F (default paper)."),
    ] = None,
    pop: Annotated[int | None, typer.Option(help="Population (default: the study's).")] = None,
    gens: Annotated[int | None, typer.Option(help="Generations (default: the study's).")] = None,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    seed: Annotated[int | None, typer.Option(help="Random seed of the run (default 1).")] = None,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("runs/tune"),
    resume: Annotated[
        bool,
        typer.Option(
            "--resume", help="Continue the run checkpointed in OUT (its options are read back)."
        ),
    ] = False,
    robust: Annotated[
        bool,
        typer.Option(
            "--robust", help="Count rp over the cases plus the study's [robust] Monte Carlo drops."
        ),
    ] = False,
    scenarios: Annotated[
        int | None, typer.Option(help="--robust: number K of scenarios (default: the study's).")
    ] = None,
    scenario_seed: Annotated[
        int | None, typer.Option(help="--robust: Monte Carlo seed of the scenarios.")
    ] = None,
    law: LawOption = None,
    force: ForceOption = False,
) -> None:
    """Tune the genes of a pitch control law (the paper's six by default); write history.csv,
    runtime.csv, pareto.csv, best_gains.json, checkpoint.json and the Fig. 7, 8, 10 plots
    into OUT. Exit 1 when no individual pulled up."""
    from harness.common.files import check_writable, claim_output
    from harness.config.study import load_study
    from harness.runs.farm import make_farm
    from harness.tuning.job import (
        TuneJob,
        check_resumed_robust,
        resumed_options,
        robust_config,
        tune_config,
    )

    given = {
        "strategy": strategy.value if strategy else None,
        "priority": priority,
        "pop_size": pop,
        "n_generations": gens,
        "seed": seed,
        "law": law,
    }
    if resume:
        config, saved_study = resumed_options(out, given)
        check_resumed_robust(config, robust, scenarios, scenario_seed)
        loaded = load_study(study or saved_study, aircraft)
    else:
        loaded = load_study(study, aircraft)
        config = tune_config(loaded, given, robust_config(loaded, robust, scenarios, scenario_seed))
    print_sources(loaded)
    with make_farm(loaded, workers, scheduler) as farm:
        job = TuneJob(loaded, config, farm, out)  # checks the options before OUT is touched
        if resume:
            check_writable(out)
        else:
            claim_output(out, "tune", force, also=", --resume to continue it")
        typer.echo(LEGEND)
        if console().is_terminal:
            with _progress() as bar:
                task = bar.add_task("tune", total=config.n_generations, gen="", stats="")
                result = job.run(resume, lambda report: _advance(bar, task, report))
        else:  # a log file or a pipe: one whole line a generation, never a cut bar
            result = job.run(resume, lambda r: typer.echo(f"generation {_gen(r)}: {_stats(r)}"))
    _render(result)


LEGEND = (
    "evaluations: drops flown; n(rp=1): individuals that pass all three cases; fc: the best "
    "comprehensive fitness of the paper's Eq. 19 (priority mode; — in normal mode)"
)


def _progress() -> "Progress":
    from rich.progress import (
        BarColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(
        TextColumn("[bold]generation {task.fields[gen]}"),
        BarColumn(),
        TextColumn("{task.fields[stats]}"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=console(),
    )


def _stats(r: "GenerationReport") -> str:
    fc = "—" if math.isnan(r.best_fc) else f"{r.best_fc:g}"
    return (
        f"evaluations {r.simulations}  cache hits {r.cache_hits}  n(rp=1) {r.n_rp1}  "
        f"best fc {fc}  {r.mode} mode"
    )


def _gen(r: "GenerationReport") -> str:
    return f"{r.generation + 1}/{r.n_generations}"


def _advance(bar: "Progress", task: int, r: "GenerationReport") -> None:
    bar.update(task, completed=r.generation + 1, gen=_gen(r), stats=_stats(r))


def _render(result: "TuneResult") -> None:
    c = result.counters
    hits = c["cache_hits"] / max(1, c["cache_hits"] + c["simulations"])
    if result.resumed_from is not None:
        console().print(f"resumed after generation {result.resumed_from}")
    console().print(
        f"{c['simulations']} drops flown, cache hit rate {hits:.0%}, {c['failures']} failed "
        f"evaluations, {result.elapsed_s:.1f} s"
    )
    if result.best is None:
        console().print("[red]no individual pulled up in its nominal case[/]")
        raise typer.Exit(1)
    else:
        from harness.config.gains import gains_text

        objectives = ", ".join(f"{v:.4g}" for v in result.best_objectives or ())
        console().print(f"best gains {gains_text(result.best)}", highlight=False)
        console().print(f"objectives (rp, a_z, V_I, H_d, α) {objectives}", highlight=False)
        console().print(f"→ {result.out / 'best_gains.json'}")
    console().print(f"wrote {result.out}")
    print_view_hint(result.out)
