"""Gain tuning with the improved NSGA-II (paper §3): the drop problem, genes to objectives
(`problem`), the checkpointed tuning job with its history (`job`) and its figures (`plots`,
Figs. 7-10).

May import (the map: `LAYERS` in harness/__init__.py): `common`, `config`, `model`, `flight`,
`runs`, `nsga2`.
"""
