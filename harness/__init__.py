"""pullup-jsb: a JSBSim-backed study harness for air-dropped UAVs that pull up on their own."""

__version__ = "0.1.0"
