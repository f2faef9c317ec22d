"""Workers that end with their command (harness/common/lifecycle.py)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from harness.common.lifecycle import POLL_S, process_alive


def test_a_running_process_is_alive_a_zombie_or_a_reaped_one_is_not() -> None:
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    assert process_alive(child.pid) and process_alive(os.getpid())
    child.kill()
    deadline = time.monotonic() + 10
    while process_alive(child.pid):  # killed, not yet reaped: a zombie
        assert time.monotonic() < deadline
        time.sleep(0.05)
    assert Path(f"/proc/{child.pid}").exists() or sys.platform != "linux"  # still a zombie
    child.wait()
    assert not process_alive(child.pid)


@pytest.mark.skipif(sys.platform != "linux", reason="reads /proc")
def test_an_adopted_worker_ends_soon_after_its_parent() -> None:
    """A parent that starts a worker (adopt_worker on the parent's pid) and is then killed."""
    worker = (
        "import sys, time; from harness.common.lifecycle import adopt_worker; "
        "adopt_worker(int(sys.argv[1])); time.sleep(60)"
    )
    parent = (
        "import os, subprocess, sys, time; "
        f"w = subprocess.Popen([sys.executable, '-c', {worker!r}, str(os.getpid())]); "
        "print(w.pid, flush=True); time.sleep(60)"
    )
    env = os.environ | {"PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    proc = subprocess.Popen([sys.executable, "-c", parent], stdout=subprocess.PIPE, text=True,
                            env=env)  # fmt: skip
    worker_pid = int(proc.stdout.readline())
    time.sleep(1.0)  # the worker is up and watching
    assert process_alive(worker_pid)
    proc.kill()
    proc.wait()
    deadline = time.monotonic() + 4 * POLL_S + 2.0
    while process_alive(worker_pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not process_alive(worker_pid)
