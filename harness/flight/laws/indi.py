"""Incremental nonlinear dynamic inversion (INDI) of the pitch rate, under an outer θ loop
(docs/laws.md).

Outer loop (θ → q_cmd, deg/s), with the command's own rate as feed-forward:
    q_cmd = clip(Kθ · (θc − θ) + dθc/dt, ±q_max)
Inner loop (INDI on q): the pitch acceleration wanted, then the elevator *increment* that
produces it from the present state, through the control effectiveness G (deg/s² per deg):
    ν = Kq · (q_cmd − q)
    δe = clip(δe_f + (ν − q̇_f) / G)
with q̇_f the sensed q differentiated through 1/(τs + 1) and δe_f the elevator position
through the same filter, so both describe the same instant (the signal table's `qdot_dps2` and
`elevator_lag_deg`, harness/model/signals.py). Everything the airframe does besides the
elevator (the moments of α, q, thrust, gusts; its errors under the ±20 % cases) is in the
measured q̇_f: the law needs only G, not a model of the rest.

G comes from the aircraft's own tables, not from a gene: G = q̄ · g(α), with g(α) = ∂q̇/∂δe per
Pa measured on the loaded aircraft through the adapter (`JSBSimAircraft.pitch_effectiveness`,
a frozen-state central difference at each α of a 1° grid over ±30°, at the study's
`[laws.indi]` reference airspeed, altitude and throttle) and q̄ the sensed dynamic pressure.
Why: q̄ changes about fivefold over a pull-up (20 to 45 m/s) and g with α past the stall,
which one gene cannot follow; the tables give both for free, and what the tables get wrong
(the perturbed aerodynamics, mass and inertia) INDI tolerates by design, as it measures q̇
instead of predicting it. Near the stall the tables' g crosses zero; it is floored at
`min_effectiveness` times its largest magnitude, and q̄ at `qbar_min_pa`, so G never vanishes.
Three genes: Kθ (1/s), q_max (deg/s: how fast the outer loop may ask the nose to come up, the
α the pull-up costs) and Kq (1/s). It reads α, q̄, q̇_f and δe_f.
"""

from __future__ import annotations

import bisect
import functools
from dataclasses import dataclass
from pathlib import Path

from harness.config.gains import PitchGains
from harness.config.study import Study, gene_bounds, table_field
from harness.flight.controller import Sensed
from harness.flight.laws.base import ControlLaw, gene_property, law_property
from harness.model.fcs_xml import clip, fcs_function, num, prop, sensor
from harness.model.jsbsim_adapter import JSBSimAircraft

ALPHA_GRID_DEG = tuple(float(a) for a in range(-30, 31))  # the effectiveness table's α, deg


@dataclass(frozen=True)
class Section:
    """[laws.indi]: the genes' [min, max] (the outer loop's gain and rate limit, the inner
    loop's gain), the floors of G, and where the effectiveness table is measured."""

    k_theta: tuple[float, ...] = gene_bounds("1/s", 0.0, 100.0)
    k_q: tuple[float, ...] = gene_bounds("1/s", 0.0, 1000.0)
    q_max: tuple[float, ...] = gene_bounds("deg/s", 0.0, 1000.0)
    qbar_min_pa: float = table_field(1.0, 5000.0)
    min_effectiveness: float = table_field(0.0, 1.0, open_lo=True)
    table_tas_mps: float = table_field(5.0, 100.0)
    table_altitude_m: float = table_field(0.0, 20000.0)
    table_throttle: float = table_field(0.0, 1.0)


@functools.lru_cache(maxsize=8)
def effectiveness_table(
    aircraft: Path, dt_s: float, tas_mps: float, altitude_m: float, throttle: float, floor: float
) -> tuple[float, ...]:
    """g(α) at ALPHA_GRID_DEG ((deg/s²) per deg per Pa) of the aircraft (its folder), each at most
    `floor` times the most negative (nose-down effectiveness never weaker than that)."""
    ac = JSBSimAircraft(aircraft, dt_s)
    raw = [ac.pitch_effectiveness(a, tas_mps, altitude_m, throttle) for a in ALPHA_GRID_DEG]
    limit = floor * min(raw)
    return tuple(g if g < limit else limit for g in raw)


def lookup(table: tuple[float, ...], alpha_deg: float) -> float:
    """Linear interpolation in α, held at the ends (as a JSBSim <table>)."""
    grid = ALPHA_GRID_DEG
    if alpha_deg <= grid[0]:
        return table[0]
    if alpha_deg >= grid[-1]:
        return table[-1]
    i = bisect.bisect_right(grid, alpha_deg)
    factor = (alpha_deg - grid[i - 1]) / (grid[i] - grid[i - 1])
    return factor * (table[i] - table[i - 1]) + table[i - 1]


class Indi:
    """The pitch loop (`Sensed.extra` = (α deg, q̄ Pa, q̇_f deg/s², δe_f deg))."""

    def __init__(
        self, gains: PitchGains, section: Section, table: tuple[float, ...], limit_deg: float
    ) -> None:
        self.k_theta, self.k_q, self.q_max = gains["k_theta"], gains["k_q"], gains["q_max"]
        self.qbar_min = section.qbar_min_pa
        self.table, self.limit = table, limit_deg

    def update(self, error_deg: float, error_rate_dps: float, s: Sensed) -> float:
        alpha, qbar, qdot, elevator_f = s.extra
        q = s.q_dps
        q_cmd = self.k_theta * error_deg + (error_rate_dps + q)  # dθc/dt = de/dt + q
        qm = self.q_max
        q_cmd = qm if q_cmd > qm else (-qm if q_cmd < -qm else q_cmd)
        nu = self.k_q * (q_cmd - q)
        g = lookup(self.table, alpha) * (qbar if qbar > self.qbar_min else self.qbar_min)
        elevator = elevator_f + (nu - qdot) / g
        lim = self.limit
        return lim if elevator > lim else (-lim if elevator < -lim else elevator)


class IndiLaw(ControlLaw):
    name = "indi"
    title = "incremental NDI of the pitch rate"
    Section = Section
    signals = ("alpha_deg", "qbar_pa", "qdot_dps2", "elevator_lag_deg")

    def table(self, study: Study) -> tuple[float, ...]:
        """The study aircraft's effectiveness table g(α) (measured once per process)."""
        s = self.section(study)
        return effectiveness_table(
            study.aircraft.folder,
            study.simulation.dt_s,
            s.table_tas_mps,
            s.table_altitude_m,
            s.table_throttle,
            s.min_effectiveness,
        )

    def pitch_loop(self, gains: PitchGains, study: Study) -> Indi:
        section = self.section(study)
        return Indi(gains, section, self.table(study), study.servo.elevon_limit_deg)

    def fcs_body(self, study: Study) -> str:
        limit = study.servo.elevon_limit_deg
        k_theta, k_q, q_max = (prop(gene_property(g)) for g in ("k_theta", "k_q", "q_max"))
        qbar_min = prop(law_property("qbar_min_pa"))
        q = prop(sensor("q_dps"))
        rows = "\n".join(
            f"            {num(a)} {num(g)}" for a, g in zip(ALPHA_GRID_DEG, self.table(study))
        )
        table = (
            '<table>\n          <independentVar lookup="row">'
            f"{sensor('alpha_deg')}</independentVar>\n          <tableData>\n{rows}\n"
            "          </tableData>\n        </table>"
        )
        return (
            fcs_function(
                "pullup/indi/q-cmd-dps",
                f"<max> <product> <value>-1</value> {q_max} </product> <min> {q_max}"
                f" <sum> <product> {k_theta} <difference> <property>pullup/cmd/theta-deg"
                f"</property> {prop(sensor('theta_deg'))} </difference> </product>"
                " <property>pullup/cmd/theta-rate-dps</property> </sum> </min> </max>",
                "outer loop q_cmd = K_theta (theta_c - theta) + d(theta_c)/dt within"
                " +-q_max, deg/s",
            )
            + fcs_function(
                "pullup/indi/nu-dps2",
                f"<product> {k_q} <difference> <property>pullup/indi/q-cmd-dps</property>"
                f" {q} </difference> </product>",
                "pitch acceleration wanted nu = K_q (q_cmd - q), deg/s2",
            )
            + fcs_function(
                "pullup/indi/g-per-pa",
                table,
                "control effectiveness per Pa g(alpha) of the aircraft's tables, (deg/s2)/deg/Pa",
            )
            + fcs_function(
                "pullup/indi/g",
                f"<product> <property>pullup/indi/g-per-pa</property> <max>"
                f" {prop(sensor('qbar_pa'))} {qbar_min} </max> </product>",
                "control effectiveness G = g(alpha) max(qbar, qbar_min), (deg/s2)/deg",
            )
            + fcs_function(
                "pullup/pid/elevator-deg",
                f"<sum> {prop(sensor('elevator_lag_deg'))} <quotient> <difference>"
                f" <property>pullup/indi/nu-dps2</property> {prop(sensor('qdot_dps2'))}"
                " </difference> <property>pullup/indi/g</property> </quotient> </sum>",
                "INDI: filtered elevator + (nu - filtered q-dot) / G, clipped, deg",
                clip(num(-limit), num(limit)),
            )
        )


LAW = IndiLaw()
