"""PX4 ULog (.ulg) reader into the canonical schema, through pyulog (optional extra `logs`)."""

from __future__ import annotations

import contextlib
import io
import struct
from pathlib import Path

import numpy as np

from harness.common.extras import require_extra
from harness.logs import convert
from harness.logs.assemble import DEFAULT_RATE_HZ, Channel, assemble, channel, commands
from harness.logs.mapping import PX4_ACTUATOR_CONTROLS, PX4_TORQUE_SETPOINT, SurfaceMapping
from harness.logs.schema import FlightLog, LogError

MAGIC = b"ULog\x01\x12\x35"
HEADER_BYTES = 16

Topics = dict[str, dict[str, np.ndarray]]


def _load(path: Path) -> Topics:
    """Parse with pyulog; first instance of every topic, as {topic: {field: array}}."""
    require_extra("logs", "reading ULog files", ("pyulog",))
    from pyulog import ULog
    from pyulog.exceptions import ULogException

    if path.stat().st_size < HEADER_BYTES:
        raise LogError(f"the ULog file {path.name} is truncated: it is shorter than its header.")
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            ulog = ULog(str(path))
    except (ULogException, struct.error, ValueError, IndexError, KeyError) as exc:
        raise LogError(f"the ULog file {path.name} is corrupt ({exc}).") from exc
    if ulog.file_corruption:
        raise LogError(f"the ULog file {path.name} is corrupt (pyulog found damaged messages).")
    if not ulog.has_data_appended:
        _check_complete(path)
    topics: Topics = {}
    for d in sorted(ulog.data_list, key=lambda d: d.multi_id):
        topics.setdefault(d.name, d.data)
    return topics


def _check_complete(path: Path) -> None:
    """Walk the message headers; raise LogError if the last message runs past the end."""
    buf = path.read_bytes()
    off = HEADER_BYTES
    while off + 3 <= len(buf):
        (size,) = struct.unpack_from("<H", buf, off)
        off += 3 + size
    if off != len(buf):
        raise LogError(f"the ULog file {path.name} is truncated: its last message is incomplete.")


def _field(topics: Topics, source: str) -> tuple[np.ndarray, np.ndarray] | None:
    """Look up "topic.field" -> (t_s, values), or None when absent."""
    topic, _, name = source.partition(".")
    data = topics.get(topic)
    if data is None or name not in data:
        return None
    return data["timestamp"] * 1e-6, data[name].astype(float)


def _first(topics: Topics, sources: list[str]) -> tuple[str, np.ndarray, np.ndarray] | None:
    """The first available "topic.field" among sources, as (source, t_s, values)."""
    for src in sources:
        found = _field(topics, src)
        if found is not None:
            return (src, *found)
    return None


def _attitude(topics: Topics) -> dict[str, Channel]:
    att = topics.get("vehicle_attitude")
    if att is None or "q[0]" not in att:
        raise LogError("the ULog file has no 'vehicle_attitude' quaternion, which is required.")
    t = att["timestamp"] * 1e-6
    q = np.column_stack([att[f"q[{i}]"] for i in range(4)])
    phi, theta, psi = convert.quat_to_euler_deg(q)
    src = "vehicle_attitude.q"
    return {
        "phi_deg": channel(t, phi, src),
        "theta_deg": channel(t, theta, src),
        "psi_deg": channel(t, psi, src),
    }


def _vector(
    topics: Topics,
    names: tuple[str, str, str],
    candidates: list[tuple[str, tuple[str, str, str]]],
    scale: float = 1.0,
) -> dict[str, Channel]:
    """Three components (times scale) from the first (topic, fields) candidate that is logged."""
    for topic, fields in candidates:
        srcs = [f"{topic}.{f}" for f in fields]
        found = [_field(topics, s) for s in srcs]
        if all(f is not None for f in found):
            t = _sample_times(topics, topic, found[0][0])
            parts = zip(names, found, srcs, strict=True)
            return {n: channel(t, f[1] * scale, s) for n, f, s in parts}
    return {}


def _xyz(pattern: str, keys: str = "012") -> tuple[str, str, str]:
    """Field names for three components, e.g. _xyz("xyz[{}]") -> ("xyz[0]", "xyz[1]", "xyz[2]")."""
    a, b, c = (pattern.format(k) for k in keys)
    return a, b, c


def _sample_times(topics: Topics, topic: str, t: np.ndarray) -> np.ndarray:
    """sensor_combined stores the accelerometer time as an offset from its timestamp."""
    rel = topics[topic].get("accelerometer_timestamp_relative")
    if topic == "sensor_combined" and rel is not None:
        return t + rel.astype(float) * 1e-6
    return t


def _altitude(topics: Topics) -> dict[str, Channel]:
    found = _first(topics, ["vehicle_global_position.alt"])
    if found is None:
        lp = topics.get("vehicle_local_position")
        if lp is not None and "ref_alt" in lp:
            found = (
                "vehicle_local_position.ref_alt-z",
                lp["timestamp"] * 1e-6,
                lp["ref_alt"].astype(float) - lp["z"].astype(float),
            )
    found = found or _first(topics, ["vehicle_air_data.baro_alt_meter"])
    if found is None:
        raise LogError(
            "the ULog file has no altitude (vehicle_global_position, "
            "vehicle_local_position or vehicle_air_data), which is required."
        )
    src, t, alt = found
    return {"alt_m": channel(t, alt, src)}


def _airspeed(topics: Topics) -> dict[str, Channel]:
    found = _first(
        topics,
        [
            "airspeed_validated.indicated_airspeed_m_s",  # PX4 <= 1.14
            "airspeed_validated.calibrated_airspeed_m_s",  # PX4 >= 1.15 dropped indicated
            "airspeed.indicated_airspeed_m_s",
        ],
    )
    return {} if found is None else {"ias_mps": channel(found[1], found[2], found[0])}


def default_mapping(topics: Topics) -> SurfaceMapping:
    """actuator_controls_0 when logged (PX4 <= 1.13), else torque/thrust setpoints."""
    return PX4_ACTUATOR_CONTROLS if "actuator_controls_0" in topics else PX4_TORQUE_SETPOINT


def read_ulog(
    path: str | Path, mapping: SurfaceMapping | None = None, rate_hz: float = DEFAULT_RATE_HZ
) -> FlightLog:
    """Read a PX4 ULog into a canonical FlightLog sampled at rate_hz (Hz)."""
    path = Path(path)
    topics = _load(path)
    mapping = mapping or default_mapping(topics)
    channels = {
        **_attitude(topics),
        **_altitude(topics),
        **_airspeed(topics),
        **_vector(
            topics,
            ("p_dps", "q_dps", "r_dps"),
            [
                ("vehicle_angular_velocity", _xyz("xyz[{}]")),
                ("sensor_combined", _xyz("gyro_rad[{}]")),
            ],
            scale=float(np.rad2deg(1.0)),
        ),
        **_vector(
            topics,
            ("ax_mps2", "ay_mps2", "az_mps2"),
            [
                ("sensor_combined", _xyz("accelerometer_m_s2[{}]")),
                ("vehicle_acceleration", _xyz("xyz[{}]")),
            ],
        ),
        **_vector(
            topics,
            ("vn_mps", "ve_mps", "vd_mps"),
            [
                ("vehicle_local_position", _xyz("v{}", "xyz")),
                ("vehicle_gps_position", _xyz("vel_{}_m_s", "ned")),
                ("sensor_gps", _xyz("vel_{}_m_s", "ned")),
            ],
        ),
        **commands(lambda src: _field(topics, src), mapping),
    }
    return assemble(
        channels, source_file=path.name, source_format="ulog", mapping=mapping, rate_hz=rate_hz
    )
