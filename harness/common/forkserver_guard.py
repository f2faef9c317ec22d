"""Imported only by the multiprocessing forkserver of a local pool (its preload, see
harness/runs/farm.py): the forkserver dies with the command that started it, and every
worker it forks dies with the forkserver, from the first instant after the fork
(harness/common/lifecycle.py)."""

import os

from harness.common.lifecycle import COMMAND_PID_ENV, die_with_parent

if os.environ.get(COMMAND_PID_ENV, "").isdigit():
    die_with_parent(int(os.environ[COMMAND_PID_ENV]))
    _server = os.getpid()
    os.register_at_fork(after_in_child=lambda: die_with_parent(_server))
