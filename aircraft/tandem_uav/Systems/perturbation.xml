<?xml version="1.0" encoding="utf-8"?>
<!--
  Perturbation factors and the tether of the hang phase (pullup-jsb).
  A perturbation case (SPEC §4: nominal, +20 %, -20 %) sets these properties; no XML edit needed.
  Mass and inertia are scaled through the six inertia point masses (inertia/pointmass-weight-lbs[i]).
-->
<system name="perturbation">
  <!-- Multiplies every aerodynamic coefficient, all six axes (read by aerodynamics.xml). -->
  <property value="1.0"> pullup/scale/aero </property>
  <!-- Multiplies the propeller thrust (applied as the thrust-scale external force, main file). -->
  <property value="1.0"> pullup/scale/thrust </property>
  <!-- 1 while the UAV hangs from the carrier by its propeller nut, 0 once released. -->
  <property value="0"> pullup/tether/engaged </property>
  <!-- Altitude (ft above sea level) the tether holds the CG at. -->
  <property value="0"> pullup/tether/anchor-alt-ft </property>
</system>
