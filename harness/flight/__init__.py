"""One drop, flown: the four-stage pull-up logic and the pitch law (`controller`, paper §2.2-2.3),
the closed loop over the JSBSim model (`simulation`), the objectives' metrics (`metrics`, Table
2), the paper-style drop figures (`plots`, Fig. 16) and the controller written as a JSBSim system
for the standalone model (`export_fcs`).

May import: `harness.common`, `harness.config`, `harness.model`.
"""
