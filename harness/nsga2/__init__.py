"""Generic binary-encoded NSGA-II built from small parts, with the paper's Strategy B.

See docs/nsga2.md for the operators' exact definitions. It knows nothing of drops or JSBSim.

May import (the map: `LAYERS` in harness/__init__.py): nothing of harness.
"""

from harness.nsga2.algorithm import (
    NSGA2,
    TIMING_KEYS,
    Callback,
    HistoryRecorder,
    NSGA2State,
    generation_blind,
    generation_summary,
    state_from_dict,
    state_to_dict,
)
from harness.nsga2.encoding import BinaryEncoding
from harness.nsga2.settings import ModeSettings, NSGA2Settings

__all__ = [
    "NSGA2",
    "TIMING_KEYS",
    "BinaryEncoding",
    "Callback",
    "HistoryRecorder",
    "ModeSettings",
    "NSGA2Settings",
    "NSGA2State",
    "generation_blind",
    "generation_summary",
    "state_from_dict",
    "state_to_dict",
]
