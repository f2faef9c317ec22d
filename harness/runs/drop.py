"""The `run-drop` job: one drop with a study, gains and conditions, and its result files."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, replace
from pathlib import Path

from harness.common.files import (
    output_dir,
    write_json_atomic,
    write_rows_csv_atomic,
    write_text_atomic,
)
from harness.config.gains import PitchGains
from harness.config.study import Study, load_study, record_study, study_digest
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
    """A flown `run-drop` job: the loaded study and gains, the result, the setup flown (the
    case's factor, or the Monte Carlo sample's draws, applied), the case and the sample."""

    study: Study
    gains: PitchGains
    result: DropResult
    setup: DropSetup = field(default_factory=DropSetup)
    case: str = "nominal"
    mc_sample: SampleRef | None = None

    def inputs(self) -> dict[str, object]:
        """Everything the drop was flown with, as flown (a default resolved to the study's
        value): summary.json's `inputs`, so that a run folder says what made it."""
        setup, release, mc = self.setup, self.study.release, self.mc_sample
        hang = release.hang_time_s if setup.hang_time_s is None else setup.hang_time_s
        return {
            "case": self.case if mc is None else "monte-carlo sample",
            "factor": setup.factor,
            "monte_carlo": None if mc is None else {
                "seed": mc.seed, "index": mc.index, "noise": mc.noise.value
            },
            "release_alt_m": release.altitude_m if setup.release_alt_m is None
            else setup.release_alt_m,
            "hang_time_s": hang,
            "wind_speed_mps": setup.wind_speed_mps,
            "wind_from": setup.wind_from if setup.wind_from_deg is None
            else f"{setup.wind_from_deg:g} deg",
            "turbulence_mps": setup.turbulence_mps,
            "turbulence_start_s": setup.turbulence_start_s,
            "seed": setup.seed,
            "law": self.gains.law,
            "gains": self.gains.as_dict(),
            "study": self.study.source,
            "study_sha256": study_digest(self.study),
            "aircraft": self.study.aircraft.name,
            "excitation": None if setup.excitation is None
            else dataclasses.asdict(setup.excitation),
        }  # fmt: skip

    def conditions(self) -> str:
        """The conditions in a few words, for figure titles: the case (or the Monte Carlo
        sample), wind, turbulence, seed, hang time and release altitude, and the law."""
        i = self.inputs()
        mc = i["monte_carlo"]
        where = (f"Monte Carlo seed {mc['seed']} sample {mc['index']}" if mc  # type: ignore[index]
                 else f"{i['case']} case")  # fmt: skip
        parts = [where]
        if i["wind_speed_mps"]:
            side = {"head": "ahead", "tail": "behind"}.get(str(i["wind_from"]), i["wind_from"])
            parts.append(f"wind {i['wind_speed_mps']:g} m/s from {side}")
        if i["turbulence_mps"]:
            parts.append(f"turbulence {i['turbulence_mps']:g} m/s")
        if self.setup.excitation is not None:
            e = self.setup.excitation
            parts.append(f"3-2-1-1 {e.amplitude_deg:g}° × {e.pulse_s:g} s at {e.start_s:g} s")
        parts += [f"seed {i['seed']}", f"hang {i['hang_time_s']:g} s",
                  f"release {i['release_alt_m']:g} m", f"law {i['law']}"]  # fmt: skip
        return ", ".join(parts)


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
    excitation: bool = False,
) -> DropOutcome:
    """Validate and fly one drop of loaded inputs, recording its time series: the case and
    setup, or the Monte Carlo sample `mc_sample` names (flown exactly as `monte-carlo` flew it);
    with `excitation`, the study's 3-2-1-1 elevator input added (`calibration.excitation`)."""
    check_gains(study, gains)
    if mc_sample is not None:
        setup = sample_setup(study, gains, mc_sample)
    else:
        setup = setup or DropSetup()
        check_setup(study, setup)
        setup = replace(setup, factor=case_factor(study, case))
    if excitation:
        setup = replace(setup, excitation=study.calibration.excitation)
    result = DropSimulator(study).run(gains, setup, record=True)
    return DropOutcome(study, gains, result, setup, case, mc_sample)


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


def drop_summary(outcome: DropOutcome) -> dict[str, object]:
    """summary.json, and the `run-drop --json` object: the metrics, the law and its gains, and
    every input the drop was flown with (`inputs`)."""
    gains = outcome.gains
    return outcome.result.summary() | {
        "law": gains.law,
        "gains": gains.as_dict(),
        "inputs": outcome.inputs(),
    }


def write_drop_outputs(
    outcome: DropOutcome, out: Path, title: str | None = None, plot: bool = True
) -> list[Path]:
    """Write timeseries.csv (with its flight-log sidecar timeseries.meta.json), summary.json,
    study.resolved.toml and, with `plot`, drop.png into `out`; return their paths. The figure's
    title is `title`, by default the drop's conditions. (Only the figure needs pandas and
    matplotlib: each is imported when it is drawn.)"""
    output_dir(out)
    series = outcome.result.series
    assert series is not None
    paths = [out / "timeseries.csv", out / "summary.json"]
    write_rows_csv_atomic(paths[0], TIMESERIES_COLUMNS, series.select(TIMESERIES_COLUMNS))
    paths.insert(1, sidecar_path(paths[0]))
    write_text_atomic(paths[1], timeseries_metadata(outcome).to_json() + "\n")
    write_json_atomic(paths[2], drop_summary(outcome))
    paths.append(record_study(out, outcome.study))
    if plot:
        from harness.common.figures import save_figure
        from harness.flight.plots import Trace, drop_figure

        paths.append(out / "drop.png")
        title = title or f"pull-up drop: {outcome.conditions()}"
        save_figure(drop_figure([Trace(series.frame)], title=title), paths[-1])
    return paths
