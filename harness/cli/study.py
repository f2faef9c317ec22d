"""`pullup-jsb study paper`: the paper's studies in one resumable run, and the report."""

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from harness.cli import app
from harness.cli.common import PolicyOption, WorkersOption, console, print_sources, user_errors
from harness.cli.view import print_view_hint

if TYPE_CHECKING:
    from rich.progress import TaskID

study_app = typer.Typer(help="Reproduce a paper's studies in one command.", no_args_is_help=True)
app.add_typer(study_app, name="study")


def _continue_hint(**_: object) -> str:
    return "run the same command again to continue (finished sub-runs are kept)"


@study_app.command("paper")
@user_errors(interrupted=_continue_hint)
def paper(
    out: Annotated[
        Path,
        typer.Option(help="Study folder: REPORT.md, figures, tables; the sub-runs under OUT/runs."),
    ] = Path("docs/reproduction"),
    workers: WorkersOption = None,
    seeds: Annotated[
        int | None, typer.Option(help="Seeds 1..N of Strategies A and B (default: the plan's).")
    ] = None,
    quick: Annotated[
        bool, typer.Option("--quick", help="The plan's tiny \\[quick] sizes.")
    ] = False,
    plan: Annotated[
        Path | None, typer.Option(help="Plan TOML (default: data/studies/reproduction.toml).")
    ] = None,
    report_only: Annotated[
        bool, typer.Option("--report-only", help="Run nothing: report the finished sub-runs.")
    ] = False,
) -> None:
    """Run Zhang et al. (Drones 2025)'s studies — Strategies A and B over seeds (Table 6), the
    priority variants C-F (Table 8), the run times (Table 5), the Monte Carlo (Table 9), the
    replay of the sample log (Table 10) — and write OUT/REPORT.md beside the paper's numbers.
    Killed and run again, it continues: finished sub-runs are skipped, a tuning run resumes."""
    from harness.common.files import check_writable
    from harness.studies.report import write_report
    from harness.studies.reproduction import load_plan, run_study

    the_plan = load_plan(plan, quick=quick, seeds=seeds)
    check_writable(out)
    print_sources(the_plan.study)
    with SubRunBar() as bar:
        study_run = run_study(the_plan, out, workers, bar, run=not report_only)
    report = write_report(study_run)
    console().print(
        f"{len(study_run.skipped)} sub-runs already finished, "
        f"{len(study_run.markers) - len(study_run.skipped)} run now"
    )
    console().print(f"wrote {report}")
    print_view_hint(out)


class SubRunBar:
    """Two bars: the sub-runs of the study, and the steps of the current one."""

    def __init__(self, title: str = "study paper") -> None:
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
        )

        self.title = title
        self.progress = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            console=console(),
        )
        self.overall: TaskID | None = None
        self.current: TaskID | None = None

    def __enter__(self) -> "SubRunBar":
        self.progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.stop()

    def begin(self, name: str, total: int, index: int, count: int) -> None:
        if self.overall is None:
            self.overall = self.progress.add_task(f"{self.title}: sub-runs", total=count)
        self.current = self.progress.add_task(name, total=total)

    def step(self, completed: int) -> None:
        if self.current is not None:
            self.progress.update(self.current, completed=completed)

    def end(self, name: str, skipped: bool) -> None:
        if self.current is not None:
            self.progress.remove_task(self.current)
            self.current = None
        if self.overall is not None:
            self.progress.advance(self.overall)
        verdict = "[dim]skipped (finished)[/]" if skipped else "[green]done[/]"
        self.progress.console.print(f"{name}: {verdict}")


@study_app.command("priority")
@user_errors
def priority(
    out: Annotated[
        Path,
        typer.Option(help="Study folder: REPORT.md, figures, tables; the sub-runs under OUT/runs."),
    ] = Path("docs/reproduction/priority"),
    workers: WorkersOption = None,
    quick: Annotated[bool, typer.Option("--quick", help="The plan's tiny [quick] sizes.")] = False,
    plan: Annotated[
        Path | None, typer.Option(help="Plan TOML (default: data/studies/priority.toml).")
    ] = None,
    report_only: Annotated[
        bool, typer.Option("--report-only", help="Run nothing: report the finished sub-runs.")
    ] = False,
) -> None:
    """Run the readings of the paper's priority scheme (§3.5: fc choosing parents or survivors,
    plain or constrained domination of failed runs) — Strategies A and B under each reading
    (rp = 1 share, Fig. 7; hypervolume) and the variants C-F of Table 7 with a control (Table 8)
    — and write OUT/REPORT.md with Welch's t of every difference. Killed and run again, it
    continues: finished sub-runs are skipped, a tuning run resumes."""
    from harness.common.extras import require_extra

    require_extra("study", "study priority")  # its report's hypervolume, after hours of runs
    from harness.studies.priority_report import write_priority_report
    from harness.studies.priority_study import load_priority_plan, run_priority_study

    the_plan = load_priority_plan(plan, quick=quick)
    with SubRunBar("study priority") as bar:
        study_run = run_priority_study(the_plan, out, workers, bar, run=not report_only)
    report = write_priority_report(study_run)
    console().print(
        f"{len(study_run.skipped)} sub-runs already finished, "
        f"{len(study_run.markers) - len(study_run.skipped)} run now"
    )
    console().print(f"wrote {report}")


@study_app.command("laws")
@user_errors(interrupted=_continue_hint)
def laws(
    out: Annotated[
        Path | None,
        typer.Option(
            help="Study folder: REPORT.md, figures, tables; the sub-runs under OUT/runs "
            "(default docs/reproduction/laws-seeds, with --shipped docs/reproduction/laws)."
        ),
    ] = None,
    workers: WorkersOption = None,
    quick: Annotated[bool, typer.Option("--quick", help="The plan's tiny [quick] sizes.")] = False,
    plan: Annotated[
        Path | None, typer.Option(help="Plan TOML (default: data/studies/laws.toml).")
    ] = None,
    report_only: Annotated[
        bool, typer.Option("--report-only", help="Run nothing: report the finished sub-runs.")
    ] = False,
    shipped: Annotated[
        bool,
        typer.Option(
            "--shipped",
            help="Fly every law's shipped gains (data/gains/) through the plan's [shipped] "
            "Monte Carlo instead of tuning.",
        ),
    ] = False,
    policy: PolicyOption = None,
) -> None:
    """Tune each control law of the plan with the same budget and seeds, fly each run's chosen
    gains through the same Monte Carlo, and write OUT/REPORT.md: which law pulls up, by how
    much, where (Welch's t across seeds, Wilson intervals)? With --shipped: every law's
    shipped gains through one large Monte Carlo (Wilson, pairwise Fisher, Table 2 extremes,
    success maps, where each loses); --policy module:function flies a policy beside them (law
    policy, docs/gym.md). Killed and run again, it continues: finished sub-runs are skipped, a
    tuning run resumes."""
    from harness.common.files import check_writable
    from harness.studies.laws_study import load_laws_plan

    if policy is not None and not shipped:
        from harness.studies.laws_study import PlanError

        raise PlanError("--policy goes with --shipped: a policy has no genes to tune")
    the_plan = load_laws_plan(plan, quick=quick)
    out = out or Path("docs/reproduction/laws" if shipped else "docs/reproduction/laws-seeds")
    check_writable(out)
    print_sources(the_plan.study)
    with SubRunBar("study laws") as bar:
        if shipped:
            from harness.studies.laws_shipped import run_shipped_study
            from harness.studies.laws_shipped_report import write_shipped_report

            study_run = run_shipped_study(
                the_plan, out, workers, bar, run=not report_only, policy=policy
            )
        else:
            from harness.studies.laws_study import run_laws_study

            study_run = run_laws_study(the_plan, out, workers, bar, run=not report_only)
    if shipped:
        report = write_shipped_report(study_run)
    else:
        from harness.studies.laws_report import write_laws_report

        report = write_laws_report(study_run)
    console().print(
        f"{len(study_run.skipped)} sub-runs already finished, "
        f"{len(study_run.markers) - len(study_run.skipped)} run now"
    )
    console().print(f"wrote {report}")
