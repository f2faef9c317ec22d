"""Known-answer flight logs: the model flown with known calibration factors, its channels
logged with Gaussian noise (the known-answer tests of tests/calibration/, the benchmark
scripts/bench_calibrate.py and docs/calibration.md).

The flight hangs on the tether before the release, so a replay finds the release in the log as
in a real one; `commands` replaces the controller by fixed commands (elevator deg, aileron deg,
throttle): a log without elevator excitation, for instance; `excitation` adds a 3-2-1-1 to
the elevator command (harness/flight/excitation.py): a system-identification flight."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from harness.config.gains import PitchGains
from harness.config.study import ExcitationConfig, Study
from harness.flight.simulation import DropSetup, DropSimulator, case_scales
from harness.logs import COLUMNS, FlightLog, LogMetadata
from harness.runs.replay import CommandPlayback

#: Standard deviations of the logged channels' noise (a small MEMS autopilot; SI, degrees).
LOG_NOISE = {
    "alt_m": 0.3, "ias_mps": 0.3, "phi_deg": 0.2, "theta_deg": 0.2, "psi_deg": 0.3,
    "p_dps": 0.3, "q_dps": 0.3, "r_dps": 0.3, "ax_mps2": 0.1, "ay_mps2": 0.1, "az_mps2": 0.2,
    "vn_mps": 0.05, "ve_mps": 0.05, "vd_mps": 0.05,
}  # fmt: skip


def known_answer_log(
    study: Study,
    gains: PitchGains,
    factors: Mapping[str, float],
    duration_s: float = 10.0,
    rate_hz: float = 50.0,
    noise: Mapping[str, float] | None = None,
    seed: int = 0,
    commands: tuple[float, float, float] | None = None,
    excitation: ExcitationConfig | None = None,
) -> FlightLog:
    """A log of `duration_s` after the release (after a 1 s hang), flown with `factors`, sampled
    at `rate_hz`, with `noise` (default LOG_NOISE; {} for none) from a generator seeded by
    `seed`; with `excitation` (the study's `calibration.excitation`, for instance) the 3-2-1-1
    added to the elevator command (harness/flight/excitation.py), in the logged command too."""
    sim = dataclasses.replace(study.simulation, time_limit_s=duration_s,
                              cruise_hold_s=duration_s)  # fmt: skip
    flown = dataclasses.replace(study, simulation=sim)
    scales = dataclasses.replace(case_scales(study, 0.0), factors=tuple(factors.items()))
    # fixed commands: a playback of one command row, held from the start
    source = CommandPlayback(flown, [0.0], [commands]) if commands is not None else None
    result = DropSimulator(flown).run(
        gains,
        DropSetup(scales=scales, hang_time_s=1.0, excitation=excitation),
        record=True,
        source=source,
    )
    frame = result.timeseries
    step = max(1, round(1.0 / (rate_hz * study.simulation.dt_s)))
    log = frame.iloc[::step][list(COLUMNS)].reset_index(drop=True)
    log["t_s"] = log["t_s"] - log["t_s"].iloc[0]
    rng = np.random.default_rng(seed)
    for name, sd in (LOG_NOISE if noise is None else noise).items():
        log[name] = log[name] + rng.normal(0.0, sd, len(log))
    log["psi_deg"] = np.mod(log["psi_deg"], 360.0)
    # the commands as the autopilot computed them (a log's floats): rounded, a small positive
    # throttle of the airspeed hold would read 0, which the aircraft's ESC flies differently
    # (freewheeling, not driven: aircraft/tandem_uav/Systems/esc.xml)
    truth = ", ".join(f"{k} {v:g}" for k, v in factors.items()) or "the aircraft as it is"
    meta = LogMetadata(
        source_format="csv", aircraft=study.aircraft.name, sample_rate_hz=rate_hz,
        channel_sources={c: "synthetic: pullup-jsb simulation" for c in COLUMNS},
        notes=("SYNTHETIC known-answer log, simulated and not flown", f"truth: {truth}",
               f"noise seed {seed}"),
    )  # fmt: skip
    return FlightLog(log, meta)
