"""`pullup-jsb run-drop`: one airdrop, its metrics table, time series and figure."""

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
    LawOption,
    PolicyOption,
    StudyOption,
    console,
    out_untouched,
    print_sources,
    titled_table,
    user_errors,
)
from harness.cli.view import print_view_hint
from harness.config.noise_mode import NoiseMode

if TYPE_CHECKING:  # the library is imported by the command itself, when it runs
    from rich.table import Table

    from harness.api import Drop


class WindFrom(str, Enum):
    head = "head"
    tail = "tail"


@app.command("run-drop")
@user_errors(interrupted=out_untouched)
def run_drop(
    study: StudyOption = None,
    aircraft: AircraftOption = None,
    gains: GainsOption = None,
    law: LawOption = None,
    policy: PolicyOption = None,
    case: Annotated[
        str, typer.Option(help="Perturbation case: nominal, plus or minus.")
    ] = "nominal",
    release_alt: Annotated[float | None, typer.Option(help="Release altitude, m.")] = None,
    hang_time: Annotated[
        float | None, typer.Option(help="Tethered hang before release, s.")
    ] = None,
    wind_speed: Annotated[float, typer.Option(help="Steady wind, m/s.")] = 0.0,
    wind_from: Annotated[WindFrom, typer.Option(help="Wind from ahead or behind.")] = WindFrom.head,
    turbulence: Annotated[float, typer.Option(help="Dryden reference wind at 6 m, m/s.")] = 0.0,
    seed: Annotated[int, typer.Option(help="JSBSim random seed (noise, turbulence).")] = 0,
    mc_seed: Annotated[
        int | None, typer.Option(help="Fly sample --mc-index of this Monte Carlo seed.")
    ] = None,
    mc_index: Annotated[int | None, typer.Option(help="Monte Carlo sample index.")] = None,
    mc_noise: Annotated[
        NoiseMode, typer.Option(help="Noise mode of that Monte Carlo run.")
    ] = NoiseMode.awgn,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("runs/drop"),
    force: ForceOption = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object only.")] = False,
    plot: Annotated[bool, typer.Option(help="Write drop.png (--no-plot skips the figure).")] = True,
    acmi: AcmiOption = None,
    excitation: Annotated[
        bool,
        typer.Option(
            "--excitation",
            help="Add the study's 3-2-1-1 elevator input (calibration.excitation): a "
            "system-identification flight for calibrate.",
        ),
    ] = False,
) -> None:
    """Simulate one airdrop and the four-stage pull-up; write timeseries.csv, summary.json and
    drop.png (the paper's Fig. 16 panels) into OUT. With --mc-seed and --mc-index, fly that
    `monte-carlo` sample (its draws replace the case, wind, turbulence and seed options).
    --acmi FILE also writes the flight for Tacview (ACMI 2.2). --excitation flies the study's
    3-2-1-1 elevator input on top of the controller (docs/calibration.md)."""
    import json

    from harness.api import fly
    from harness.flight.simulation import DropSetup

    setup = DropSetup(
        release_alt_m=release_alt,
        hang_time_s=hang_time,
        wind_speed_mps=wind_speed,
        wind_from=wind_from.value,
        turbulence_mps=turbulence,
        seed=seed,
    )
    if (mc_seed is None) != (mc_index is None):
        from harness.runs.samples import MonteCarloError

        raise MonteCarloError("--mc-seed and --mc-index go together: give both or neither")
    drop = fly(study, gains, law=law, case=case, setup=setup, mc_seed=mc_seed, mc_index=mc_index,
               mc_noise=mc_noise.value, aircraft=aircraft, out=out, force=force, plot=plot,
               acmi=acmi, policy=policy, excitation=excitation)  # fmt: skip
    if as_json:
        typer.echo(json.dumps(drop.summary))
        print_sources(drop.study, stderr=True)  # stdout holds the JSON object alone
    else:
        print_sources(drop.study)
        console().print(metrics_table(drop))
        for path in drop.paths:
            console().print(f"wrote {path}")
        print_view_hint(out)
    if not drop.success:
        raise typer.Exit(1)


def metrics_table(drop: "Drop") -> "Table":
    """The drop's metrics beside the success limits, and its stage entry times, titled with
    the conditions it was flown in."""
    s, limits = drop.result.summary(), drop.study.success
    verdict = "[green]success[/]" if drop.success else f"[red]failed[/]: {s['reason']}"
    columns = ("metric", "value", "limit", "at t (s)")
    table = titled_table(f"drop, {drop.conditions}: {verdict}", columns)
    rows = (
        ("a_z,max (m/s²)", "az_max_mps2", limits.az_max_mps2, "t_az_max_s"),
        ("V_I,max (m/s)", "vi_max_mps", limits.vi_max_mps, "t_vi_max_s"),
        ("H_d,max (m)", "hd_max_m", limits.hd_max_m, "t_hd_max_s"),
        ("α_max (°)", "alpha_max_deg", limits.alpha_max_deg, "t_alpha_max_s"),
    )
    for label, key, limit, t_key in rows:
        table.add_row(label, f"{s[key]:.2f}", f"< {limit:g}", _fmt(s[t_key]))
    for label, key in (
        ("stage 2 entry", "t_prep_s"),
        ("stage 3 entry", "t_pullup_s"),
        ("stage 4 entry", "t_cruise_s"),
        ("end", "t_end_s"),
    ):
        table.add_row(label, "", "", _fmt(s[key]))
    return table


def _fmt(value: object) -> str:
    return "—" if value is None else f"{value:.2f}"
