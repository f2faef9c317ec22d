"""Make the synthetic sample flight log of `pullup-jsb replay` (data/logs/sample_drop.csv).

The "flight" is a perturbed simulation, so that a replay has something to disagree with: the
aerodynamic coefficients scaled (`--aero-scale`), a steady wind and Dryden turbulence, a release
at θ ≈ −75° (the paper's flight test, §4.2) after a tethered hang, noise on the controller's
sensors and on every logged channel. It is logged at `--rate` Hz in the canonical schema with
its metadata sidecar, which labels it synthetic and records the command that made it:

    python scripts/make_sample_log.py --out data/logs/sample_drop.csv
"""

from __future__ import annotations

import argparse
import dataclasses
import shlex
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from harness.gains import PitchGains, load_gains
from harness.jsbsim_adapter import SensorNoise
from harness.logs import COLUMNS, COMMANDS, FlightLog, LogMetadata, write_csv
from harness.paths import default_gains_path
from harness.simulation import DropSetup, DropSimulator
from harness.study import Study, load_study

# Standard deviations of the noise on the logged channels (a small MEMS autopilot), SI.
LOG_NOISE = {
    "alt_m": 0.3, "ias_mps": 0.3, "phi_deg": 0.3, "theta_deg": 0.3, "psi_deg": 0.5,
    "p_dps": 0.5, "q_dps": 0.5, "r_dps": 0.5, "ax_mps2": 0.2, "ay_mps2": 0.2, "az_mps2": 0.2,
    "vn_mps": 0.1, "ve_mps": 0.1, "vd_mps": 0.1,
}  # fmt: skip
# ... and on the controller's sensed inputs in the simulated flight.
SENSOR_NOISE = SensorNoise(ax_mps2=0.2, az_mps2=0.2, theta_deg=0.3, phi_deg=0.3, q_dps=0.5,
                           p_dps=0.5, ias_mps=0.3)  # fmt: skip


def parse_args(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("data/logs/sample_drop.csv"))
    p.add_argument("--aero-scale", type=float, default=0.85, help="aero coefficient factor")
    p.add_argument("--wind-speed", type=float, default=4.0, help="steady wind, m/s")
    p.add_argument("--wind-from", type=float, default=45.0, help="wind from, deg true")
    p.add_argument("--turbulence", type=float, default=3.0, help="Dryden wind at 6 m, m/s")
    p.add_argument("--release-theta", type=float, default=-75.0, help="release pitch, deg")
    p.add_argument("--hang", type=float, default=1.0, help="tethered hang before release, s")
    p.add_argument("--rate", type=float, default=50.0, help="log rate, Hz")
    p.add_argument("--seed", type=int, default=7, help="JSBSim and noise seed")
    return p.parse_args(argv)


def aero_only(study: Study) -> Study:
    """The study with only the aerodynamic coefficients perturbed by a case factor."""
    p = dataclasses.replace(study.perturbation, mass_inertia=False, thrust=False,
                            deadzone=False, release_theta=False)  # fmt: skip
    return dataclasses.replace(study, perturbation=p)


def fly(args: argparse.Namespace, gains: PitchGains) -> tuple[Study, pd.DataFrame]:
    """The perturbed drop's recorded time series (true state and commands, 1/dt Hz)."""
    study = aero_only(load_study())
    setup = DropSetup(
        factor=args.aero_scale - 1.0,
        release_theta_deg=args.release_theta,
        hang_time_s=args.hang,
        wind_speed_mps=args.wind_speed,
        wind_from_deg=args.wind_from,
        turbulence_mps=args.turbulence,
        noise=SENSOR_NOISE,
        seed=args.seed,
    )
    result = DropSimulator(study).run(gains, setup, record=True)
    print(f"simulated flight: {'success' if result.success else result.reason}, "
          f"{result.summary()}")  # fmt: skip
    assert result.timeseries is not None
    return study, result.timeseries


def as_log(frame: pd.DataFrame, dt_s: float, rate_hz: float, seed: int) -> pd.DataFrame:
    """Every n-th row at `rate_hz`, time from the first sample, Gaussian noise on the states."""
    step = max(1, round(1.0 / (rate_hz * dt_s)))
    log = frame.iloc[::step][list(COLUMNS)].reset_index(drop=True)
    log["t_s"] = log["t_s"] - log["t_s"].iloc[0]
    rng = np.random.default_rng(seed)
    for name, sd in LOG_NOISE.items():
        log[name] = log[name] + rng.normal(0.0, sd, len(log))
    log["psi_deg"] = np.mod(log["psi_deg"], 360.0)
    log[list(COMMANDS)] = log[list(COMMANDS)].round(4)
    return log


def metadata(
    args: argparse.Namespace, study: Study, gains: PitchGains, rate_hz: float
) -> LogMetadata:
    """The sidecar: labelled synthetic, with the generating command and the hidden truth."""
    command = "python scripts/make_sample_log.py " + shlex.join(sys.argv[1:])
    return LogMetadata(
        source_file=args.out.name,
        source_format="csv",
        aircraft=study.aircraft.name,
        sample_rate_hz=rate_hz,
        channel_sources={c: "synthetic: pullup-jsb simulation" for c in COLUMNS},
        notes=(
            "SYNTHETIC flight log, simulated and not flown: a sample for pullup-jsb replay",
            f"generated by: {command.strip()}",
            f"truth: aero coefficients x{args.aero_scale:g}, wind {args.wind_speed:g} m/s from "
            f"{args.wind_from:g} deg, Dryden turbulence {args.turbulence:g} m/s at 6 m, release "
            f"theta {args.release_theta:g} deg after a {args.hang:g} s hang, seed {args.seed}",
            "flown by the pull-up controller with the shipped gains "
            + ", ".join(f"{k} {v:.6g}" for k, v in dataclasses.asdict(gains).items()),
            "noise: controller sensors and logged channels (sd) "
            + ", ".join(f"{k} {v:g}" for k, v in LOG_NOISE.items()),
        ),
    )


def main(argv: list[str] | None = None) -> None:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    gains = load_gains(default_gains_path())
    study, frame = fly(args, gains)
    log = FlightLog(as_log(frame, study.simulation.dt_s, args.rate, args.seed),
                    metadata(args, study, gains, args.rate))  # fmt: skip
    args.out.parent.mkdir(parents=True, exist_ok=True)
    path = write_csv(log, args.out)
    print(f"wrote {path} ({path.stat().st_size / 1024:.0f} KiB) and its sidecar")


if __name__ == "__main__":
    main()
