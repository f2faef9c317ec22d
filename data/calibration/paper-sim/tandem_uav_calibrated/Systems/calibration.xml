<?xml version="1.0" encoding="utf-8"?>
<!--
  Calibration factors (pullup-jsb, docs/calibration.md).
  Values: calibrated by pullup-jsb calibrate to paper-sim.toml; calibration.json beside this folder; factors not fitted or not identifiable keep the aircraft's own values.
-->
<system name="calibration">
  <!-- lift: multiplies CL(alpha), the lift's alpha table -->
  <property value="1.0"> pullup/calib/lift </property>
  <!-- drag: multiplies CD(alpha), the drag's alpha table -->
  <property value="0.6000000000030433"> pullup/calib/drag </property>
  <!-- pitch_static: multiplies Cm(alpha), the pitching moment's alpha table -->
  <property value="1.0"> pullup/calib/pitch-static </property>
  <!-- pitch_damping: multiplies Cm_q, the pitch damping -->
  <property value="1.0"> pullup/calib/pitch-damping </property>
  <!-- elevon_pitch: multiplies the control surfaces' Cm -->
  <property value="1.0"> pullup/calib/elevon-pitch </property>
  <!-- elevon_lift: multiplies the control surfaces' CL -->
  <property value="1.0"> pullup/calib/elevon-lift </property>
  <!-- elevon_roll: multiplies the control surfaces' Cl (roll) -->
  <property value="1.0"> pullup/calib/elevon-roll </property>
  <!-- roll_damping: multiplies Cl_p, the roll damping -->
  <property value="1.0"> pullup/calib/roll-damping </property>
  <!-- thrust: multiplies the propeller's positive thrust -->
  <property value="1.0"> pullup/calib/thrust </property>
  <!-- windmill_drag: multiplies the propeller's negative thrust (windmilling at low throttle in the dive) -->
  <property value="1.0"> pullup/calib/windmill-drag </property>
  <!-- pitch_offset: adds a Cm increment to the pitching moment (aero/coefficient/Cm_offset) -->
  <property value="0.0"> pullup/calib/pitch-offset </property>
</system>
