"""The study file (TOML) and the gains files: every paper number the harness uses, read,
validated and frozen into dataclasses (`study`), the sensor-noise readings (`noise_mode`), and
the pitch gains read from and written to JSON (`gains`).

May import (the map: `LAYERS` in harness/__init__.py): `common`.
"""
