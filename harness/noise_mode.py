"""The sensor-noise modes of a Monte Carlo run (paper §4.2; harness/monte_carlo.py uses them).

A module of its own, without the simulation's imports, so that the command line can offer the
modes as choices without loading JSBSim.
"""

from __future__ import annotations

from enum import Enum


class NoiseMode(str, Enum):
    """How the sensor noise of every sample is set."""

    snr = "snr"
    mems = "mems"
    off = "off"
