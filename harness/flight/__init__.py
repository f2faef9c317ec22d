"""One drop, flown: the four-stage pull-up logic (`controller`, paper §2.2), the pitch control
laws as plug-ins (`laws`: the paper's variable PID of §2.3 and a fixed-gain PID, docs/laws.md),
the closed loop over the JSBSim model (`simulation`), the objectives' metrics (`metrics`, Table
2), the paper-style drop figures (`plots`, Fig. 16) and the controller written as a JSBSim system
for the standalone model (`export_fcs`).

May import (the map: `LAYERS` in harness/__init__.py): `common`, `config`, `model`.
"""
