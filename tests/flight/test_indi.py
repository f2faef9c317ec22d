"""Incremental NDI (harness/flight/laws/indi.py): the control effectiveness G = q̄·g(α) of the
aircraft's tables predicts the pitch acceleration an elevator change makes at another airspeed,
and the law's command is the increment its formula says."""

from __future__ import annotations

import pytest

from harness.config.gains import PitchGains
from harness.flight.controller import Sensed
from harness.flight.laws import LAWS
from harness.flight.laws.indi import ALPHA_GRID_DEG, lookup
from harness.model.jsbsim_adapter import JSBSimAircraft

LAW = LAWS["indi"]
GAINS = PitchGains.of("indi", {"k_theta": 2.0, "k_q": 6.0, "q_max": 20.0})


def test_it_reads_the_filtered_signals_and_has_three_genes():
    assert LAW.signals == ("alpha_deg", "qbar_pa", "qdot_dps2", "elevator_lag_deg")
    assert LAW.genes == ("k_theta", "k_q", "q_max")


def test_the_effectiveness_scales_with_dynamic_pressure_as_measured(study):
    """The table is measured at 35 m/s; at 25 m/s and α 3.5° (between grid points) a frozen
    elevator step of ±3° changes q̇ by G·Δδ with G = q̄(25 m/s)·g(3.5°), within 3 %."""
    table = LAW.table(study)
    ac = JSBSimAircraft(study.aircraft.folder, study.simulation.dt_s)
    up, down = (ac.frozen_flight(25.0, 3.5, d, 0.8, 300.0) for d in (3.0, -3.0))
    measured = (up.qdot_dps2 - down.qdot_dps2) / 6.0
    predicted = lookup(table, 3.5) * up.qbar_pa
    assert measured < -20.0  # nose-down elevator pitches nose-down, strongly
    assert predicted == pytest.approx(measured, rel=0.03)


def test_the_table_is_floored_and_held_at_its_ends(study):
    table, section = LAW.table(study), LAW.section(study)
    floor = section.min_effectiveness * min(table)
    assert len(table) == len(ALPHA_GRID_DEG) and all(g <= floor for g in table)
    assert lookup(table, -90.0) == table[0] and lookup(table, 90.0) == table[-1]
    assert lookup(table, 0.5) == pytest.approx(0.5 * (table[30] + table[31]))


def test_the_command_is_the_increment_of_the_formula(study):
    loop = LAW.pitch_loop(GAINS, study)
    table = LAW.table(study)
    alpha, qbar, qdot, elevator_f, q = 2.0, 600.0, 15.0, -3.0, 5.0
    s = Sensed(0.0, 0.005, 0.0, -40.0, 0.0, q, 0.0, 30.0, (alpha, qbar, qdot, elevator_f))
    # e = 4°, dθc/dt = 12 °/s: q_cmd = 2·4 + 12 = 20 (at its limit 20), ν = 6 (20 − 5) = 90
    g = lookup(table, alpha) * qbar
    expected = elevator_f + (90.0 - qdot) / g
    assert loop.update(4.0, 12.0 - q, s) == pytest.approx(expected, rel=1e-12)
    assert expected < elevator_f  # more nose-up pitch acceleration wanted: more nose-up elevon
    # a q_cmd past the limit is held at it; a low q̄ at its floor
    fast = loop.update(40.0, 12.0 - q, s._replace(extra=(alpha, 10.0, qdot, elevator_f)))
    g_floor = lookup(table, alpha) * LAW.section(study).qbar_min_pa
    assert fast == pytest.approx(max(-30.0, elevator_f + (90.0 - qdot) / g_floor), rel=1e-12)
