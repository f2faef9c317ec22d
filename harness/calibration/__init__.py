"""Model calibration (`pullup-jsb calibrate`, docs/calibration.md): output-error identification
of the aircraft's calibration factors (harness/model/factors.py) from a flight log's time series
(`series`) or from published metrics (`targets`), fitted by bounded least squares with 95 %
intervals and an identifiability verdict per factor (`fit`, the factors to fit in `spec`), and
the results written: calibration.json, fit.csv, overlay.png and a calibrated aircraft folder with
a starter study (`outputs`). `synthetic` flies known-answer logs (tests, benchmarks, docs).

May import (the map: `LAYERS` in harness/__init__.py): `common`, `config`, `model`, `flight`,
`logs`, `runs`.
"""
