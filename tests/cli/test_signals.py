"""Killed and interrupted runs, as real processes: after a SIGKILL of tune, monte-carlo or study
paper no process of theirs (workers, forkserver, resource tracker) outlives them by more than
5 s; Ctrl-C exits 130 with one line saying how to go on and no worker traceback; OUT keeps the
previous run. Every command runs in its own session, so that its processes can be found in
/proc by session id whoever their parent becomes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from harness.common.files import MARKER
from tests.conftest import REPO

LINGER_S = 5.0  # the most a child may outlive its killed parent
pytestmark = [
    pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc"),
    pytest.mark.slow,  # kills and interrupts real commands
]


def _as_a_terminal_starts_it() -> None:
    """Ctrl-C's default disposition, as a terminal's foreground job has it (a suite run in
    the background by a non-interactive shell inherits SIGINT ignored)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(args: list[str], cwd: Path) -> subprocess.Popen:
    env = os.environ | {"PYTHONPATH": str(REPO)}
    return subprocess.Popen(
        [sys.executable, "-m", "harness.cli", *args],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # session id = pid: its processes stay findable
        preexec_fn=_as_a_terminal_starts_it,
    )


def session_processes(sid: int) -> list[int]:
    """Pids of the live (not zombie) processes of session `sid`."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()
        if int(fields[3]) == sid and fields[0] not in "ZX":
            found.append(int(entry.name))
    return found


def wait_for(predicate, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            pytest.fail(f"timed out waiting for {what}")
        time.sleep(0.2)


def workers_running(proc: subprocess.Popen, count: int = 3) -> bool:
    """The command and at least `count` helpers (tracker, forkserver, workers) are up."""
    return proc.poll() is None and len(session_processes(proc.pid)) >= 1 + count


def kill_and_count_survivors(proc: subprocess.Popen) -> list[str]:
    proc.kill()
    proc.wait(timeout=10)
    deadline = time.monotonic() + LINGER_S
    while session_processes(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    survivors = [f"{pid} {_cmdline(pid)}" for pid in session_processes(proc.pid)]
    for pid in session_processes(proc.pid):  # do not leave them to the rest of the suite
        os.kill(pid, signal.SIGKILL)
    return survivors


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()[:120]
    except OSError:
        return "?"


def previous_run(folder: Path, command: str) -> bytes:
    folder.mkdir(parents=True)
    (folder / MARKER).write_text(json.dumps({"command": command}), encoding="utf-8")
    (folder / "samples.csv").write_text("index\n0\n", encoding="utf-8")
    return (folder / "samples.csv").read_bytes()


TUNE = ["tune", "--pop", "8", "--gens", "40", "--workers", "2", "--seed", "2"]
RESUME_LINE = "interrupted; continue with: pullup-jsb tune --out t --resume"
MC_LINE = "interrupted; mc was left as it was"
STUDY_LINE = "interrupted; run the same command again"


def test_sigkill_of_tune_leaves_no_process(tmp_path: Path) -> None:
    proc = start([*TUNE, "--out", "t"], tmp_path)
    wait_for(lambda: (tmp_path / "t" / "history.csv").exists(), 120, "generation 0")
    wait_for(lambda: workers_running(proc), 60, "the workers")
    assert kill_and_count_survivors(proc) == []


def test_sigkill_of_monte_carlo_leaves_no_process_and_the_previous_run(tmp_path: Path) -> None:
    before = previous_run(tmp_path / "mc", "monte-carlo")
    proc = start(["monte-carlo", "-n", "400", "--workers", "2", "--out", "mc", "--force"], tmp_path)
    wait_for(lambda: workers_running(proc), 120, "the workers")
    time.sleep(1.0)
    assert kill_and_count_survivors(proc) == []
    assert (tmp_path / "mc" / "samples.csv").read_bytes() == before
    assert sorted(p.name for p in (tmp_path / "mc").iterdir()) == [MARKER, "samples.csv"]


def test_sigkill_of_study_paper_leaves_no_process(tmp_path: Path) -> None:
    proc = start(["study", "paper", "--quick", "--workers", "2", "--out", "s"], tmp_path)
    wait_for(lambda: workers_running(proc), 120, "the workers")
    time.sleep(1.0)
    assert kill_and_count_survivors(proc) == []


def interrupt(proc: subprocess.Popen) -> tuple[int, str]:
    """Ctrl-C as a terminal sends it: SIGINT to the whole process group."""
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, err


def test_ctrl_c_of_tune_says_resume_and_resume_needs_no_options(tmp_path: Path) -> None:
    proc = start([*TUNE, "--out", "t"], tmp_path)
    wait_for(lambda: (tmp_path / "t" / "checkpoint.json").exists(), 120, "generation 0")
    wait_for(lambda: workers_running(proc), 60, "the workers")
    code, err = interrupt(proc)
    assert code == 130
    assert err.strip().splitlines() == [RESUME_LINE], err
    wait_for(lambda: not session_processes(proc.pid), LINGER_S, "the workers to end")
    history = tmp_path / "t" / "history.csv"
    rows = len(history.read_text().splitlines())
    conflict = run(["tune", "--out", "t", "--resume", "--seed", "5"], tmp_path)
    assert conflict.returncode == 2
    assert "was made with seed = 2, not 5" in conflict.stderr.strip().splitlines()[-1]
    resumed = start(["tune", "--out", "t", "--resume"], tmp_path)  # no options repeated
    wait_for(lambda: len(history.read_text().splitlines()) > rows, 120, "a resumed generation")
    assert kill_and_count_survivors(resumed) == []


def run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    env = os.environ | {"PYTHONPATH": str(REPO)}
    cmd = [sys.executable, "-m", "harness.cli", *args]
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


def test_ctrl_c_of_monte_carlo_and_study_is_130_without_tracebacks(tmp_path: Path) -> None:
    before = previous_run(tmp_path / "mc", "monte-carlo")
    for args, line in (
        (["monte-carlo", "-n", "400", "--out", "mc", "--force"], MC_LINE),
        (["study", "paper", "--quick", "--out", "s"], STUDY_LINE),
    ):
        proc = start([*args, "--workers", "2"], tmp_path)
        wait_for(lambda p=proc: workers_running(p), 120, "the workers")
        time.sleep(1.0)
        code, err = interrupt(proc)
        assert code == 130, err
        assert len(err.strip().splitlines()) == 1 and err.startswith(line), err
        assert "Traceback" not in err and "KeyboardInterrupt" not in err
        wait_for(lambda p=proc: not session_processes(p.pid), LINGER_S, "the workers to end")
    assert (tmp_path / "mc" / "samples.csv").read_bytes() == before


def test_a_closed_stdout_is_not_a_failed_pull_up(tmp_path: Path) -> None:
    """`pullup-jsb run-drop | head -1`: the reader goes away; exit 141 (SIGPIPE's), not 1."""
    proc = start(["run-drop", "--out", "d"], tmp_path)
    proc.stdout.close()  # before the first line: every write of the command meets a closed pipe
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 141, err
    assert "Traceback" not in err and (tmp_path / "d" / "summary.json").exists()


def test_sigterm_is_handled_like_ctrl_c(tmp_path: Path) -> None:
    """`kill PID` (SIGTERM to the command alone): exit 130 with the same one line as Ctrl-C,
    no worker left, the previous run in OUT as it was and no hidden partial folder beside it."""
    before = previous_run(tmp_path / "mc", "monte-carlo")
    proc = start(["monte-carlo", "-n", "400", "--workers", "2", "--out", "mc", "--force"], tmp_path)
    wait_for(lambda: workers_running(proc), 120, "the workers")
    time.sleep(1.0)
    proc.terminate()
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err.strip().splitlines() == [MC_LINE] and "Traceback" not in err, err
    wait_for(lambda: not session_processes(proc.pid), LINGER_S, "the workers to end")
    assert (tmp_path / "mc" / "samples.csv").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mc"], "a partial folder was left"
