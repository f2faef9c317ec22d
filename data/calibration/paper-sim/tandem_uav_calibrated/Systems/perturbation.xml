<?xml version="1.0" encoding="utf-8"?>
<!--
  Perturbation factors (pullup-jsb).
  A perturbation case (docs/design.md §3.4: nominal, +20 %, -20 %) sets these properties; no XML edit needed.
  Mass and inertia are scaled through the six inertia point masses (inertia/pointmass-weight-lbs[i]).
-->
<system name="perturbation">
  <!-- Multiplies every aerodynamic coefficient, all six axes (read by aerodynamics.xml). -->
  <property value="1.0"> pullup/scale/aero </property>
  <!-- Multiplies the propeller thrust (applied as the thrust-scale external force, main file). -->
  <property value="1.0"> pullup/scale/thrust </property>
</system>
