"""`aircraft info`: what it measures on the JSBSim model agrees with the generator's own figures
(data/aero/geometry.json) and the committed coefficient tables (data/aero/*.csv)."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

import harness.model.aircraft_info as aircraft_info_module
from harness.cli import app
from harness.common.paths import aircraft_dir, data_dir
from harness.model.aircraft_info import InfoError, TrimSpeeds, aircraft_info, trim_speeds

GEOMETRY = json.loads((data_dir() / "aero" / "geometry.json").read_text(encoding="utf-8"))
SPEEDS = (22.0, 28.0, 40.0)  # below the stall speed, the cruise speed, beyond the propeller


@pytest.fixture(scope="module")
def info(study):
    return aircraft_info(
        aircraft_dir(), study.simulation.dt_s, study.servo.elevon_limit_deg, SPEEDS
    )


def csv_rows(name: str) -> pd.DataFrame:
    return pd.read_csv(data_dir() / "aero" / f"{name}.csv")


def test_mass_properties_are_the_mass_buildup(info):
    j = info.mass.inertia_kg_m2
    assert info.mass.mass_kg == pytest.approx(GEOMETRY["mass_kg"], rel=1e-6)
    assert info.mass.cg_m[0] == pytest.approx(GEOMETRY["x_cg_m"], abs=1e-6)
    assert info.mass.cg_m[2] == pytest.approx(GEOMETRY["z_cg_m"], abs=1e-6)
    for k, axis in enumerate(("Ixx", "Iyy", "Izz")):
        assert j[k][k] == pytest.approx(GEOMETRY[f"{axis}_kg_m2"], rel=1e-5)
    assert j[0][2] == pytest.approx(-GEOMETRY["Ixz_kg_m2"], abs=1e-9)


def test_reference_geometry_is_the_generators(info):
    assert info.geometry.wing_area_m2 == pytest.approx(GEOMETRY["S_ref_m2"], rel=1e-6)
    assert info.geometry.span_m == pytest.approx(GEOMETRY["b_ref_m"], rel=1e-6)
    assert info.geometry.chord_m == pytest.approx(GEOMETRY["c_ref_m"], rel=1e-6)


def test_static_coefficients_are_the_tables_at_zero_elevon(info):
    static = csv_rows("static").set_index("alpha_deg")
    sweep = info.sweep.set_index("alpha_deg")
    for alpha in (-90.0, -10.0, 0.0, 5.0, 10.0, 150.0):
        for col in ("CL", "CD", "Cm"):
            assert sweep.loc[alpha, col] == pytest.approx(static.loc[alpha, f"{col}_1"], abs=1e-6)


def test_control_derivatives_are_the_elevon_tables(info):
    """The ±2° central differences interpolate the tables' 0 and ±5° columns linearly."""
    left, right = csv_rows("elevon_left"), csv_rows("elevon_right")

    def at(frame, delta, col):
        return frame[(frame["alpha_deg"] == 0) & (frame["delta_deg"] == delta)][col].item()

    row = info.sweep.set_index("alpha_deg").loc[0.0]
    cm_de = sum((at(f, 5, "dCm_1") - at(f, -5, "dCm_1")) / 10.0 for f in (left, right))
    cl_da = (at(left, 5, "dCl_1") - at(left, -5, "dCl_1")) / 10.0
    cl_da -= (at(right, 5, "dCl_1") - at(right, -5, "dCl_1")) / 10.0
    assert row["Cm_de_per_deg"] == pytest.approx(cm_de, rel=1e-3)
    assert row["Cl_da_per_deg"] == pytest.approx(cl_da, rel=1e-3)
    assert row["Cm_de_per_deg"] < 0 < row["Cl_da_per_deg"]  # TED pitches down, + rolls right


def test_stall_speed_and_static_margin_are_the_generators(info):
    assert info.stall_speed_mps == pytest.approx(GEOMETRY["stall_speed_m_s"], rel=0.01)
    assert info.cl_max_trimmed == pytest.approx(GEOMETRY["CL_max"], rel=0.02)
    assert info.static_margin_mac == pytest.approx(GEOMETRY["static_margin_mac"], abs=0.005)
    assert info.neutral_point_x_m == pytest.approx(GEOMETRY["x_np_m"], abs=5e-4)
    assert 22.0 - 1.5 <= info.stall_speed_mps <= 22.0 + 1.5  # docs/design.md §3.1
    assert 0.05 <= info.static_margin_mac <= 0.20


def test_trim_table_marks_speeds_without_trim(info):
    rows = {r.tas_mps: r for r in info.trim}
    assert rows[22.0].note == "no trim" and math.isnan(rows[22.0].alpha_deg)  # below the stall
    assert rows[40.0].note == "no trim"  # the propeller cannot hold level flight this fast
    cruise = rows[28.0]
    assert cruise.note == "" and abs(cruise.elevator_deg) < 10.0 and 0.0 < cruise.throttle < 1.0
    # 1 g at 28 m/s: CL = m g / (q S) lies on the CL(α) curve at the trim α (elevon small).
    static = csv_rows("static")
    linear = static[(static["alpha_deg"] >= -5) & (static["alpha_deg"] <= 10)]
    cl = info.mass.mass_kg * 9.80665 / (0.5 * 1.225 * 28.0**2 * GEOMETRY["S_ref_m2"])
    alpha_for_cl = float(np.interp(cl, linear["CL_1"], linear["alpha_deg"]))
    assert cruise.alpha_deg == pytest.approx(alpha_for_cl, abs=1.0)


def test_damping_derivatives_are_the_tables(info):
    damping = csv_rows("damping").set_index("alpha_deg")
    mine = info.damping.set_index("alpha_deg")
    for name in ("Cm_q", "Cl_p", "Cn_r", "CL_q"):
        assert mine.loc[0.0, name] == pytest.approx(damping.loc[0, f"{name}_per_hat"], rel=1e-6)


def test_trim_speeds():
    assert trim_speeds(22, 45, 1) == tuple(float(v) for v in range(22, 46))
    assert trim_speeds(30, 30, 5) == (30.0,)
    with pytest.raises(InfoError):
        trim_speeds(30, 20, 1)


def test_cli_info_prints_the_tables_and_writes_the_figure(tmp_path):
    args = ["aircraft", "info", "--out", str(tmp_path), "--v-min", "27", "--v-max", "28"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "static margin" in result.output and "stall speed" in result.output
    assert (tmp_path / "aero.png").stat().st_size > 20_000


def test_default_trim_speeds_run_from_the_stall_speed_to_twice_it():
    # by hand, for a 22.32 m/s stall: floor 22, ceil 44.64 = 45
    assert TrimSpeeds().at_stall(22.32) == tuple(float(v) for v in range(22, 46))
    assert TrimSpeeds(v_min_mps=30.0).at_stall(22.32) == tuple(float(v) for v in range(30, 46))
    assert TrimSpeeds(v_max_mps=25.0, step_mps=2.0).at_stall(18.7) == (18.0, 20.0, 22.0, 24.0)
    for bad in ({"v_min_mps": -1.0}, {"v_max_mps": math.inf}, {"step_mps": 0.0},
                {"v_min_mps": 30.0, "v_max_mps": 20.0}):  # fmt: skip
        with pytest.raises(InfoError, match="trim speeds need"):
            TrimSpeeds(**bad)  # refused as given, before any measurement
    with pytest.raises(InfoError, match="above the default v_max, 45 m/s"):
        TrimSpeeds(v_min_mps=50.0).at_stall(22.32)
    with pytest.raises(InfoError, match="below the default v_min, 22 m/s"):
        TrimSpeeds(v_max_mps=10.0).at_stall(22.32)


@pytest.mark.parametrize("cl", [math.nan, -0.2, 0.0])
def test_a_model_without_trimmed_lift_is_refused_in_one_sentence(monkeypatch, cl):
    """No trim inside the elevon travel (NaN) or no positive lift at any α: no stall speed, a
    user's model mistake (the square root and argmax of the formula would raise)."""
    monkeypatch.setattr(aircraft_info_module, "trimmed_cl", lambda *_: cl)
    with pytest.raises(InfoError, match="positive lift at no α from 0° to 20°"):
        aircraft_info_module.stall(None, 5.65, 30.0)


def test_each_panel_of_aero_png_has_its_own_title(info):
    from harness.model.aircraft_info import aero_figure

    titles = [ax.get_title() for ax in aero_figure(info).axes]
    assert len(titles) == 6 and len(set(titles)) == 6, titles
