"""Test-only writers: a canonical DataFrame -> minimal PX4 ULog or ArduPilot DataFlash file.

Both follow the published binary formats (ULog: docs.px4.io "ULog File Format"; DataFlash:
self-describing FMT messages as read by pymavlink's DFReader) and write only what the
harness readers use. Surface commands are inverted with a symmetric +/-deflection_deg range.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pandas as pd

from harness.logs.convert import euler_deg_to_quat

ULOG_MAGIC = b"ULog\x01\x12\x35"
ULOG_TOPICS = (
    "vehicle_attitude",
    "vehicle_angular_velocity",
    "sensor_combined",
    "vehicle_local_position",
    "vehicle_air_data",
    "airspeed_validated",
    "actuator_controls_0",
)
NEW_ULOG_TOPICS = (
    "vehicle_attitude",
    "vehicle_angular_velocity",
    "vehicle_acceleration",
    "vehicle_global_position",
    "airspeed_validated",
    "vehicle_torque_setpoint",
    "vehicle_thrust_setpoint",
)
DF_MESSAGES = ("ATT", "IMU", "ARSP", "BARO", "RCOU")

_ULOG_TYPES = {"uint64_t": "Q", "int32_t": "i", "float": "f", "double": "d", "uint8_t": "B"}


def _col(df: pd.DataFrame, name: str) -> np.ndarray:
    """A canonical column as float (zeros where the frame lacks it or holds NaN)."""
    return np.nan_to_num(df[name].to_numpy(float)) if name in df else np.zeros(len(df))


def _ulog_fields(df: pd.DataFrame, deflection_deg: float, new_airspeed: bool) -> dict:
    """{topic: [(type, field, values)]} for every topic this writer knows."""
    rad = np.deg2rad
    q = euler_deg_to_quat(_col(df, "phi_deg"), _col(df, "theta_deg"), _col(df, "psi_deg"))
    gyro = [rad(_col(df, c)) for c in ("p_dps", "q_dps", "r_dps")]
    acc = [_col(df, c) for c in ("ax_mps2", "ay_mps2", "az_mps2")]
    vel = [_col(df, c) for c in ("vn_mps", "ve_mps", "vd_mps")]
    alt, ias = _col(df, "alt_m"), _col(df, "ias_mps")
    ref_alt = np.full(len(df), 100.0)
    controls = [
        _col(df, "aileron_cmd_deg") / deflection_deg,
        -_col(df, "elevator_cmd_deg") / deflection_deg,
        np.zeros(len(df)),
        _col(df, "throttle_cmd"),
    ]
    air_name = "calibrated_airspeed_m_s" if new_airspeed else "indicated_airspeed_m_s"
    zeros = np.zeros(len(df))
    return {
        "vehicle_attitude": [("float", f"q[{i}]", q[:, i]) for i in range(4)],
        "vehicle_angular_velocity": [("float", f"xyz[{i}]", g) for i, g in enumerate(gyro)],
        "sensor_combined": [("float", f"gyro_rad[{i}]", g) for i, g in enumerate(gyro)]
        + [("int32_t", "accelerometer_timestamp_relative", zeros)]
        + [("float", f"accelerometer_m_s2[{i}]", a) for i, a in enumerate(acc)],
        "vehicle_acceleration": [("float", f"xyz[{i}]", a) for i, a in enumerate(acc)],
        "vehicle_local_position": [("float", "z", ref_alt - alt)]
        + [("float", f"v{k}", v) for k, v in zip("xyz", vel, strict=True)]
        + [("float", "ref_alt", ref_alt)],
        "vehicle_global_position": [("double", "lat", zeros), ("float", "alt", alt)],
        "vehicle_air_data": [("float", "baro_alt_meter", alt)],
        "airspeed_validated": [("float", air_name, ias), ("float", "true_airspeed_m_s", ias)],
        "actuator_controls_0": [("float", f"control[{i}]", c) for i, c in enumerate(controls)],
        "vehicle_torque_setpoint": [
            ("float", f"xyz[{i}]", c) for i, c in enumerate((controls[0], controls[1], zeros))
        ],
        "vehicle_thrust_setpoint": [
            ("float", f"xyz[{i}]", c) for i, c in enumerate((controls[3], zeros, zeros))
        ],
    }


def _ulog_msg(kind: bytes, payload: bytes) -> bytes:
    return struct.pack("<HB", len(payload), kind[0]) + payload


def _ulog_format(topic: str, fields: list[tuple[str, str, np.ndarray]]) -> bytes:
    """'F' message; consecutive `name[i]` fields become one `type[n] name` array field."""
    groups: list[list] = []
    for ty, name, _ in fields:
        base, bracket, _ = name.partition("[")
        if bracket and groups and groups[-1][1] == base:
            groups[-1][2] += 1
        else:
            groups.append([ty, base, 1 if bracket else 0])
    spec = "".join(f"{ty}[{n}] {b};" if n else f"{ty} {b};" for ty, b, n in groups)
    return _ulog_msg(b"F", f"{topic}:uint64_t timestamp;{spec}".encode())


def write_ulog(
    df: pd.DataFrame,
    path: str | Path,
    *,
    topics: Iterable[str] = ULOG_TOPICS,
    new_airspeed: bool = False,
    deflection_deg: float = 20.0,
    t0_us: int = 1_000_000,
) -> Path:
    """Write canonical columns of df (t_s from 0) as a ULog with the given topics.

    new_airspeed writes `calibrated_airspeed_m_s` (PX4 >= 1.15) instead of
    `indicated_airspeed_m_s`; commands are inverted with +/-deflection_deg full scale.
    """
    table = _ulog_fields(df, deflection_deg, new_airspeed)
    topics = list(topics)
    stamps = (t0_us + np.round(df["t_s"].to_numpy(float) * 1e6)).astype(np.uint64)
    out = [ULOG_MAGIC + b"\x01" + struct.pack("<Q", t0_us)]
    out += [_ulog_format(t, table[t]) for t in topics]
    out += [_ulog_msg(b"A", struct.pack("<BH", 0, i) + t.encode()) for i, t in enumerate(topics)]
    for row, stamp in enumerate(stamps):
        for i, t in enumerate(topics):
            fmt = "<HQ" + "".join(_ULOG_TYPES[ty] for ty, _, _ in table[t])
            vals = [
                v[row].item() if ty in ("float", "double") else int(v[row]) for ty, _, v in table[t]
            ]
            out.append(_ulog_msg(b"D", struct.pack(fmt, i, int(stamp), *vals)))
    return _write(path, b"".join(out))


def _df_fields(df: pd.DataFrame, deflection_deg: float) -> dict:
    """{msg: (format, columns, values)}; ATT uses centi-degrees as older ArduPilot logs do."""

    def pwm(u: np.ndarray) -> np.ndarray:
        return np.round(1500.0 + 400.0 * np.clip(u, -1.0, 1.0))

    ail = _col(df, "aileron_cmd_deg") / deflection_deg
    elev = _col(df, "elevator_cmd_deg") / deflection_deg
    thr = _col(df, "throttle_cmd")
    cd = 100.0
    return {
        "ATT": (
            "QccC",
            "TimeUS,Roll,Pitch,Yaw",
            [
                np.round(_col(df, "phi_deg") * cd),
                np.round(_col(df, "theta_deg") * cd),
                np.round(np.mod(_col(df, "psi_deg"), 360.0) * cd),
            ],
        ),
        "IMU": (
            "Qffffff",
            "TimeUS,GyrX,GyrY,GyrZ,AccX,AccY,AccZ",
            [np.deg2rad(_col(df, c)) for c in ("p_dps", "q_dps", "r_dps")]
            + [_col(df, c) for c in ("ax_mps2", "ay_mps2", "az_mps2")],
        ),
        "ARSP": ("Qf", "TimeUS,Airspeed", [_col(df, "ias_mps")]),
        "BARO": ("Qf", "TimeUS,Alt", [_col(df, "alt_m")]),
        "XKF1": (
            "QBfff",
            "TimeUS,C,VN,VE,VD",
            [np.zeros(len(df))] + [_col(df, c) for c in ("vn_mps", "ve_mps", "vd_mps")],
        ),
        "RCOU": ("QHHH", "TimeUS,C1,C2,C3", [pwm(ail), pwm(elev), np.round(1000 + 1000 * thr)]),
        "AETR": (
            "Qhhh",
            "TimeUS,Ail,Elev,Thr",
            [np.round(4500 * ail), np.round(-4500 * elev), np.round(100 * thr)],
        ),
    }


_DF_STRUCT = {
    "Q": "Q",
    "B": "B",
    "c": "h",
    "C": "H",
    "f": "f",
    "h": "h",
    "H": "H",
    "n": "4s",
    "N": "16s",
    "Z": "64s",
}


def _df_fmt(msg_id: int, name: str, fmt: str, columns: str) -> bytes:
    length = 3 + struct.calcsize("<" + "".join(_DF_STRUCT[c] for c in fmt))
    body = struct.pack("<BB4s16s64s", msg_id, length, name.encode(), fmt.encode(), columns.encode())
    return b"\xa3\x95\x80" + body


def write_dataflash(
    df: pd.DataFrame,
    path: str | Path,
    *,
    messages: Iterable[str] = DF_MESSAGES,
    deflection_deg: float = 20.0,
    t0_us: int = 1_000_000,
) -> Path:
    """Write canonical columns of df as a DataFlash .BIN with the given messages.

    RCOU is PWM 1100..1500..1900 µs for +/-deflection_deg on C1 aileron and C2 elevator
    (same sign as the canonical command) and 1000..2000 µs throttle on C3.
    """
    table = _df_fields(df, deflection_deg)
    messages = list(messages)
    stamps = t0_us + np.round(df["t_s"].to_numpy(float) * 1e6).astype(np.int64)
    out = [_df_fmt(0x80, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns")]
    out += [_df_fmt(10 + i, m, *table[m][:2]) for i, m in enumerate(messages)]
    for row, stamp in enumerate(stamps):
        for i, m in enumerate(messages):
            fmt, _, values = table[m]
            packer = "<" + "".join(_DF_STRUCT[c] for c in fmt)
            vals = [int(stamp)] + [
                v[row].item() if c == "f" else int(v[row])
                for c, v in zip(fmt[1:], values, strict=True)
            ]
            out.append(bytes((0xA3, 0x95, 10 + i)) + struct.pack(packer, *vals))
    return _write(path, b"".join(out))


def _write(path: str | Path, data: bytes) -> Path:
    p = Path(path)
    p.write_bytes(data)
    return p


def synthetic_drop(n: int = 101, rate_hz: float = 50.0) -> pd.DataFrame:
    """A canonical 2 s nose-down release and pull-up with every channel varying smoothly."""
    t = np.arange(n) / rate_hz
    s = t / t[-1]
    return pd.DataFrame(
        {
            "t_s": t,
            "alt_m": 120.0 - 15.0 * s,
            "ias_mps": 10.0 + 20.0 * s,
            "phi_deg": 10.0 * np.sin(np.pi * s),
            "theta_deg": -75.0 + 80.0 * s,
            "psi_deg": np.mod(350.0 + 20.0 * s, 360.0),
            "p_dps": 5.0 * np.cos(np.pi * s),
            "q_dps": 40.0 * s,
            "r_dps": -3.0 + 0 * s,
            "ax_mps2": 0.5 * s,
            "ay_mps2": -0.2 + 0 * s,
            "az_mps2": -9.81 - 10.0 * s,
            "vn_mps": 2.0 + 0 * s,
            "ve_mps": -1.0 + 0 * s,
            "vd_mps": 20.0 - 15.0 * s,
            "elevator_cmd_deg": np.where(s < 0.3, 0.0, -8.0),
            "aileron_cmd_deg": 4.0 * np.sin(2 * np.pi * s),
            "throttle_cmd": np.where(s < 0.5, 0.0, 0.8),
        }
    )
