"""A policy as a control law: any Python callable from observation to action flies the pull-up.

`--law policy --policy module:function` (or `path/to/file.py:function`) puts the callable in
the pitch loop's place from stage 3 (harness/flight/agent.py: the observation vector, the
action in [-1, 1], the four-stage frame around it), so that `run-drop` and `monte-carlo` judge a
policy trained in the Gymnasium environment (harness/gym/) on the PID's terms. The law has no
genes (nothing to tune); its `[laws.policy]` table, optional, holds the callable and the
environment's options:

    [laws.policy]
    callable = "my_policies:pull_up"  # module:function, or a .py file:function
    from_release = false              # the policy flies from the release, not from stage 3
    throttle = false                  # the action's second component commands the throttle

A module is imported from the current folder or `sys.path`; a file path is relative to the
current folder. The callable is loaded where the drop flies (each Monte Carlo worker).
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.util
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from harness.config.gains import PitchGains
from harness.config.study import Study, StudyError, table_of
from harness.flight.agent import AgentSource, Policy
from harness.flight.controller import PitchLoop
from harness.flight.laws.base import ControlLaw

NAME = "policy"


@dataclass(frozen=True)
class Section:
    """[laws.policy]: the callable (module:function or file.py:function) and its options."""

    callable: str = ""
    from_release: bool = False
    throttle: bool = False


class PolicyError(StudyError):
    """A policy that cannot be loaded; the message names it."""


class PolicyLaw(ControlLaw):
    name = NAME
    title = "a Python policy (observation to action)"
    Section = Section

    def section(self, study: Study) -> Section:
        """The study's `[laws.policy]` table, or its defaults when the study has none."""
        raw = study.laws.get(NAME)
        if raw is None:
            return Section()
        try:
            return table_of(Section, {**dataclasses.asdict(Section()), **raw}, f"laws.{NAME}")
        except StudyError as exc:
            raise StudyError(f"study file {study.source}: {exc}") from None

    def bounds(self, study: Study) -> dict[str, tuple[float, float]]:
        """No genes; `check_gains` asks before any drop flies, so the callable is loaded here
        (PolicyError when the study names none or it cannot be loaded)."""
        self._policy(study)
        return {}

    def source(self, gains: PitchGains, study: Study, period_s: float | None = None) -> AgentSource:  # type: ignore[override]
        s = self.section(study)
        return AgentSource(study, self._policy(study), s.from_release, s.throttle, period_s)

    def _policy(self, study: Study) -> Policy:
        ref = self.section(study).callable
        if not ref:
            raise PolicyError("law policy needs its callable: give --policy module:function")
        return load_policy(ref)

    def pitch_loop(self, gains: PitchGains, study: Study) -> PitchLoop:
        raise PolicyError("law policy flies a Python callable, not a pitch loop")

    def fcs_body(self, study: Study) -> str:
        raise PolicyError("law policy is a Python callable: JSBSim's FCS cannot fly it")


def with_policy(study: Study, policy: str | Policy | None) -> Study:
    """The study with `[laws.policy] callable = ` the policy's reference (unchanged when
    `policy` is None); the callable is loaded now, so that a bad reference is said before any
    drop flies."""
    if policy is None:
        return study
    ref = policy_ref(policy)
    load_policy(ref)
    table = {**study.laws.get(NAME, {}), "callable": ref}
    return dataclasses.replace(study, laws={**study.laws, NAME: table})


_LOADED: dict[str, Policy] = {}  # the callables of this process by reference


def policy_ref(policy: str | Policy) -> str:
    """The reference of a policy given as a reference or as a callable (`module:qualname`, the
    callable kept for this process: workers in other processes import it by that name)."""
    if isinstance(policy, str):
        return policy
    ref = f"{policy.__module__}:{policy.__qualname__}"
    _LOADED[ref] = policy
    return ref


def load_policy(ref: str) -> Policy:
    """The callable named `module:function` or `path/to/file.py:function` (PolicyError)."""
    if ref not in _LOADED:
        _LOADED[ref] = _load(ref)
    return _LOADED[ref]


def policy_file(ref: str) -> Path:
    """The source file of a policy reference: the .py file, or the imported module's file."""
    load_policy(ref)
    where = ref.rpartition(":")[0]
    if where.endswith(".py"):
        return Path(where)
    return Path(getattr(sys.modules[where], "__file__", "") or where)


def _load(ref: str) -> Policy:
    where, sep, attr = ref.rpartition(":")
    if not sep or not where or not attr:
        raise PolicyError(f"policy {ref!r} must be module:function or file.py:function")
    module = _load_file(where, ref) if where.endswith(".py") else _import(where, ref)
    func = getattr(module, attr, None)
    if not callable(func):
        raise PolicyError(f"policy {ref!r}: {where} has no callable {attr!r}")
    return func


def _import(name: str, ref: str) -> Any:
    if os.getcwd() not in sys.path:
        sys.path.append(os.getcwd())  # a module beside the user, as `python -m` finds it
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        raise PolicyError(f"policy {ref!r}: cannot import {name} ({exc})") from None


def _load_file(path: str, ref: str) -> Any:
    file = Path(path)
    if not file.is_file():
        raise PolicyError(f"policy {ref!r}: no file {path}")
    spec = importlib.util.spec_from_file_location(f"pullup_policy_{file.stem}", file)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


LAW = PolicyLaw()
