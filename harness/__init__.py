"""pullup-jsb: a JSBSim-backed study harness for air-dropped UAVs that pull up on their own.

The library in layers, each importing only the ones above it in this list (its own docstring
says which; tests/test_layers.py checks it):

- `common`  plumbing: errors and limits, shipped paths, safe output files, worker lifetimes
- `nsga2`   the improved NSGA-II of paper §3, generic (no drops, no JSBSim)
- `config`  the study file and the gains files
- `model`   the JSBSim boundary: the only code that talks to JSBSim, in SI
- `logs`    flight-log readers into one schema
- `flight`  one drop: the pull-up stages, the pitch law, the closed loop, its metrics
- `runs`    jobs of drops: the farm, run-drop, Monte Carlo, replay
- `calibration` the aircraft's calibration factors fitted to a log or to published metrics
- `tuning`  the drop problem and the tuning job
- `studies` plans of many runs and their reports
- `view`    the browser pages
- `gym`     the drop as a Gymnasium environment (docs/gym.md)
- `api`     the library API: the commands as Python functions (docs/api.md), re-exported here
- `cli`     the `pullup-jsb` command

docs/design.md describes the architecture and the data flow from the CLI to JSBSim.
"""

__version__ = "0.1.0"

API = ("fly", "monte_carlo", "tune", "replay", "calibrate", "sensitivity", "tune_history")
"""The functions of `harness.api` that `harness` re-exports (`harness.fly(...)`)."""


def __getattr__(name: str) -> object:
    """`harness.fly` and the other API functions, imported on first use (the command line
    imports `harness` without loading the library)."""
    if name in API:
        from harness import api

        return getattr(api, name)
    raise AttributeError(f"module 'harness' has no attribute {name!r}")
