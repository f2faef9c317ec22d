"""`pullup-jsb study NAME`: a study in one resumable run, and its report. One command per
plug-in of harness/studies/__init__.py (`STUDIES`), all alike: the plan is checked, the
output folder claimed (as every command claims its OUT), the sources printed, the sub-runs run
or skipped under two progress bars, the report written."""

import inspect
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from harness.cli import app
from harness.cli.common import (
    AircraftOption,
    WorkersOption,
    console,
    print_sources,
    user_errors,
    verbatim,
)
from harness.cli.view import print_view_hint
from harness.studies import STUDIES, StudyEntry

if TYPE_CHECKING:
    from rich.progress import TaskID

    from harness.studies.framework import StudyResult

study_app = typer.Typer(help="Run a study of many runs in one command.", no_args_is_help=True)
app.add_typer(study_app, name="study")


def _continue_hint(**_: object) -> str:
    return "run the same command again to continue (finished sub-runs are kept)"


def run_study_command(
    name: str,
    out: Path | None = None,
    workers: int | None = None,
    seeds: int | None = None,
    quick: bool = False,
    plan: Path | None = None,
    report_only: bool = False,
    force: bool = False,
    aircraft: Path | None = None,
    alternate: bool = False,
    **extra: str | None,
) -> None:
    """What every `study` command does (the plug-in `name` of STUDIES; `alternate`: its
    `--FLAG` study, `extra` the options only that one takes)."""
    from harness.common.errors import UserError
    from harness.common.extras import require_extra
    from harness.runs.farm import check_workers
    from harness.studies.framework import check_report_only, claim_study_output

    entry, command = STUDIES[name], f"study {name}"
    given = {k: v for k, v in extra.items() if v is not None}
    if entry.alternate:
        flag, _, other = entry.alternate
        if given and not alternate:
            option = next(iter(given)).replace("_", "-")
            raise UserError(f"--{option} goes with --{flag} (it adds to that study's sub-runs)")
        if alternate:
            entry, command = other, f"{command} --{flag}"
    out = out if out is not None else Path(entry.default_out)
    if force and report_only:
        raise UserError("--force and --report-only do not go together (--force would remove "
                        "the sub-runs the report reads)")  # fmt: skip
    check_workers(workers)
    for needed in entry.extras:
        require_extra(needed, command)
    the_plan = entry.function("load")(plan, quick, seeds, aircraft)
    if report_only and not out.is_dir():
        raise UserError(f"--report-only: {out} holds no run of {command}")
    claim_study_output(out, command, force)
    print_sources(the_plan.study)
    with SubRunBar(command) as bar:
        run = entry.function("run")
        study_run: StudyResult = run(the_plan, out, workers, bar, run=not report_only, **given)
    if report_only:
        check_report_only(out, study_run.missing)
    report = entry.function("report")(study_run)
    ran = len(study_run.markers) - len(study_run.skipped)
    console().print(f"{len(study_run.skipped)} sub-runs already finished, {ran} run now")
    for note in study_run.notes:  # what the report could not do, e.g. compare
        console().print(f"[yellow]{verbatim(note)}[/]")
    console().print(f"wrote {report}")
    print_view_hint(out)


def _options(entry: StudyEntry) -> list[tuple[str, object, object]]:
    """(parameter, annotation, default) of a study command: the common options, then the
    alternate study's flag and its own options."""
    common: list[tuple[str, object, object]] = [
        ("out", Annotated[Path | None, typer.Option(
            help=f"Study folder: REPORT.md, figures, tables; sub-runs under OUT/runs "
            f"(default {entry.default_out}).")], None),
        ("workers", WorkersOption, None),
        ("seeds", Annotated[int | None, typer.Option(
            help="Tuning seeds 1..N (default: the plan's).")], None),
        ("quick", Annotated[bool, typer.Option(
            "--quick", help="The plan's tiny \\[quick] sizes.")], False),
        ("plan", Annotated[Path | None, typer.Option(
            help=f"Plan TOML (default: {entry.plan}).")], None),
        ("report_only", Annotated[bool, typer.Option(
            "--report-only", help="Run nothing: report the finished sub-runs.")], False),
        ("force", Annotated[bool, typer.Option(
            "--force", help="Remove this study's earlier sub-runs in OUT first.")], False),
        ("aircraft", AircraftOption, None),
    ]  # fmt: skip
    if entry.alternate is None:
        return common
    flag, flag_help, other = entry.alternate
    flag_option = Annotated[bool, typer.Option(f"--{flag}", help=flag_help)]
    extra = [
        (key.replace("-", "_"), Annotated[str | None, typer.Option(f"--{key}", help=text)], None)
        for key, text in other.options
    ]
    return [*common, ("alternate", flag_option, False), *extra]


def _command(name: str, entry: StudyEntry) -> None:
    """Register `pullup-jsb study NAME` for the plug-in: one function for every study, its
    options (`_options`) as its signature."""

    def study_command(**options: object) -> None:
        run_study_command(name, **options)  # type: ignore[arg-type]

    study_command.__signature__ = inspect.Signature(  # type: ignore[attr-defined]
        [
            inspect.Parameter(key, inspect.Parameter.KEYWORD_ONLY, default=default,
                              annotation=annotation)
            for key, annotation, default in _options(entry)
        ]
    )  # fmt: skip
    study_command.__doc__ = (
        f"{entry.help} Killed and run again, it continues: finished sub-runs are skipped, a "
        "tuning run resumes."
    )
    study_app.command(name)(user_errors(interrupted=_continue_hint)(study_command))


for _name, _entry in STUDIES.items():
    _command(_name, _entry)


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

    def end(self, name: str, skipped: bool, reason: str = "") -> None:
        if self.current is not None:
            self.progress.remove_task(self.current)
            self.current = None
        if self.overall is not None:
            self.progress.advance(self.overall)
        if reason:
            verdict = f"[yellow]not run[/]: {verbatim(reason)}"
        else:
            verdict = "[dim]skipped (finished)[/]" if skipped else "[green]done[/]"
        self.progress.console.print(f"{name}: {verdict}")
