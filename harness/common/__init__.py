"""Plumbing every layer shares, with no physics in it: user errors and the one place for each
limit (`errors`), where the shipped files live (`paths`), safe output files and folders
(`files`), worker processes that never outlive their command (`lifecycle`, `forkserver_guard`).

May import (the map: `LAYERS` in harness/__init__.py): nothing of harness.
"""
