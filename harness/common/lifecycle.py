"""Worker processes that never outlive the command that started them.

A killed command (SIGKILL: no handler runs) cannot stop its workers, so they watch it. On Linux
the kernel does it: the forkserver (`harness.common.forkserver_guard`, its preload) and each
worker it forks ask for SIGKILL when their parent ends (PR_SET_PDEATHSIG, set in the worker right
after the fork), so a killed command takes its forkserver and its workers at once, even while a
worker is still starting or runs JSBSim code that holds the GIL. Everywhere,
`adopt_worker(pid)` — called by the worker initializer — also starts a daemon thread that ends
the worker within `POLL_S` once the command `pid` is gone (or a zombie), and makes the worker
ignore Ctrl-C, which the terminal sends to the whole process group: the command handles it once
instead of every worker printing a KeyboardInterrupt traceback. With the workers gone the
multiprocessing resource tracker ends by itself (it exits when the last process holding its
pipe has).
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
from pathlib import Path

COMMAND_PID_ENV = "PULLUP_JSB_COMMAND_PID"
"""The command's pid, for the forkserver it starts (which inherits its environment)."""

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>

POLL_S = 0.2
"""Seconds between two looks at the parent: a worker outlives a killed command by at most this."""


def process_alive(pid: int) -> bool:
    """Whether process `pid` runs (a zombie, killed and not yet reaped, does not)."""
    stat = Path(f"/proc/{pid}/stat")
    if Path("/proc/self/stat").exists():
        try:
            text = stat.read_text()
        except OSError:
            return False
        return text[text.rindex(")") + 2] not in "ZX"  # the state field follows "(comm)"
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def die_with_parent(expected_parent: int | None = None) -> None:
    """Linux: have the kernel SIGKILL this process when its parent ends; when the parent is no
    longer `expected_parent` (it ended before this call), end now. Elsewhere: nothing."""
    if not sys.platform.startswith("linux"):
        return
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if expected_parent is not None and os.getppid() != expected_parent:
        os._exit(1)


def adopt_worker(parent_pid: int) -> None:
    """In a worker: ignore Ctrl-C and end this process soon after `parent_pid` ends."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent()  # the parent is the forkserver, which itself dies with the command
    if not process_alive(parent_pid):
        os._exit(1)  # the command died while this worker was starting
    threading.Thread(target=_watch, args=(parent_pid,), name="parent-watch", daemon=True).start()


def _watch(parent_pid: int) -> None:
    while process_alive(parent_pid):
        threading.Event().wait(POLL_S)
    os._exit(1)  # no cleanup to wait for: the command that wanted the result is gone
