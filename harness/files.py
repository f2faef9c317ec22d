"""Atomic writes of the plain-data files users exchange (a kill never leaves a half-written one)."""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import pandas

from harness.errors import UserError


class OutputError(UserError):
    """An output path that cannot be written (a file where a folder should be, no permission)."""


def output_dir(path: Path) -> Path:
    """Create the folder `path` (and its parents) or say in one sentence why it cannot be."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot use {path} as an output folder: {exc.strerror}") from None
    return path


def write_atomic(path: Path, write: Callable[[Path], None]) -> None:
    """Call `write(tmp)` on a temporary file beside `path`, then rename it over `path`."""
    path = Path(path)
    output_dir(path.parent)
    if path.is_dir():
        raise OutputError(f"cannot write {path}: it is a folder")
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp's 0600 would hide shared results
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def read_user_file(path: Path, what: str, error: type[Exception]) -> str:
    """The text of a file a user named, or `error` with one sentence saying why not."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{what} {path} does not exist") from None
    except UnicodeDecodeError:
        raise error(f"{what} {path} is not UTF-8 text") from None
    except OSError as exc:
        raise error(f"{what} {path} cannot be read: {exc.strerror}") from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text_atomic(path: Path, text: str) -> None:
    """Write a text file atomically (UTF-8)."""
    write_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def finite_or_none(value: object) -> object:
    """Plain data with every non-finite float (NaN, ±inf) replaced by None, for strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(v) for v in value]
    return value


def write_json_atomic(path: Path, payload: object) -> None:
    """Write plain data as indented JSON atomically (NaN becomes null)."""
    write_text_atomic(path, json.dumps(finite_or_none(payload), indent=2, allow_nan=False) + "\n")


def write_csv_atomic(
    path: Path, frame: pandas.DataFrame, float_format: str | None = "%.6g"
) -> None:
    """Write a DataFrame as CSV (no index) atomically; `float_format` None writes the shortest
    text that reads back to the same float."""
    write_atomic(path, lambda tmp: frame.to_csv(tmp, index=False, float_format=float_format))
