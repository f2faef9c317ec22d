"""`--law policy` (harness/flight/laws/policy.py): the paper's PID written as a policy
(examples/pid_policy.py) flies the PID's own drops, bit for bit, in run-drop and Monte Carlo;
a policy that cannot be loaded is one sentence before any drop flies."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from harness import api
from harness.common.errors import UserError

ROOT = Path(__file__).resolve().parents[2]
PID_POLICY = f"{ROOT / 'examples' / 'pid_policy.py'}:policy"


def test_the_pid_as_a_policy_flies_the_pids_drop() -> None:
    pid, policy = api.fly(case="minus"), api.fly(case="minus", policy=PID_POLICY)
    assert policy.gains.law == "policy" and policy.metrics == pid.metrics
    # the elevator passes through the action (δe / limit · limit): an ulp at most per step
    np.testing.assert_allclose(policy.timeseries, pid.timeseries, rtol=0.0, atol=1e-9)


def test_a_callable_flies_in_process_and_a_dive_fails() -> None:
    drop = api.fly(policy=lambda obs: 1.0)  # full nose-down from stage 3
    assert not drop.success and drop.reason


def test_the_monte_carlo_judges_a_policy_on_the_pids_samples() -> None:
    pid = api.monte_carlo(runs=3, seed=4, workers=1)
    policy = api.monte_carlo(runs=3, seed=4, workers=1, policy=PID_POLICY)
    assert policy.samples.equals(pid.samples)


@pytest.mark.parametrize(
    ("ref", "says"),
    [
        (None, "law policy needs its callable: give --policy module:function"),
        ("no_such_module_x:f", "cannot import no_such_module_x"),
        ("nofile.py:f", "no file nofile.py"),
        (f"{ROOT / 'examples' / 'pid_policy.py'}:nothing", "has no callable 'nothing'"),
        ("justaname", "must be module:function or file.py:function"),
    ],
)
def test_a_policy_that_cannot_load_is_one_sentence(ref: str | None, says: str) -> None:
    with pytest.raises(UserError, match=says):
        api.fly(law="policy", policy=ref)


def test_the_command_line_says_it_and_exits_2(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "harness.cli", "run-drop", "--law", "policy", "--policy",
           "nofile.py:f", "--out", str(tmp_path / "drop")]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "300"}
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.strip() == "error: policy 'nofile.py:f': no file nofile.py"
    assert not (tmp_path / "drop").exists()
