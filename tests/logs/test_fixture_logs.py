"""The real PX4 and ArduPilot sample logs in ../shared parse into sane canonical values."""

from __future__ import annotations

import numpy as np
import pytest

from harness.logs import REQUIRED, read_log


def _sane(log):
    d = log.data
    assert np.all(np.diff(d["t_s"]) > 0)
    assert np.allclose(np.diff(d["t_s"]), 1 / log.metadata.sample_rate_hz)
    assert d[list(REQUIRED)].notna().all().all()
    assert d["phi_deg"].abs().max() <= 180 and d["theta_deg"].abs().max() <= 90
    assert d["psi_deg"].between(0, 360, inclusive="left").all()
    return d


def test_px4_vtol_sample_log(fixture_log):
    log = read_log(fixture_log("px4_vtol_sample_log_small.ulg"))
    d = _sane(log)
    assert log.missing_channels == ()
    assert len(d) > 300 and d["t_s"].iloc[-1] == pytest.approx(6.48)
    g = np.linalg.norm(d[["ax_mps2", "ay_mps2", "az_mps2"]].to_numpy(), axis=1)
    assert np.median(g) == pytest.approx(9.8, abs=0.3)  # on the ground, at rest
    assert d["az_mps2"].median() < -9.0  # specific force, z down
    assert d["theta_deg"].abs().max() < 5 and d["phi_deg"].abs().max() < 5
    assert d["q_dps"].abs().max() < 5
    assert d["throttle_cmd"].dropna().between(0, 1).all()
    assert log.metadata.channel_sources["ias_mps"] == "airspeed_validated.indicated_airspeed_m_s"


def test_ardupilot_plane_test_log(fixture_log):
    log = read_log(fixture_log("ardupilot_plane_test.BIN"))
    d = _sane(log)
    assert log.missing_channels == ("ias_mps",)  # this log has no ARSP messages
    g = np.linalg.norm(d[["ax_mps2", "ay_mps2", "az_mps2"]].to_numpy(), axis=1)
    assert np.median(g) == pytest.approx(9.8, abs=0.3)
    assert d["az_mps2"].median() < -9.0
    assert d["alt_m"].median() == pytest.approx(584.4, abs=1.0)  # POS.Alt, AMSL
    assert d["psi_deg"].median() == pytest.approx(337.1, abs=0.5)
    assert d["theta_deg"].median() == pytest.approx(2.5, abs=0.5)
    assert np.hypot(d["vn_mps"], d["ve_mps"]).max() < 1.0
    assert log.metadata.channel_sources["elevator_cmd_deg"] == "AETR.Elev"
