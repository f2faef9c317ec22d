"""A system-identification input added to a command source's elevator: the 3-2-1-1.

A drop flown by the controller alone moves the elevator only as slowly as the pull-up needs:
quasi-static, where the pitching moment balances (Cm_α·α + Cm_δe·δe ≈ 0) and a log tells only
the ratio of the static stability to the elevons' power. An input near the short period's
frequency separates them (Klein & Morelli, *Aircraft System Identification*, 2006, ch. 9,
input design): the 3-2-1-1 is pulses of 3, 2, 1 and 1 base widths Δt with alternating signs,
its energy above half its peak from 0.28/Δt to 2.6/Δt rad/s (a decade, by its Fourier
transform). `Excited` adds it to the elevator command of any command source
(harness/flight/simulation.py `CommandSource`), so that the logged command (the recorded
`elevator_cmd_deg`) carries it and a log's replay flies it exactly.
The controller is not told: it reacts to the motion the input makes, as on a real flight.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from harness.config.study import ExcitationConfig
from harness.flight.controller import WrappedSource

if TYPE_CHECKING:
    from harness.flight.controller import Sensed
    from harness.flight.simulation import CommandSource

#: The 3-2-1-1's pulses: (width in base widths, sign of the first pulse's amplitude).
PULSES = ((3, 1.0), (2, -1.0), (1, 1.0), (1, -1.0))


def excitation_deg(excitation: ExcitationConfig, t_s: float) -> float:
    """The 3-2-1-1's elevator increment (deg) at `t_s` s since the release: the amplitude with
    each pulse's sign from `start_s` for 7 base widths, 0 before and after."""
    k = (t_s - excitation.start_s) / excitation.pulse_s  # elapsed base widths
    if k < 0.0:
        return 0.0
    for width, sign in PULSES:
        if k < width:
            return sign * excitation.amplitude_deg
        k -= width
    return 0.0


def excitation_end_s(excitation: ExcitationConfig) -> float:
    """When the 3-2-1-1 ends (s since the release)."""
    return excitation.start_s + sum(w for w, _ in PULSES) * excitation.pulse_s


class Excited(WrappedSource):
    """A command source whose elevator command carries an excitation, clipped to the elevon
    limit `limit_deg` (deg); its stages, pitch command and signals are the wrapped source's. A
    step the source hands to an agent (None, harness/gym/) passes unchanged."""

    def __init__(
        self, source: CommandSource, excitation: ExcitationConfig, limit_deg: float
    ) -> None:
        super().__init__(source)
        self.excitation, self.limit_deg = excitation, limit_deg

    def update(self, sensed: Sensed) -> tuple[float, float, float]:
        commands = self.source.update(sensed)
        if commands is None:  # an agent's step
            return commands
        elevator, aileron, throttle = commands
        lim = self.limit_deg
        elevator += excitation_deg(self.excitation, sensed.t_s)
        elevator = math.copysign(min(abs(elevator), lim), elevator)
        return elevator, aileron, throttle
