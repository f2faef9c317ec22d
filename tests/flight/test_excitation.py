"""The 3-2-1-1 elevator input (harness/flight/excitation.py): its shape by hand, and in a flown
drop's recorded elevator command on top of what flies it."""

from __future__ import annotations

import numpy as np
import pytest

from harness.config.study import ExcitationConfig, load_study
from harness.flight.controller import Sensed
from harness.flight.excitation import Excited, excitation_deg, excitation_end_s
from harness.flight.laws import load_gains
from harness.flight.simulation import DropSetup, DropSimulator

STUDY = load_study()
INPUT = ExcitationConfig(amplitude_deg=1.5, pulse_s=0.2, start_s=1.0)


def test_the_3211_is_pulses_of_3_2_1_1_widths_with_alternating_signs() -> None:
    """Δt 0.2 s from 1 s: +1.5° over [1.0, 1.6), −1.5° over [1.6, 2.0), +1.5° over [2.0, 2.2),
    −1.5° over [2.2, 2.4), 0 before and after (sampled mid-step of a 1 ms grid)."""
    t = np.arange(0.0, 3.0, 0.001) + 0.0005
    u = np.array([excitation_deg(INPUT, x) for x in t])
    expected = np.select(
        [t < 1.0, t < 1.6, t < 2.0, t < 2.2, t < 2.4], [0.0, 1.5, -1.5, 1.5, -1.5], 0.0
    )
    assert u == pytest.approx(expected)
    assert excitation_end_s(INPUT) == pytest.approx(2.4)


class Fixed:
    """A command source of fixed commands (elevator −0.6°, aileron 0.1°, throttle 0.3)."""

    machine = None
    theta_cmd_deg = 2.0
    signals, reader = (), "fixed"
    stage, stage_times = 4, {4: 0.5}

    def update(self, s: Sensed) -> tuple[float, float, float]:
        return -0.6, 0.1, 0.3


def test_the_wrapper_adds_the_input_to_the_elevator_alone_within_the_limit() -> None:
    excited = Excited(Fixed(), INPUT, limit_deg=0.8)
    sensed = [Sensed(t, 0.005, 0.0, 0.0, 0.0, 0.0, 0.0, 30.0) for t in (0.5, 1.1, 1.7, 2.1)]
    assert [excited.update(s) for s in sensed] == [
        (-0.6, 0.1, 0.3),
        pytest.approx((0.8, 0.1, 0.3)),  # −0.6 + 1.5 = 0.9, clipped to the 0.8° limit
        pytest.approx((-0.8, 0.1, 0.3)),  # −2.1 clipped
        pytest.approx((0.8, 0.1, 0.3)),
    ]
    assert (excited.theta_cmd_deg, excited.stage, excited.stage_times) == (2.0, 4, {4: 0.5})


def test_a_drop_flown_with_the_input_records_it_in_its_elevator_command() -> None:
    """The controller's drop with and without the study's input: the recorded elevator
    commands agree bit for bit before the start; on the first step at the start the excited
    one is the amplitude higher (the controller has not seen the motion yet); after it the
    controller reacts to the motion, but at each pulse edge the difference jumps by the
    input's own step (−2A, +2A, −2A, then +A back to 0, within 5 % of A: the controller moves
    its command little in one 5 ms step), and over each pulse it keeps the pulse's sign: the
    3-2-1-1, as a log carries it."""
    excitation = STUDY.calibration.excitation
    a, w, t0 = excitation.amplitude_deg, excitation.pulse_s, excitation.start_s
    sim, gains = DropSimulator(STUDY), load_gains()
    plain = sim.run(gains, DropSetup(), record=True).timeseries
    excited = sim.run(gains, DropSetup(excitation=excitation), record=True).timeseries
    n = min(len(plain), len(excited))  # each ends on its own once climbing in cruise
    t = plain["t_s"].to_numpy()[:n]
    assert t[-1] > excitation_end_s(excitation)
    diff = excited["elevator_cmd_deg"].to_numpy()[:n] - plain["elevator_cmd_deg"].to_numpy()[:n]
    first = int(np.searchsorted(t, t0 - 1e-9))
    assert np.all(diff[:first] == 0.0)
    assert diff[first] == pytest.approx(a, abs=1e-12)
    for edge_s, step in ((t0 + 3 * w, -2 * a), (t0 + 5 * w, 2 * a), (t0 + 6 * w, -2 * a),
                         (t0 + 7 * w, a)):  # fmt: skip
        k = int(np.searchsorted(t, edge_s - 1e-9))
        assert diff[k] - diff[k - 1] == pytest.approx(step, abs=0.05 * abs(a)), edge_s
    inside = (t >= t0) & (t < excitation_end_s(excitation))
    expected = np.array([excitation_deg(excitation, x) for x in t[inside]])
    assert np.all(np.sign(diff[inside]) == np.sign(expected))
