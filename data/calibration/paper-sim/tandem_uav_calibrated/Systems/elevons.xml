<?xml version="1.0" encoding="utf-8"?>
<!--
  Elevons of the rear wing: mixer, servo dead zone, servo dynamics and limits (pullup-jsb).
  Inputs are JSBSim's standard pilot commands with JSBSim's signs:
    fcs/elevator-cmd-norm  +1 = 30 deg trailing edge down on both elevons (pitches nose down)
    fcs/aileron-cmd-norm   +1 = left elevon 30 deg down, right 30 deg up (rolls right)
  plus the trims fcs/pitch-trim-cmd-norm and fcs/roll-trim-cmd-norm.
  Outputs: fcs/elevon-left-pos-deg / -rad and fcs/elevon-right-pos-deg / -rad, positive
  trailing edge down. The paper's Eq. 10 (dl = de - da, dr = de + da) holds with its aileron
  sign reversed from JSBSim's: da_paper = -da_JSBSim.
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

  <channel name="left elevon">
    <!-- Mixer (paper Eq. 10 with JSBSim's aileron sign): left = elevator + aileron, deg. -->
    <summer name="fcs/elevon-left-cmd-deg">
      <input>fcs/elevator-cmd-deg</input>
      <input>fcs/aileron-cmd-deg</input>
      <clipto> <min>-30</min> <max>30</max> </clipto>
    </summer>
    <!-- Servo dead zone of total width pullup/servo/deadzone-deg. -->
    <deadband name="fcs/elevon-left-deadzone-deg">
      <input>fcs/elevon-left-cmd-deg</input>
      <width>pullup/servo/deadzone-deg</width>
    </deadband>
    <!-- Servo dynamics: second order, wn = 40 rad/s, zeta = 0.7 (docs/design.md §3.1, paper Fig. 2). -->
    <second_order_filter name="fcs/elevon-left-servo-deg">
      <input>fcs/elevon-left-deadzone-deg</input>
      <c1>0</c1> <c2>0</c2> <c3>1600</c3>
      <c4>1</c4> <c5>56</c5> <c6>1600</c6>
    </second_order_filter>
    <!-- Horn travel: 400 deg/s rate limit, +/-30 deg stops. -->
    <actuator name="fcs/elevon-left-actuator">
      <input>fcs/elevon-left-servo-deg</input>
      <rate_limit>400</rate_limit>
      <clipto> <min>-30</min> <max>30</max> </clipto>
      <output>fcs/elevon-left-pos-deg</output>
    </actuator>
    <pure_gain name="fcs/elevon-left-pos-rad">
      <input>fcs/elevon-left-pos-deg</input>
      <gain>0.017453292519943295</gain>
    </pure_gain>
  </channel>

  <channel name="right elevon">
    <!-- Mixer (paper Eq. 10 with JSBSim's aileron sign): right = elevator - aileron, deg. -->
    <summer name="fcs/elevon-right-cmd-deg">
      <input>fcs/elevator-cmd-deg</input>
      <input>-fcs/aileron-cmd-deg</input>
      <clipto> <min>-30</min> <max>30</max> </clipto>
    </summer>
    <!-- Servo dead zone of total width pullup/servo/deadzone-deg. -->
    <deadband name="fcs/elevon-right-deadzone-deg">
      <input>fcs/elevon-right-cmd-deg</input>
      <width>pullup/servo/deadzone-deg</width>
    </deadband>
    <!-- Servo dynamics: second order, wn = 40 rad/s, zeta = 0.7 (docs/design.md §3.1, paper Fig. 2). -->
    <second_order_filter name="fcs/elevon-right-servo-deg">
      <input>fcs/elevon-right-deadzone-deg</input>
      <c1>0</c1> <c2>0</c2> <c3>1600</c3>
      <c4>1</c4> <c5>56</c5> <c6>1600</c6>
    </second_order_filter>
    <!-- Horn travel: 400 deg/s rate limit, +/-30 deg stops. -->
    <actuator name="fcs/elevon-right-actuator">
      <input>fcs/elevon-right-servo-deg</input>
      <rate_limit>400</rate_limit>
      <clipto> <min>-30</min> <max>30</max> </clipto>
      <output>fcs/elevon-right-pos-deg</output>
    </actuator>
    <pure_gain name="fcs/elevon-right-pos-rad">
      <input>fcs/elevon-right-pos-deg</input>
      <gain>0.017453292519943295</gain>
    </pure_gain>
  </channel>
</system>
