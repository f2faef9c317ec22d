"""Offline aircraft design: generation from a geometry file (`pullup-jsb aircraft new`) and
the adaptation of an existing JSBSim model (`aircraft adapt`). It writes aircraft folders; no
layer that flies a drop imports it (the runtime needs only the folder it wrote).

`geometry` reads and validates the geometry file (TOML, SI: lifting surfaces with their control
surfaces, fuselage, mass build-up, target static margin, propeller and motor); `airframe` builds
the full-range aerodynamic tables with AeroSandbox's AeroBuildup (downwash on the surface behind a
wing) and AVL (optvl: downwash calibration, rate derivatives); `propulsion` the APC propeller
tables extended past zero thrust and the motor from the setuav-pythrust database; `writers` the
CSV, JSON and JSBSim XML text; `folder` a complete aircraft folder and its starter study.

The generation tools (the `aerogen` extra) are imported lazily: `tools.require` names the
missing one in one sentence.

May import (the map: `LAYERS` in harness/__init__.py): `common`, `config`, `model`.
"""
