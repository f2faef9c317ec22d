"""Global sensitivity analysis of the drop (docs/sensitivity.md): which of the Monte Carlo's
parameters (paper §4.2, harness/runs/samples.py) — and of a calibration's factors — decide each
Table 2 metric and success, and how much of it is interaction.

- `problem`  the parameters and their ranges (the study's `[monte_carlo]`, a calibration's
             intervals), and the drop each row of a sample flies
- `methods`  SALib's samplers and analysers (Sobol/Saltelli, Morris, delta) and Monte Carlo
             filtering of the pass/fail outcome, with their convergence over the sample size
- `ishigami` the Ishigami function with its analytic indices: the check of the code path
- `job`      the rows flown on the farm (harness/runs/farm.py), checkpointed and resumable
- `outputs`  indices.csv, samples.csv, convergence.csv and the figures

Part of the `harness.runs` layer: may import `harness.common`, `harness.config`,
`harness.model`, `harness.flight`, `harness.logs`.
"""
