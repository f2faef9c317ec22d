<?xml version="1.0" encoding="utf-8"?>
<!--
  Output directive (pullup-jsb): log a tandem_uav flight to CSV, every step at dt = 0.005 s.
  Kept outside the model file (an <output> inside the model makes every instance of a farm
  write the same file). Use it from a script (<output file="../aircraft/tandem_uav/output/csv.xml"/>)
  or with the jsbsim program's logdirectivefile option (README.md, Output directives).
  The file lands in JSBSim's working folder. Columns are JSBSim property names in JSBSim's units
  (ft, ft/s, rad/s, g); harness.jsbsim_adapter.si_log_frame turns them into SI. The pullup/* and
  sensors/* channels exist only with the pull-up controller (pullup-jsb export-fcs) and the
  sensors system; JSBSim skips, with a message, any property the loaded model lacks.
-->
<output name="pullup_drop.csv" type="CSV" rate="200">
  <property> simulation/sim-time-sec </property>
  <property> position/h-sl-ft </property>
  <property> position/h-agl-ft </property>
  <property> velocities/vc-fps </property>
  <property> velocities/vt-fps </property>
  <property> attitude/theta-deg </property>
  <property> attitude/phi-deg </property>
  <property> attitude/psi-deg </property>
  <property> velocities/q-rad_sec </property>
  <property> velocities/p-rad_sec </property>
  <property> velocities/r-rad_sec </property>
  <property> aero/alpha-deg </property>
  <property> aero/beta-deg </property>
  <property> accelerations/Nx </property>
  <property> accelerations/Ny </property>
  <property> accelerations/Nz </property>
  <property> velocities/v-north-fps </property>
  <property> velocities/v-east-fps </property>
  <property> velocities/v-down-fps </property>
  <property> velocities/h-dot-fps </property>
  <property> velocities/vg-fps </property>
  <property> fcs/elevon-left-pos-deg </property>
  <property> fcs/elevon-right-pos-deg </property>
  <property> fcs/throttle-pos-norm </property>
  <property> propulsion/engine[0]/propeller-rpm </property>
  <property> pullup/tether/engaged </property>
  <property> sensors/ax-mps2 </property>
  <property> sensors/theta-deg </property>
  <property> sensors/q-dps </property>
  <property> sensors/ias-mps </property>
  <property> pullup/stage </property>
  <property> pullup/done </property>
  <property> pullup/cmd/theta-deg </property>
  <property> pullup/elevator-cmd-deg </property>
  <property> pullup/aileron-cmd-deg </property>
  <property> pullup/throttle-cmd </property>
</output>
