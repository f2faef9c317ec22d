"""`pullup-jsb replay`: a flight log against the simulation started from its release state."""

import math
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from harness.cli import app
from harness.cli.common import (
    AcmiOption,
    AircraftOption,
    ForceOption,
    GainsOption,
    StudyOption,
    console,
    out_untouched,
    print_sources,
    titled_table,
    user_errors,
)
from harness.cli.view import print_view_hint

if TYPE_CHECKING:  # the library is imported by the command itself, when it runs
    from rich.table import Table

    from harness.runs.replay import Replay


class LogFormat(str, Enum):
    auto = "auto"
    csv = "csv"
    ulog = "ulog"
    dataflash = "dataflash"


class Mode(str, Enum):
    closed = "closed"
    open = "open"


@app.command("replay")
@user_errors(interrupted=out_untouched)
def replay_command(
    log: Annotated[Path, typer.Argument(help="Flight log: PX4 .ulg, ArduPilot .bin or CSV.")],
    format: Annotated[LogFormat, typer.Option(help="Log format.")] = LogFormat.auto,
    mode: Annotated[
        Mode, typer.Option(help="closed: our controller flies; open: the log's commands do.")
    ] = Mode.closed,
    gains: GainsOption = None,
    study: StudyOption = None,
    aircraft: AircraftOption = None,
    mapping: Annotated[
        Path | None,
        typer.Option(help="JSON surface mapping (ULog, DataFlash) or column mapping (CSV)."),
    ] = None,
    wind_speed: Annotated[float, typer.Option(help="Steady wind during the drop, m/s.")] = 0.0,
    wind_from: Annotated[float, typer.Option(help="Direction the wind comes from, deg.")] = 0.0,
    out: Annotated[
        Path | None, typer.Option(help="Output folder (default runs/replay/LOGNAME-MODE).")
    ] = None,
    force: ForceOption = False,
    acmi: AcmiOption = None,
) -> None:
    """Replay LOG against the simulation started from the log's own release state; print the
    paper's Table 10 and write comparison.csv, fit.csv and overlay.png into OUT (--acmi FILE:
    both sides for Tacview)."""
    from harness.common.files import staged_output
    from harness.config.study import load_study
    from harness.flight.laws import check_gains, load_gains
    from harness.runs.acmi import check_acmi_path, write_acmi
    from harness.runs.replay import Wind, read_replay_log, replay, write_outputs

    wind = Wind(wind_speed, wind_from)
    if acmi is not None:
        check_acmi_path(acmi, force)
    out = out or Path("runs/replay") / f"{log.stem}-{mode.value}"
    with staged_output(out, "replay", force) as stage:
        the_study = load_study(study, aircraft)
        print_sources(the_study)
        the_gains = load_gains(gains)
        check_gains(the_study, the_gains)
        flight_log = read_replay_log(log, format.value, mapping)
        rp = replay(flight_log, the_study, the_gains, mode.value, wind, log.name)
        paths = stage.final(write_outputs(rp, stage.path))
    if acmi is not None:
        sides = [("simulation", rp.sim.frame), ("flight log", rp.log.frame)]
        paths.append(write_acmi(acmi, sides, the_study, f"replay of {rp.name}"))
    console().print(table10(rp))
    console().print(fit_table(rp))
    for path in paths:
        console().print(f"wrote {path}")
    print_view_hint(out)
    if rp.result.reason.startswith("diverged"):  # nothing to compare: the job's answer is no
        typer.echo(f"the simulation {rp.result.reason}", err=True)
        raise typer.Exit(1)


def table10(rp: "Replay") -> "Table":
    """The paper's Table 10: each metric of the simulation and the log, bias and times."""
    verdict = "" if rp.result.success else f" (simulation: {rp.result.reason})"
    columns = ("metric", "sim", "log", "bias", "t sim (s)", "t log (s)")
    table = titled_table(f"Table 10, {rp.name}, {rp.mode} loop{verdict}", columns)
    for r in rp.rows:
        bias = "—" if math.isnan(r.bias_pct) else f"{r.bias_pct:+.1f} %"
        table.add_row(r.label, _fmt(r.sim), _fmt(r.log), bias, _fmt(r.t_max_sim_s),
                      _fmt(r.t_max_log_s))  # fmt: skip
    return table


def fit_table(rp: "Replay") -> "Table":
    """Per-channel fit statistics on the log's time grid."""
    columns = ("channel", "samples", "RMSE", "NRMSE", "Theil's U")
    table = titled_table("fit, simulation against log", columns)
    for row in rp.fit.itertuples(index=False):
        table.add_row(row.channel, str(row.samples), _fmt(row.rmse, 3), _fmt(row.nrmse, 3),
                      _fmt(row.theil_u, 3))  # fmt: skip
    return table


def _fmt(value: float, digits: int = 2) -> str:
    return "—" if not math.isfinite(value) else f"{value:.{digits}f}"
