"""Gain tuning with the improved NSGA-II (paper §3): the drop problem, genes to objectives
(`problem`), the checkpointed tuning job with its history (`job`) and its figures (`plots`,
Figs. 7-10).

May import: `harness.common`, `harness.config`, `harness.model`, `harness.flight`, `harness.runs`,
`harness.nsga2`.
"""
