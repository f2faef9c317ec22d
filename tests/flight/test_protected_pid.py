"""The envelope-protected PID (harness/flight/laws/protected_pid.py): without protection it is
the paper's law step for step; the protection is the nose-down increment its formula says, holds
the integrator while it acts, and lowers the α a drop reaches."""

from __future__ import annotations

import numpy as np
import pytest

from harness.config.gains import PitchGains
from harness.flight.controller import Sensed
from harness.flight.laws import LAWS
from harness.flight.simulation import DropSetup

LAW = LAWS["protected-pid"]


def protected(paper: PitchGains, **protection: float) -> PitchGains:
    values = paper.as_dict() | {"alpha_on": 7.0, "k_alpha": 0.0, "az_on": 35.0, "k_az": 0.0}
    return PitchGains.of("protected-pid", values | protection)


def at(alpha_deg: float, az_mps2: float, ias_mps: float = 30.0) -> Sensed:
    return Sensed(0.0, 0.01, 0.0, 0.0, 0.0, 0.0, 0.0, ias_mps, (alpha_deg, az_mps2))


def test_it_reads_alpha_and_az_and_has_the_papers_six_genes_and_four_more():
    assert LAW.signals == ("alpha_deg", "az_mps2")
    assert LAW.genes == ("kp", "ki", "kd", "ka", "kb", "kc", "alpha_on", "k_alpha", "az_on", "k_az")


def test_without_protection_it_flies_the_papers_law_bit_for_bit(simulator, default_gains):
    paper = simulator.run(default_gains, DropSetup(), record=True)
    mine = simulator.run(protected(default_gains), DropSetup(), record=True)
    assert np.array_equal(paper.timeseries.to_numpy(), mine.timeseries.to_numpy(), equal_nan=True)


def test_the_increment_and_the_held_integrator(study, default_gains):
    gains = protected(default_gains, k_alpha=1.5, k_az=0.2, alpha_on=7.0, az_on=35.0)
    loop = LAW.pitch_loop(gains, study)
    paper = LAWS["variable-pid"].pitch_loop(default_gains, study)
    # below both onsets: the paper's command, integrator moving
    assert loop.update(2.0, 0.5, at(6.0, -30.0)) == paper.update(2.0, 0.5, at(6.0, -30.0))
    assert loop.integral == paper.integral == pytest.approx(0.02)
    # α 9° (2° past the onset) and |a_z| 38 (3 past): δp = 1.5·2 + 0.2·3 = 3.6° nose-down
    expected = paper.update(2.0, 0.5, at(0.0, 0.0)) + 3.6
    paper.integral -= 0.02  # the paper's loop integrated; the protected one must not
    assert loop.update(2.0, 0.5, at(9.0, -38.0)) == pytest.approx(expected, abs=1e-12)
    assert loop.integral == pytest.approx(0.02)  # held while the protection acts


def test_the_protection_lowers_the_alpha_a_drop_reaches(simulator, default_gains):
    """The +20 % case reaches its α maximum inside the pull-up (the nominal one at the hand-off
    from stage 2, where no pitch law acts yet): a nose-down increment past 4° lowers it."""
    plus = DropSetup(factor=0.2, stop_when_decided=False)
    free = simulator.run(protected(default_gains), plus)
    capped = simulator.run(protected(default_gains, alpha_on=4.0, k_alpha=2.0), plus)
    assert free.metrics.t_alpha_max_s > free.metrics.stage_times_s[3] + 1.0
    assert capped.metrics.alpha_max_deg < free.metrics.alpha_max_deg - 0.1
