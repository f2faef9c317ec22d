"""`pullup-jsb calibrate`: the aircraft's calibration factors fitted to a flight log (or to
published metrics, `--targets`), with 95 % intervals and identifiability (docs/calibration.md)."""

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from harness.cli import app
from harness.cli.common import (
    ForceOption,
    GainsOption,
    SchedulerOption,
    StudyOption,
    WorkersOption,
    console,
    out_untouched,
    print_sources,
    titled_table,
    user_errors,
)
from harness.cli.replay import LogFormat, Mode
from harness.cli.view import print_view_hint

if TYPE_CHECKING:
    from rich.table import Table

    from harness.calibration.job import CalibrationRun


@app.command("calibrate")
@user_errors(interrupted=out_untouched)
def calibrate_command(
    log: Annotated[
        Path | None, typer.Argument(help="Flight log: PX4 .ulg, ArduPilot .bin or CSV.")
    ] = None,
    mode: Annotated[
        Mode, typer.Option(help="open: the log's commands fly the model; closed: our controller.")
    ] = Mode.open,
    gains: GainsOption = None,
    study: StudyOption = None,
    factors: Annotated[
        str | None,
        typer.Option(
            help="Comma-separated factors to fit (default: the study's "
            "calibration.factors), e.g. lift,drag,elevon_pitch."
        ),
    ] = None,
    bounds: Annotated[
        list[str] | None,
        typer.Option(help="A factor's bounds NAME=LO,HI (repeatable; default: the study's)."),
    ] = None,
    targets: Annotated[
        Path | None,
        typer.Option(help="TOML of a drop case and metric targets, fitted instead of a log."),
    ] = None,
    format: Annotated[LogFormat, typer.Option(help="Log format.")] = LogFormat.auto,
    mapping: Annotated[
        Path | None,
        typer.Option(help="JSON surface mapping (ULog, DataFlash) or column mapping (CSV)."),
    ] = None,
    wind_speed: Annotated[float, typer.Option(help="Steady wind during the log, m/s.")] = 0.0,
    wind_from: Annotated[float, typer.Option(help="Direction the wind comes from, deg.")] = 0.0,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    out: Annotated[
        Path | None, typer.Option(help="Output folder (default runs/calibrate/NAME).")
    ] = None,
    force: ForceOption = False,
) -> None:
    """Fit the aircraft's calibration factors to LOG (output error: the model flown from the
    log's release state) or to the metrics of --targets; write calibration.json, fit.csv,
    overlay.png and a calibrated aircraft with its starter study into OUT. Exit 1 when the fit
    does not converge (the best point is written)."""
    from harness.calibration.job import CalibrateJob, run_calibration
    from harness.calibration.outputs import write_outputs
    from harness.calibration.spec import CalibrationError
    from harness.common.files import staged_output
    from harness.runs.replay import Wind

    if (log is None) == (targets is None):
        raise CalibrationError("give either a flight LOG or --targets FILE (not both)")
    source = log if log is not None else targets
    out = out or Path("runs/calibrate") / f"{source.stem}-{mode.value if log else 'targets'}"
    job = CalibrateJob(
        log,
        targets,
        mode.value,
        gains,
        study,
        factors,
        tuple(bounds or ()),
        Wind(wind_speed, wind_from),
        format.value,
        mapping,
        workers,
        scheduler,
    )
    with staged_output(out, "calibrate", force) as stage:
        run = run_calibration(job, on_start=print_sources)
        paths = stage.final(write_outputs(run, stage.path))
    console().print(factor_table(run))
    console().print(fit_table(run))
    console().print(f"{run.problem.flights} drops flown in {run.wall_s:.1f} s")
    for path in paths:
        console().print(f"wrote {path}")
    print_view_hint(out)
    if not run.converged:
        rounds = enumerate(run.calibration.rounds, 1)
        k, fitted = next((k, f) for k, (f, _) in rounds if not f.converged)
        console().print(
            f"the fit did not converge (round {k}: {fitted.message}); the best point is written"
        )
        raise typer.Exit(1)


def factor_table(run: "CalibrationRun") -> "Table":
    """The factors: value, 95 % interval, identifiable or why not."""
    from harness.calibration.outputs import factor_table as rows

    table = titled_table("calibration factors", ["factor", "start", "value", "95 % interval",
                                                 "identifiable"])  # fmt: skip
    for name, f in rows(run).items():
        if f.get("at_bound"):
            table.add_row(name, f"{f['start']:.4g}", f"{f['value']:.4g}", "—",
                          f"no: {f['why']}")  # fmt: skip
        elif f["value"] is None:
            table.add_row(name, f"{f['start']:.4g}", "—", "—", f"no: {f.get('why', '')}")
        else:
            lo, hi = f["ci95"]
            table.add_row(name, f"{f['start']:.4g}", f"{f['value']:.4g}",
                          f"[{lo:.4g}, {hi:.4g}]", "yes")  # fmt: skip
    return table


def fit_table(run: "CalibrationRun") -> "Table":
    """Per residual group, the RMS error before and after."""
    from harness.calibration.outputs import fit_frame

    frame = fit_frame(run)
    first = frame.columns[0]
    table = titled_table("fit before and after", [first, *frame.columns[1:]])
    for row in frame.itertuples(index=False):
        table.add_row(*(f"{v:.4g}" if isinstance(v, float) else str(v) for v in row))
    return table
