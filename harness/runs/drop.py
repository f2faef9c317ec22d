"""The `run-drop` job: one drop with a study, gains and conditions, and its result files."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from harness.common.files import (
    output_dir,
    write_json_atomic,
    write_rows_csv_atomic,
    write_text_atomic,
)
from harness.config.gains import PitchGains
from harness.config.study import Study, load_study, record_study
from harness.flight.laws import check_gains, load_gains
from harness.flight.simulation import DropResult, DropSetup, DropSimulator, case_factor, check_setup
from harness.logs import COLUMNS, LogMetadata
from harness.logs.schema import sidecar_path
from harness.runs.samples import SampleRef, sample_setup

# Columns of timeseries.csv, in order: the canonical flight-log channels first (docs/log-schema.md),
# then the simulation's own.
TIMESERIES_COLUMNS = (
    "t_s", "stage", "alt_m", "ias_mps", "tas_mps", "phi_deg", "theta_deg", "theta_cmd_deg",
    "psi_deg", "p_dps", "q_dps", "r_dps", "alpha_deg", "beta_deg", "ax_mps2", "ay_mps2",
    "az_mps2", "vn_mps", "ve_mps", "vd_mps", "elevator_cmd_deg", "aileron_cmd_deg",
    "throttle_cmd", "elevon_left_deg", "elevon_right_deg", "prop_rpm", "ground_speed_mps",
    "climb_rate_mps",
)  # fmt: skip


@dataclass(frozen=True)
class DropJob:
    """A `run-drop` request as the user gave it (paths and names, not yet loaded)."""

    study_path: Path | None = None
    gains_path: Path | None = None
    case: str = "nominal"
    setup: DropSetup = field(default_factory=DropSetup)
    mc_sample: SampleRef | None = None  # fly this Monte Carlo sample instead of case and setup
    law: str | None = None  # the control law (None: the gains file's, else the paper's)
    aircraft: Path | None = None  # fly this aircraft folder instead of the study's


@dataclass
class DropOutcome:
    """A flown `run-drop` job: the loaded study and gains, and the result."""

    study: Study
    gains: PitchGains
    result: DropResult


def run_drop_job(job: DropJob) -> DropOutcome:
    """Load, validate and fly one drop, recording its time series: the job's case and setup,
    or the Monte Carlo sample it names (flown exactly as `monte-carlo` flew it)."""
    study = load_study(job.study_path, job.aircraft)
    gains = load_gains(job.gains_path, job.law)
    return fly_drop(study, gains, job.case, job.setup, job.mc_sample)


def fly_drop(
    study: Study,
    gains: PitchGains,
    case: str = "nominal",
    setup: DropSetup | None = None,
    mc_sample: SampleRef | None = None,
) -> DropOutcome:
    """Validate and fly one drop of loaded inputs, recording its time series: the case and
    setup, or the Monte Carlo sample `mc_sample` names (flown exactly as `monte-carlo` flew it)."""
    check_gains(study, gains)
    if mc_sample is not None:
        setup = sample_setup(study, gains, mc_sample)
    else:
        setup = setup or DropSetup()
        check_setup(study, setup)
        setup = replace(setup, factor=case_factor(study, case))
    result = DropSimulator(study).run(gains, setup, record=True)
    return DropOutcome(study, gains, result)


def timeseries_metadata(outcome: DropOutcome) -> LogMetadata:
    """The flight-log sidecar of timeseries.csv, so that a simulated run replays like a flight."""
    study = outcome.study
    return LogMetadata(
        source_file="timeseries.csv",
        source_format="csv",
        aircraft=study.aircraft.folder.name,
        sample_rate_hz=1.0 / study.simulation.dt_s,
        channel_sources={c: "pullup-jsb simulation (true state)" for c in COLUMNS},
        notes=(
            f"simulated by pullup-jsb run-drop with study {study.source}",
            "t_s is the time since release: the tethered hang runs at negative times",
        ),
    )


def write_drop_outputs(
    outcome: DropOutcome, out: Path, title: str, plot: bool = True
) -> list[Path]:
    """Write timeseries.csv (with its flight-log sidecar timeseries.meta.json), summary.json,
    study.resolved.toml and, with `plot`, drop.png into `out`; return their paths. (Only the
    figure needs pandas and matplotlib: each is imported when it is drawn.)"""
    output_dir(out)
    series = outcome.result.series
    assert series is not None
    paths = [out / "timeseries.csv", out / "summary.json"]
    write_rows_csv_atomic(paths[0], TIMESERIES_COLUMNS, series.select(TIMESERIES_COLUMNS))
    paths.insert(1, sidecar_path(paths[0]))
    write_text_atomic(paths[1], timeseries_metadata(outcome).to_json() + "\n")
    gains = outcome.gains
    write_json_atomic(
        paths[2], outcome.result.summary() | {"law": gains.law, "gains": gains.as_dict()}
    )
    paths.append(record_study(out, outcome.study))
    if plot:
        from harness.common.figures import save_figure
        from harness.flight.plots import Trace, drop_figure

        paths.append(out / "drop.png")
        save_figure(drop_figure([Trace(series.frame)], title=title), paths[-1])
    return paths
