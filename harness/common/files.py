"""Atomic writes of the plain-data files users exchange (a kill never leaves a half-written one)."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import shutil
import tempfile
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from harness.common.errors import UserError

if TYPE_CHECKING:
    import pandas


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


MARKER = ".pullup-jsb.json"
"""The file that marks a folder as the output of one pullup-jsb command (its name inside)."""


def check_writable(folder: Path) -> Path:
    """Create `folder` (and its parents) and prove a file can be written in it, before any
    work starts; otherwise OutputError with one sentence (read-only, no permission, a file)."""
    folder = output_dir(folder)
    try:
        fd, probe = tempfile.mkstemp(prefix=".write-test.", dir=folder)
    except OSError as exc:
        raise OutputError(f"cannot write into {folder}: {exc.strerror}") from None
    os.close(fd)
    os.unlink(probe)
    return folder


def marked_command(folder: Path) -> str | None:
    """The command whose output `folder` holds (its MARKER), or None when it holds none."""
    try:
        return str(json.loads((Path(folder) / MARKER).read_text(encoding="utf-8"))["command"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def claim_output(folder: Path, command: str, force: bool = False, also: str = "") -> Path:
    """Make `folder` the output of `command`, checked writable before any work: a missing or
    empty folder is taken, a folder holding an earlier run of `command` only with `force` (its
    files are then removed), anything else never (OutputError, one sentence; `also` names
    another way out, such as ", --resume to continue it")."""
    folder = Path(folder)
    _check_replaceable(folder, command, force, also)
    if force and marked_command(folder) == command:
        for entry in folder.iterdir():
            _remove(entry)
    check_writable(folder)
    write_text_atomic(folder / MARKER, json.dumps({"command": command}) + "\n")
    return folder


STAGING_NAME_EXTRA = 24
"""Characters the hidden staging folder `.NAME.XXXXXXXX.partial` adds to an output's name."""


def check_name_length(path: Path) -> None:
    """OutputError when a folder name of `path` is longer than the file system allows (with
    room for the hidden staging folder beside it) or the whole path is, said before any work."""
    existing = next((p for p in path.parents if _exists(p)), Path("."))
    try:
        name_max = os.pathconf(existing, "PC_NAME_MAX")
        path_max = os.pathconf(existing, "PC_PATH_MAX")
    except (OSError, ValueError, AttributeError):  # no pathconf: the common limits
        name_max, path_max = 255, 4096
    for part in path.parts:
        if len(os.fsencode(part)) + STAGING_NAME_EXTRA > name_max:
            raise OutputError(
                f"the output name {part} is too long: this file system allows "
                f"{name_max - STAGING_NAME_EXTRA} bytes for an output folder's name"
            )
    if len(os.fsencode(str(path.absolute()))) + STAGING_NAME_EXTRA > path_max:
        raise OutputError(f"the output path {path} is too long for this file system")


def _exists(path: Path) -> bool:
    try:
        return path.exists()
    except OSError:  # a name too long to look up
        return False


def _check_replaceable(folder: Path, command: str, force: bool, also: str = "") -> None:
    check_name_length(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"cannot use {folder} as an output folder: it is a file")
    if not folder.is_dir() or not any(folder.iterdir()):
        return
    owner = marked_command(folder)
    if owner is None:
        raise OutputError(
            f"{folder} is not empty and holds no pullup-jsb run; choose another --out"
        )
    if owner != command:
        raise OutputError(f"{folder} holds a run of {owner}; choose another --out")
    if not force:
        raise OutputError(
            f"{folder} already holds a run of {command}; pass --force to replace it{also} or "
            "choose another --out"
        )


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink()


@dataclass
class Staged:
    """An output folder being written: files go into `path` (a temporary sibling of `out`)
    and appear in `out` all together when the work succeeds."""

    out: Path
    path: Path

    def final(self, paths: Sequence[Path]) -> list[Path]:
        """Where written files end up once the folder is moved into place."""
        return [self.out / Path(p).relative_to(self.path) for p in paths]


@contextmanager
def staged_output(out: Path, command: str, force: bool = False) -> Iterator[Staged]:
    """An output folder written whole or not at all. Before the work: `out` is checked (see
    `claim_output`) and a temporary sibling folder is made; the body writes into it; at the
    end it replaces `out`. A failure or an interrupt removes it and leaves `out` as it was."""
    out = Path(out)
    _check_replaceable(out, command, force)
    if out.is_dir():
        check_writable(out)  # a read-only mount is said now, not after the work
    made = [p for p in (out.parent, *out.parent.parents) if not p.exists()]
    parent = check_writable(out.parent)
    sweep_partials(out)
    tmp = Path(
        tempfile.mkdtemp(prefix=f".{out.name}.{os.getpid()}.", suffix=".partial", dir=parent)
    )
    os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp's 0700 would hide shared results
    try:
        write_text_atomic(tmp / MARKER, json.dumps({"command": command}) + "\n")
        yield Staged(out, tmp)
        _move_into_place(tmp, out)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
            remove_empty(made)  # a refused or failed run leaves no empty folder behind


def remove_empty(folders: Sequence[Path]) -> None:
    """Remove each of `folders` (deepest first) that is empty: the parents a run made."""
    for folder in folders:
        try:
            folder.rmdir()
        except OSError:
            return


def sweep_partials(out: Path) -> list[Path]:
    """Remove the hidden staging folders `.OUT.PID.*.partial` beside `out` that a killed
    command left (SIGKILL gives it no time to clean up): those whose process is gone. Return
    what was removed."""
    removed = []
    for stale in Path(out).parent.glob(f".{Path(out).name}.*.partial"):
        pid = stale.name[len(Path(out).name) + 2 :].split(".", 1)[0]
        if stale.is_dir() and pid.isdigit() and not _alive(int(pid)):
            shutil.rmtree(stale, ignore_errors=True)
            removed.append(stale)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive
        return True
    return True


def _move_into_place(tmp: Path, out: Path) -> None:
    """Replace `out` by `tmp`: one rename when possible; else (`out` a mount point, another
    file system) `out` is emptied and filled entry by entry."""
    if not out.exists():
        os.rename(tmp, out)
        return
    old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
    try:
        os.rename(out, old / out.name)
    except OSError:
        for entry in out.iterdir():
            _remove(entry)
        for entry in tmp.iterdir():
            shutil.move(str(entry), str(out / entry.name))
    else:
        os.rename(tmp, out)
    shutil.rmtree(old, ignore_errors=True)


def parse_json(text: str, what: str, error: type[Exception]) -> object:
    """Strict JSON of a file a user gave: a syntax error or a duplicate key is `error` with
    one sentence (a duplicate would otherwise silently keep the last value)."""

    def no_duplicates(pairs: list[tuple[str, object]]) -> dict[str, object]:
        keys = [k for k, _ in pairs]
        repeated = next((k for i, k in enumerate(keys) if k in keys[:i]), None)
        if repeated is not None:
            raise error(f"{what} has the key {repeated!r} twice")
        return dict(pairs)

    try:
        return json.loads(text, object_pairs_hook=no_duplicates)
    except json.JSONDecodeError as exc:
        raise error(f"{what} is not valid JSON: {exc}") from None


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


def read_user_toml(path: Path, what: str, error: type[Exception]) -> dict:
    """The parsed TOML of a file a user named, or `error` with one sentence saying why not."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib
    text = read_user_file(path, what, error)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{what} {path} is not valid TOML: {exc}") from None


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


def csv_lines(rows: Iterable[Sequence[object]]) -> list[str]:
    """Rows as CSV lines without line ends, each field as pandas' `to_csv` writes it with no
    float format: a float in its shortest round-trip text, NaN as an empty field, an int or a
    string as it is, quoted as the csv module quotes (pandas writes through it too)."""
    buffer = io.StringIO()
    out = csv.writer(buffer, lineterminator="\n")
    out.writerows([_nan_as_empty(value) for value in row] for row in rows)
    return buffer.getvalue().splitlines()


def _nan_as_empty(value: object) -> object:
    return "" if isinstance(value, float) and math.isnan(value) else value


def write_rows_csv_atomic(
    path: Path, header: Sequence[str], rows: Iterable[Sequence[float]], float_format: str = "%.6g"
) -> None:
    """Write rows of floats as CSV atomically, byte for byte as `write_csv_atomic` writes a
    float DataFrame (pandas' `to_csv`: `float_format % value`, NaN as an empty field, the same
    csv quoting and line ending), without importing pandas. `float_format` is a %-format of one
    number (its text never needs quoting)."""
    line = ",".join([float_format] * len(header)) + os.linesep

    def write(tmp: Path) -> None:
        with tmp.open("w", encoding="utf-8", newline="") as f:
            out = csv.writer(f, lineterminator=os.linesep)
            out.writerow(header)
            for row in rows:
                text = line % tuple(row)  # a whole row at once (Python writes NaN as "nan")
                if "nan" in text:  # NaN is an empty field, quoted as csv quotes one
                    fields = text.removesuffix(os.linesep).split(",")
                    out.writerow(["" if field == "nan" else field for field in fields])
                else:
                    f.write(text)

    write_atomic(path, write)
