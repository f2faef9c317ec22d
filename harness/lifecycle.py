"""Worker processes that never outlive the command that started them.

A killed command (SIGKILL: no handler runs) cannot stop its workers, so each worker watches it:
`adopt_worker(pid)` — called by the worker initializer — starts a daemon thread that ends the
worker within `POLL_S` once process `pid` is gone (or a zombie), and makes the worker ignore
Ctrl-C, which the terminal sends to the whole process group: the command handles it once
instead of every worker printing a KeyboardInterrupt traceback. With the workers gone, the
multiprocessing forkserver and resource tracker end by themselves (they exit when the last
process holding their pipes has).
"""

from __future__ import annotations

import os
import signal
import threading
from pathlib import Path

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


def adopt_worker(parent_pid: int) -> None:
    """In a worker: ignore Ctrl-C and end this process soon after `parent_pid` ends."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch, args=(parent_pid,), name="parent-watch", daemon=True).start()


def _watch(parent_pid: int) -> None:
    while process_alive(parent_pid):
        threading.Event().wait(POLL_S)
    os._exit(1)  # no cleanup to wait for: the command that wanted the result is gone
