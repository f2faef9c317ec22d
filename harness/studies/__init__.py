"""Plans of many runs and their reports: the paper's reproduction (`reproduction` runs it;
`findings` states its claims with their verdicts by the statistics of `verdicts`; `figures`,
`markdown` and `report` write REPORT.md) and the readings of its priority scheme
(`priority_study`, `priority_report`).

May import: every layer below the CLI and the pages (`common`, `config`, `model`, `flight`,
`logs`, `runs`, `nsga2`, `tuning`).
"""
