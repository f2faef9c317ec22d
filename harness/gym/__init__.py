"""The drop as a Gymnasium environment, `pullup_jsb/PullUp-v0` (docs/gym.md).

`env.PullUpEnv` flies the drop loop of harness/flight/simulation.py step by step with an agent on
the elevator (harness/flight/agent.py): stages 1-2 by the paper's logic, the agent from stage 3
(or from the release), termination by the drop's own success and failure rules, a reward from
the limits of Table 2, and `reset(seed=...)` drawing a Monte Carlo sample (paper §4.2).
`register_envs` registers it; importing this package does, so on gymnasium 1.x (which reads no
entry points) `gymnasium.make("harness.gym:pullup_jsb/PullUp-v0")` finds it, and the package's
`gymnasium.envs` entry point registers it for gymnasium 0.26-0.29.

May import (the map: `LAYERS` in harness/__init__.py): `common`, `config`, `model`, `flight`,
`runs`.
"""

from __future__ import annotations

ENV_ID = "pullup_jsb/PullUp-v0"


def register_envs() -> None:
    """Register `pullup_jsb/PullUp-v0` with gymnasium (once). It imports the registry module
    alone: gymnasium 0.26-0.29 call it from their own `import gymnasium`, before the package
    is whole."""
    from gymnasium.envs.registration import register, registry

    if ENV_ID not in registry:
        register(id=ENV_ID, entry_point="harness.gym.env:PullUpEnv")


register_envs()
