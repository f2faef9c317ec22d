"""The one fingerprint of a study: SHA-256 of its values, recorded by every run that flies it
(tune's checkpoint, run-drop's and monte-carlo's summary.json, replay.json) so that a run
names the exact study it was made with, whatever its file was called."""

from __future__ import annotations

import hashlib
from dataclasses import replace

from harness.config.study import Study


def study_digest(study: Study) -> str:
    """SHA-256 of the study's values (not of its file name)."""
    return hashlib.sha256(repr(replace(study, source="")).encode()).hexdigest()
