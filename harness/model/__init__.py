"""The JSBSim boundary: the only code that creates `jsbsim.FGFDMExec`, knows JSBSim's property
names and converts its English units to SI (`jsbsim_adapter`), the components and JSBSim
property names of generated flight-control XML (`fcs_xml`), the level trim (`trim`), and the
aircraft checks and calibration tables (`aircraft_check`, `aircraft_info`).

May import (the map: `LAYERS` in harness/__init__.py): `common`, `config`.
"""
