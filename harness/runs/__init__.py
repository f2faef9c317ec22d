"""Jobs made of drops: the worker farm that flies them on local processes or a Dask cluster
(`farm`), the run-drop job (`drop`), the Monte Carlo of paper §4.2 (its draws in `samples`, the
job in `monte_carlo`) and the flight-log replay (`replay`).

May import (the map: `LAYERS` in harness/__init__.py): `common`, `config`, `model`, `flight`,
`logs`.
"""
