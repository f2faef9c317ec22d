"""The sensor-noise modes of a Monte Carlo run (paper §4.2; harness/runs/monte_carlo.py uses them).

A module of its own, without the simulation's imports, so that the command line can offer the
modes as choices without loading JSBSim.
"""

from __future__ import annotations

from enum import Enum


class NoiseMode(str, Enum):
    """How the Monte Carlo sensor noise on θ, q and V_I is set (docs/monte-carlo.md)."""

    awgn = "awgn"  # MATLAB awgn(x, snr): signal power 0 dBW, σ = 10^(-SNR/20) in signal units
    snr_measured = "snr-measured"  # awgn(x, snr, 'measured'): σ relative to the signal's RMS
    mems = "mems"
    off = "off"
