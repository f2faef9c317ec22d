<?xml version="1.0" encoding="utf-8"?>
<!--
  Control-surface servos (pullup-jsb): servo dead zone, servo dynamics and limits of each
  control surface.
  Inputs are JSBSim's standard pilot commands with JSBSim's signs:
    fcs/elevator-cmd-norm  +1 = 30 deg trailing edge down on both elevons (pitches nose down)
    fcs/aileron-cmd-norm   +1 = left elevon 30 deg down, right 30 deg up (rolls right)
  plus the trims fcs/pitch-trim-cmd-norm and fcs/roll-trim-cmd-norm.
  Outputs: fcs/aileron-pos-deg / -rad, fcs/elevator-pos-deg / -rad, positive trailing edge down
  (fcs/aileron-pos-deg: left trailing edge down, right up). The harness logs fcs/elevon-left-pos-deg and fcs/elevon-right-pos-deg: here the
  equivalent elevons, elevator +- aileron (paper Eq. 10 with JSBSim's aileron sign).
-->
<system name="elevons">
  <!-- Servo dead-zone total width, deg (nominal 0.5 deg; the perturbation cases scale it). -->
  <property value="0.5"> pullup/servo/deadzone-deg </property>

  <channel name="pilot commands">
    <summer name="fcs/pitch-sum-norm">
      <input>fcs/elevator-cmd-norm</input>
      <input>fcs/pitch-trim-cmd-norm</input>
      <clipto> <min>-1</min> <max>1</max> </clipto>
    </summer>
    <pure_gain name="fcs/elevator-cmd-deg">
      <input>fcs/pitch-sum-norm</input>
      <gain>30</gain>
    </pure_gain>
    <summer name="fcs/roll-sum-norm">
      <input>fcs/aileron-cmd-norm</input>
      <input>fcs/roll-trim-cmd-norm</input>
      <clipto> <min>-1</min> <max>1</max> </clipto>
    </summer>
    <pure_gain name="fcs/aileron-cmd-deg">
      <input>fcs/roll-sum-norm</input>
      <gain>30</gain>
    </pure_gain>
  </channel>

  <channel name="aileron">
    <!-- Aileron command = the aileron command, deg. -->
    <summer name="fcs/aileron-cmd-deg">
      <input>fcs/aileron-cmd-deg</input>
      <clipto> <min>-30</min> <max>30</max> </clipto>
    </summer>
    <!-- Servo dead zone of total width pullup/servo/deadzone-deg. -->
    <deadband name="fcs/aileron-deadzone-deg">
      <input>fcs/aileron-cmd-deg</input>
      <width>pullup/servo/deadzone-deg</width>
    </deadband>
    <!-- Servo dynamics: second order, wn = 40 rad/s, zeta = 0.7 (docs/design.md §3.1, paper Fig. 2). -->
    <second_order_filter name="fcs/aileron-servo-deg">
      <input>fcs/aileron-deadzone-deg</input>
      <c1>0</c1> <c2>0</c2> <c3>1600</c3>
      <c4>1</c4> <c5>56</c5> <c6>1600</c6>
    </second_order_filter>
    <!-- Horn travel: 400 deg/s rate limit, +/-30 deg stops. -->
    <actuator name="fcs/aileron-actuator">
      <input>fcs/aileron-servo-deg</input>
      <rate_limit>400</rate_limit>
      <clipto> <min>-30</min> <max>30</max> </clipto>
      <output>fcs/aileron-pos-deg</output>
    </actuator>
    <pure_gain name="fcs/aileron-pos-rad">
      <input>fcs/aileron-pos-deg</input>
      <gain>0.017453292519943295</gain>
    </pure_gain>
  </channel>

  <channel name="elevator">
    <!-- Elevator command = the elevator command, deg. -->
    <summer name="fcs/elevator-cmd-deg">
      <input>fcs/elevator-cmd-deg</input>
      <clipto> <min>-30</min> <max>30</max> </clipto>
    </summer>
    <!-- Servo dead zone of total width pullup/servo/deadzone-deg. -->
    <deadband name="fcs/elevator-deadzone-deg">
      <input>fcs/elevator-cmd-deg</input>
      <width>pullup/servo/deadzone-deg</width>
    </deadband>
    <!-- Servo dynamics: second order, wn = 40 rad/s, zeta = 0.7 (docs/design.md §3.1, paper Fig. 2). -->
    <second_order_filter name="fcs/elevator-servo-deg">
      <input>fcs/elevator-deadzone-deg</input>
      <c1>0</c1> <c2>0</c2> <c3>1600</c3>
      <c4>1</c4> <c5>56</c5> <c6>1600</c6>
    </second_order_filter>
    <!-- Horn travel: 400 deg/s rate limit, +/-30 deg stops. -->
    <actuator name="fcs/elevator-actuator">
      <input>fcs/elevator-servo-deg</input>
      <rate_limit>400</rate_limit>
      <clipto> <min>-30</min> <max>30</max> </clipto>
      <output>fcs/elevator-pos-deg</output>
    </actuator>
    <pure_gain name="fcs/elevator-pos-rad">
      <input>fcs/elevator-pos-deg</input>
      <gain>0.017453292519943295</gain>
    </pure_gain>
  </channel>

  <channel name="equivalent elevons">
    <!-- The harness's logged surface deflections: elevator + aileron (left), elevator -
         aileron (right), deg, as an elevon pair would deflect. -->
    <summer name="fcs/elevon-left-pos-deg">
      <input>fcs/elevator-pos-deg</input>
      <input>fcs/aileron-pos-deg</input>
    </summer>
    <summer name="fcs/elevon-right-pos-deg">
      <input>fcs/elevator-pos-deg</input>
      <input>-fcs/aileron-pos-deg</input>
    </summer>
  </channel>
</system>
