<?xml version="1.0" encoding="utf-8"?>
<!--
  The initial conditions every reset of a reused JSBSim instance starts from (pullup-jsb,
  harness/model/jsbsim_adapter.py `JSBSimAircraft.reset`).
  JSBSim's initial-condition object keeps the wind as the difference of its true airspeed and
  its ground velocity and re-derives it in every setter, so after a steady wind or a moving
  start a residue of about 1e-15 m/s survives into the next run's setters. A version-2 file
  without a <velocity> element sets both to exactly zero (and alpha, beta to 0), the state of a
  fresh instance; the reset's own setters then give the run its release state, altitude and
  wind. The position is only required by the format: the reset sets it again.
-->
<initialize name="canonical" version="2.0">
  <position frame="ECEF">
    <latitude unit="DEG" type="geodetic"> 0.0 </latitude>
    <longitude unit="DEG"> 0.0 </longitude>
    <altitudeMSL unit="FT"> 1000.0 </altitudeMSL>
  </position>
</initialize>
