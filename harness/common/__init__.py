"""Plumbing every layer shares, with no physics in it: user errors and the one place for each
limit (`errors`), where the shipped files live (`paths`), safe output files and folders
(`files`), worker processes that never outlive their command (`lifecycle`, `forkserver_guard`).

May import: nothing of `harness`.
"""
