"""ArduPilot DataFlash (.BIN) reader into the canonical schema, through pymavlink's DFReader."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np

from harness.common.extras import require_extra
from harness.logs import convert
from harness.logs.assemble import DEFAULT_RATE_HZ, Channel, assemble, channel, commands
from harness.logs.mapping import ARDUPILOT_AETR, ARDUPILOT_RCOU, SurfaceMapping
from harness.logs.schema import FlightLog, LogError

MAGIC = b"\xa3\x95\x80"  # message header + FMT message id: every DataFlash log starts so
TYPES = ("ATT", "IMU", "ARSP", "POS", "BARO", "CTUN", "XKF1", "NKF1", "GPS", "AETR", "RCOU")

Messages = dict[str, dict[str, np.ndarray]]


def _reader(path: Path):  # -> pymavlink.DFReader.DFReader_binary
    require_extra("logs", "reading DataFlash files", ("pymavlink",))
    from pymavlink import DFReader

    with path.open("rb") as fh:
        head = fh.read(len(MAGIC))
    if len(head) < len(MAGIC):
        raise LogError(f"the DataFlash file {path.name} is truncated: it has no FMT header.")
    if head != MAGIC:
        raise LogError(f"the DataFlash file {path.name} is corrupt: it does not start with FMT.")
    return DFReader.DFReader_binary(str(path), zero_time_base=True)


def _primary(msg) -> bool:
    """Keep the first sensor instance (I) / EKF core (C) of multi-instance messages."""
    fields = msg.get_fieldnames()
    return all(getattr(msg, k) == 0 for k in ("I", "C") if k in fields)


def _load(path: Path, types: tuple[str, ...]) -> Messages:
    """All messages of the given types as {type: {field: array}}; LogError on damage."""
    rows: dict[str, list[dict]] = {}
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(err):
        reader = _reader(path)
        while (msg := reader.recv_match(type=list(types))) is not None:
            if _primary(msg):
                rows.setdefault(msg.get_type(), []).append(msg.to_dict())
    if any(m in err.getvalue() for m in ("Skipped", "bad header", "Failed to parse")):
        raise LogError(f"the DataFlash file {path.name} is corrupt (damaged messages skipped).")
    if reader.offset < reader.data_len:
        raise LogError(
            f"the DataFlash file {path.name} is truncated: its last message is incomplete."
        )
    return {
        k: {f: np.array([r[f] for r in v]) for f in v[0] if f != "mavpackettype"}
        for k, v in rows.items()
    }


def _field(msgs: Messages, source: str) -> tuple[np.ndarray, np.ndarray] | None:
    """Look up "MSG.Field" -> (t_s from TimeUS, values), or None when absent."""
    name, _, fld = source.partition(".")
    m = msgs.get(name)
    if m is None or fld not in m or "TimeUS" not in m:
        return None
    return m["TimeUS"] * 1e-6, m[fld].astype(float)


def _group(
    msgs: Messages, names: tuple[str, ...], srcs: tuple[str, ...], scale: float = 1.0
) -> dict[str, Channel]:
    """Channels for names from srcs if every source is logged, else nothing."""
    found = [_field(msgs, s) for s in srcs]
    if any(f is None for f in found):
        return {}
    return {n: channel(f[0], f[1] * scale, s) for n, f, s in zip(names, found, srcs, strict=True)}


def _attitude(msgs: Messages) -> dict[str, Channel]:
    att = _group(msgs, ("phi_deg", "theta_deg", "psi_deg"), ("ATT.Roll", "ATT.Pitch", "ATT.Yaw"))
    if not att:
        raise LogError(
            "the DataFlash file has no ATT messages (Roll, Pitch, Yaw), which are required."
        )
    psi = att["psi_deg"]
    att["psi_deg"] = Channel(psi.t_s, convert.wrap_heading_deg(psi.values), psi.source)
    return att


def _altitude(msgs: Messages) -> dict[str, Channel]:
    for src in ("POS.Alt", "BARO.Alt", "CTUN.Alt"):
        alt = _group(msgs, ("alt_m",), (src,))
        if alt:
            return alt
    raise LogError("the DataFlash file has no altitude (POS, BARO or CTUN Alt), which is required.")


def _velocity(msgs: Messages) -> dict[str, Channel]:
    names = ("vn_mps", "ve_mps", "vd_mps")
    for ekf in ("XKF1", "NKF1"):
        vel = _group(msgs, names, (f"{ekf}.VN", f"{ekf}.VE", f"{ekf}.VD"))
        if vel:
            return vel
    gps = msgs.get("GPS")
    if gps is None or not {"Spd", "GCrs", "VZ"} <= gps.keys():
        return {}
    t = gps["TimeUS"] * 1e-6
    vn, ve = convert.ground_track_to_ned(gps["Spd"], gps["GCrs"])
    return {
        "vn_mps": channel(t, vn, "GPS.Spd,GCrs"),
        "ve_mps": channel(t, ve, "GPS.Spd,GCrs"),
        "vd_mps": channel(t, gps["VZ"], "GPS.VZ"),
    }


def default_mapping(msgs: Messages) -> SurfaceMapping:
    """AETR pre-mixer outputs when logged, else RCOU PWM on ArduPlane default servo channels."""
    return ARDUPILOT_AETR if "AETR" in msgs else ARDUPILOT_RCOU


def _mapped_types(mapping: SurfaceMapping | None) -> tuple[str, ...]:
    chans = (mapping.elevator, mapping.aileron, mapping.throttle) if mapping else ()
    extra = {c.source.partition(".")[0] for c in chans if c is not None}
    return tuple(sorted(set(TYPES) | extra))


def read_dataflash(
    path: str | Path, mapping: SurfaceMapping | None = None, rate_hz: float = DEFAULT_RATE_HZ
) -> FlightLog:
    """Read an ArduPilot DataFlash .BIN into a canonical FlightLog sampled at rate_hz (Hz)."""
    path = Path(path)
    msgs = _load(path, _mapped_types(mapping))
    mapping = mapping or default_mapping(msgs)
    channels = {
        **_attitude(msgs),
        **_altitude(msgs),
        **_group(msgs, ("ias_mps",), ("ARSP.Airspeed",)),
        **_group(
            msgs,
            ("p_dps", "q_dps", "r_dps"),
            ("IMU.GyrX", "IMU.GyrY", "IMU.GyrZ"),
            scale=float(np.rad2deg(1.0)),
        ),
        **_group(msgs, ("ax_mps2", "ay_mps2", "az_mps2"), ("IMU.AccX", "IMU.AccY", "IMU.AccZ")),
        **_velocity(msgs),
        **commands(lambda src: _field(msgs, src), mapping),
    }
    return assemble(
        channels, source_file=path.name, source_format="dataflash", mapping=mapping, rate_hz=rate_hz
    )
