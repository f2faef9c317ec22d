"""ULog and DataFlash files written by tests/logs/writers.py, read end to end; error cases."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from harness.logs import LogError, SurfaceChannel, SurfaceMapping, detect_format, read_log
from tests.logs.writers import NEW_ULOG_TOPICS, ULOG_TOPICS, write_dataflash, write_ulog

DF_FULL = ("ATT", "IMU", "ARSP", "BARO", "XKF1", "AETR")
TOL = {
    "phi_deg": 0.01,
    "theta_deg": 0.01,
    "elevator_cmd_deg": 0.05,
    "aileron_cmd_deg": 0.05,
    "throttle_cmd": 1e-3,
}


def _assert_matches(log, drop, skip=()):
    assert log.data["t_s"].iloc[0] == 0.0
    assert np.all(np.diff(log.data["t_s"]) == pytest.approx(0.02))
    for col in drop.columns:
        if col in skip:
            continue
        got, want = log.data[col].to_numpy(), drop[col].to_numpy()[: len(log.data)]
        if col == "psi_deg":
            got, want = np.mod(got - want + 180, 360) - 180, 0 * want
        np.testing.assert_allclose(got, want, atol=TOL.get(col, 1e-3), err_msg=col)


@pytest.mark.parametrize(
    ("topics", "new_airspeed"), [(ULOG_TOPICS, False), (NEW_ULOG_TOPICS, True)]
)
def test_ulog_end_to_end_both_generations(tmp_path, drop, topics, new_airspeed):
    path = write_ulog(drop, tmp_path / "drop.ulg", topics=topics, new_airspeed=new_airspeed)
    log = read_log(path)
    skip = ("vn_mps", "ve_mps", "vd_mps") if "vehicle_local_position" not in topics else ()
    _assert_matches(log, drop, skip)
    assert log.metadata.source_format == "ulog"
    assert log.data["theta_deg"].iloc[0] == pytest.approx(-75.0, abs=1e-3)
    assert log.data["az_mps2"].iloc[0] == pytest.approx(-9.81, abs=1e-4)  # specific force
    src = log.metadata.channel_sources
    assert src["ias_mps"].endswith(
        "calibrated_airspeed_m_s" if new_airspeed else "indicated_airspeed_m_s"
    )
    assert src["elevator_cmd_deg"].startswith(
        "vehicle_torque_setpoint" if new_airspeed else "actuator_controls_0"
    )


def test_ulog_altitude_fallback_and_gyro_fallback(tmp_path, drop):
    topics = ("vehicle_attitude", "sensor_combined", "vehicle_air_data")
    log = read_log(write_ulog(drop, tmp_path / "a.ulg", topics=topics))
    assert log.metadata.channel_sources["alt_m"] == "vehicle_air_data.baro_alt_meter"
    assert log.metadata.channel_sources["q_dps"] == "sensor_combined.gyro_rad[1]"
    np.testing.assert_allclose(log.data["q_dps"], drop["q_dps"], atol=1e-3)
    assert {"ias_mps", "elevator_cmd_deg", "vn_mps"} <= set(log.missing_channels)


def test_ulog_custom_surface_mapping_and_rate(tmp_path, drop):
    mapping = SurfaceMapping(
        elevator=SurfaceChannel("actuator_controls_0.control[1]", deflection_deg=(-10.0, 10.0))
    )
    log = read_log(write_ulog(drop, tmp_path / "a.ulg"), mapping=mapping, rate_hz=10.0)
    assert len(log.data) == 21
    np.testing.assert_allclose(
        log.data["elevator_cmd_deg"], -0.5 * drop["elevator_cmd_deg"][::5], atol=1e-4
    )
    assert log.data["throttle_cmd"].isna().all()
    assert log.metadata.surface_mapping["elevator"]["deflection_deg"] == (-10.0, 10.0)


def test_dataflash_end_to_end_aetr_and_ekf_velocity(tmp_path, drop):
    log = read_log(write_dataflash(drop, tmp_path / "drop.BIN", messages=DF_FULL))
    _assert_matches(log, drop)
    assert log.metadata.source_format == "dataflash"
    assert log.metadata.channel_sources["alt_m"] == "BARO.Alt"
    assert log.metadata.channel_sources["vn_mps"] == "XKF1.VN"


def test_dataflash_rcou_pwm_default_mapping(tmp_path, drop):
    log = read_log(write_dataflash(drop, tmp_path / "drop.bin"))
    _assert_matches(log, drop, skip=("vn_mps", "ve_mps", "vd_mps"))
    assert log.metadata.channel_sources["elevator_cmd_deg"] == "RCOU.C2"
    assert set(log.missing_channels) == {"vn_mps", "ve_mps", "vd_mps"}


def test_format_detected_by_magic_bytes_not_extension(tmp_path, drop):
    ulg = write_ulog(drop, tmp_path / "a.dat")
    df = write_dataflash(drop, tmp_path / "b.log")
    assert (detect_format(ulg), detect_format(df)) == ("ulog", "dataflash")
    assert read_log(df).metadata.source_format == "dataflash"


def _one_error(call) -> str:
    with pytest.raises(LogError) as info:
        call()
    msg = str(info.value)
    assert msg.rstrip("'").endswith((".", "]")) and msg.count(". ") == 0, msg  # one sentence
    return msg


def test_missing_file(tmp_path):
    assert "does not exist" in _one_error(lambda: read_log(tmp_path / "none.ulg"))


def test_unknown_format(tmp_path):
    (tmp_path / "notes.txt").write_text("hello")
    assert "format of notes.txt is unknown" in _one_error(lambda: read_log(tmp_path / "notes.txt"))
    assert "format 'mp4' is unknown" in _one_error(
        lambda: read_log(tmp_path / "notes.txt", format="mp4")
    )


@pytest.mark.parametrize("writer", ["ulog", "dataflash"])
def test_truncated_file(tmp_path, drop, writer):
    path = (
        write_ulog(drop, tmp_path / "a.ulg")
        if writer == "ulog"
        else write_dataflash(drop, tmp_path / "a.bin")
    )
    path.write_bytes(path.read_bytes()[:-7])
    assert "is truncated" in _one_error(lambda: read_log(path))
    path.write_bytes(path.read_bytes()[:2])
    assert "truncated" in _one_error(lambda: read_log(path))


@pytest.mark.parametrize("writer", ["ulog", "dataflash"])
def test_corrupt_file(tmp_path, drop, writer):
    path = (
        write_ulog(drop, tmp_path / "a.ulg")
        if writer == "ulog"
        else write_dataflash(drop, tmp_path / "a.bin")
    )
    data = bytearray(path.read_bytes())
    data[:4] = b"JUNK"
    path.write_bytes(bytes(data))
    assert "is corrupt" in _one_error(lambda: read_log(path))


def test_corrupt_dataflash_body(tmp_path, drop):
    path = write_dataflash(drop, tmp_path / "a.bin")
    data = bytearray(path.read_bytes())
    data[len(data) // 2 : len(data) // 2 + 600] = b"\x00" * 600
    path.write_bytes(bytes(data))
    assert "is corrupt" in _one_error(lambda: read_log(path))


def test_missing_required_channel_is_named(tmp_path, drop):
    ulg = write_ulog(drop, tmp_path / "a.ulg", topics=("sensor_combined", "vehicle_air_data"))
    assert "'vehicle_attitude'" in _one_error(lambda: read_log(ulg))
    ulg = write_ulog(drop, tmp_path / "b.ulg", topics=("vehicle_attitude",))
    assert "no altitude" in _one_error(lambda: read_log(ulg))
    bin_ = write_dataflash(drop, tmp_path / "c.bin", messages=("IMU", "BARO"))
    assert "no ATT messages" in _one_error(lambda: read_log(bin_))
    bin_ = write_dataflash(drop, tmp_path / "d.bin", messages=("ATT", "IMU"))
    assert "no altitude" in _one_error(lambda: read_log(bin_))


@pytest.mark.parametrize(
    ("module", "writer", "name"),
    [("pyulog", write_ulog, "a.ulg"), ("pymavlink", write_dataflash, "a.bin")],
)
def test_missing_optional_dependency(tmp_path, drop, monkeypatch, module, writer, name):
    path = writer(drop, tmp_path / name)
    for mod in [m for m in sys.modules if m == module or m.startswith(module + ".")]:
        monkeypatch.delitem(sys.modules, mod)
    monkeypatch.setitem(sys.modules, module, None)
    from harness.common.extras import MissingExtra

    with pytest.raises(MissingExtra) as raised:
        read_log(path)
    msg = str(raised.value)
    assert f"'logs' extra ({module} is not installed): pip install 'pullup-jsb[logs]'" in msg
