<?xml version="1.0" encoding="utf-8"?>
<!--
  The carrier's release fitting during the hang phase (pullup-jsb), on while
  pullup/tether/engaged = 1 (the harness sets it; 0 = released, the default).
  The UAV hangs by its propeller nut (the tether force of the main file acts there) and the
  fitting holds it at the release attitude pullup/tether/theta-rad, phi-rad, so that a perturbed
  release attitude (docs/design.md §3.4: -108 / -72 deg) is what the UAV has at release:
  - force: standard weight plus a critically damped vertical spring (omega 10 rad/s) to the
    anchor altitude pullup/tether/anchor-alt-ft, and a horizontal damper against drift in wind;
  - moment: I * (omega^2 * (g_hold x g) - 2 omega * rate), omega = 20 rad/s, critically damped,
    where g and g_hold are the unit gravity vectors in body axes now and at the hold attitude,
    plus the exact cancellation of the tether force's moment about the CG (so the hold does
    not sag); the heading about the vertical is only damped.
  The channel writes the force's LOCAL components into external_reactions/tether/x, y, z and
  the moment's body components into external_reactions/tether-hold/l, m, n: one force and one
  moment of the main file, whose magnitude is pullup/tether/engaged (zero once released, when
  this channel no longer runs).
  All inputs are state current at the start of a step, so a reset instance flies as a fresh one.
-->
<system name="tether">
  <property value="0"> pullup/tether/engaged </property>
  <property value="0"> pullup/tether/anchor-alt-ft </property>
  <property value="-1.5707963267948966"> pullup/tether/theta-rad </property>
  <property value="0"> pullup/tether/phi-rad </property>

  <channel name="release fitting" execute="pullup/tether/engaged">
    <fcs_function name="pullup/tether/g-x">
      <function> <product> <value>-1</value> <sin><property>attitude/theta-rad</property></sin> </product> </function>
    </fcs_function>
    <fcs_function name="pullup/tether/g-y">
      <function> <product> <sin><property>attitude/phi-rad</property></sin> <cos><property>attitude/theta-rad</property></cos> </product> </function>
    </fcs_function>
    <fcs_function name="pullup/tether/g-z">
      <function> <product> <cos><property>attitude/phi-rad</property></cos> <cos><property>attitude/theta-rad</property></cos> </product> </function>
    </fcs_function>
    <fcs_function name="pullup/tether/g-hold-x">
      <function> <product> <value>-1</value> <sin><property>pullup/tether/theta-rad</property></sin> </product> </function>
    </fcs_function>
    <fcs_function name="pullup/tether/g-hold-y">
      <function> <product> <sin><property>pullup/tether/phi-rad</property></sin> <cos><property>pullup/tether/theta-rad</property></cos> </product> </function>
    </fcs_function>
    <fcs_function name="pullup/tether/g-hold-z">
      <function> <product> <cos><property>pullup/tether/phi-rad</property></cos> <cos><property>pullup/tether/theta-rad</property></cos> </product> </function>
    </fcs_function>
    <fcs_function name="pullup/tether/arm-x">
      <function> <quotient> <difference> <property>inertia/cg-x-in</property> <property>external_reactions/tether/location-x-in</property> </difference> <value>12</value> </quotient> </function>
    </fcs_function>
    <fcs_function name="pullup/tether/arm-y">
      <function> <quotient> <difference> <property>external_reactions/tether/location-y-in</property> <property>inertia/cg-y-in</property> </difference> <value>12</value> </quotient> </function>
    </fcs_function>
    <fcs_function name="pullup/tether/arm-z">
      <function> <quotient> <difference> <property>inertia/cg-z-in</property> <property>external_reactions/tether/location-z-in</property> </difference> <value>12</value> </quotient> </function>
    </fcs_function>
    <!-- Horizontal hold of the fitting, lbf (LOCAL north and east): damps the drift of the
         hanging UAV in a wind (20 /s, scaled by the mass). -->
    <fcs_function name="pullup/tether/force-north-lbs">
      <function>
        <product> <value>-20</value> <property>inertia/mass-slugs</property> <property>velocities/v-north-fps</property> </product>
      </function>
      <output>external_reactions/tether/x</output>
    </fcs_function>
    <fcs_function name="pullup/tether/force-east-lbs">
      <function>
        <product> <value>-20</value> <property>inertia/mass-slugs</property> <property>velocities/v-east-fps</property> </product>
      </function>
      <output>external_reactions/tether/y</output>
    </fcs_function>
    <!-- Pull of the tether, lbf: the standard weight plus a critically damped spring
         (omega = 10 rad/s) that holds the CG at pullup/tether/anchor-alt-ft. -->
    <fcs_function name="pullup/tether/force-lbs">
      <function>
        <product>
          <property>pullup/tether/engaged</property>
          <property>inertia/mass-slugs</property>
          <max>
            <value>0</value>
            <sum>
              <value>32.174049</value>
              <product> <value>100</value>
                <difference> <property>pullup/tether/anchor-alt-ft</property> <property>position/h-sl-ft</property> </difference>
              </product>
              <product> <value>-20</value> <property>velocities/h-dot-fps</property> </product>
            </sum>
          </max>
        </product>
      </function>
    </fcs_function>
    <pure_gain name="pullup/tether/force-down-lbs">
      <input>pullup/tether/force-lbs</input>
      <gain>-1</gain>
      <output>external_reactions/tether/z</output>
    </pure_gain>
    <!-- Holding moment about body x, lbf ft: stiffness and damping scaled by the inertia,
         plus the cancellation of the tether's own moment T (arm x g). -->
    <fcs_function name="pullup/tether/moment-x-lbsft">
      <function>
        <product>
          <property>pullup/tether/engaged</property>
          <sum>
            <product>
              <property>inertia/ixx-slugs_ft2</property>
              <sum>
                <product> <value>400</value>
                  <difference>
            <product> <property>pullup/tether/g-hold-y</property> <property>pullup/tether/g-z</property> </product>
            <product> <property>pullup/tether/g-hold-z</property> <property>pullup/tether/g-y</property> </product>
          </difference>
                </product>
                <product> <value>-40</value> <property>velocities/p-rad_sec</property> </product>
              </sum>
            </product>
            <product>
              <property>pullup/tether/force-lbs</property>
              <difference>
            <product> <property>pullup/tether/arm-y</property> <property>pullup/tether/g-z</property> </product>
            <product> <property>pullup/tether/arm-z</property> <property>pullup/tether/g-y</property> </product>
          </difference>
            </product>
          </sum>
        </product>
      </function>
      <output>external_reactions/tether-hold/l</output>
    </fcs_function>
    <!-- Holding moment about body y, lbf ft: stiffness and damping scaled by the inertia,
         plus the cancellation of the tether's own moment T (arm x g). -->
    <fcs_function name="pullup/tether/moment-y-lbsft">
      <function>
        <product>
          <property>pullup/tether/engaged</property>
          <sum>
            <product>
              <property>inertia/iyy-slugs_ft2</property>
              <sum>
                <product> <value>400</value>
                  <difference>
            <product> <property>pullup/tether/g-hold-z</property> <property>pullup/tether/g-x</property> </product>
            <product> <property>pullup/tether/g-hold-x</property> <property>pullup/tether/g-z</property> </product>
          </difference>
                </product>
                <product> <value>-40</value> <property>velocities/q-rad_sec</property> </product>
              </sum>
            </product>
            <product>
              <property>pullup/tether/force-lbs</property>
              <difference>
            <product> <property>pullup/tether/arm-z</property> <property>pullup/tether/g-x</property> </product>
            <product> <property>pullup/tether/arm-x</property> <property>pullup/tether/g-z</property> </product>
          </difference>
            </product>
          </sum>
        </product>
      </function>
      <output>external_reactions/tether-hold/m</output>
    </fcs_function>
    <!-- Holding moment about body z, lbf ft: stiffness and damping scaled by the inertia,
         plus the cancellation of the tether's own moment T (arm x g). -->
    <fcs_function name="pullup/tether/moment-z-lbsft">
      <function>
        <product>
          <property>pullup/tether/engaged</property>
          <sum>
            <product>
              <property>inertia/izz-slugs_ft2</property>
              <sum>
                <product> <value>400</value>
                  <difference>
            <product> <property>pullup/tether/g-hold-x</property> <property>pullup/tether/g-y</property> </product>
            <product> <property>pullup/tether/g-hold-y</property> <property>pullup/tether/g-x</property> </product>
          </difference>
                </product>
                <product> <value>-40</value> <property>velocities/r-rad_sec</property> </product>
              </sum>
            </product>
            <product>
              <property>pullup/tether/force-lbs</property>
              <difference>
            <product> <property>pullup/tether/arm-x</property> <property>pullup/tether/g-y</property> </product>
            <product> <property>pullup/tether/arm-y</property> <property>pullup/tether/g-x</property> </product>
          </difference>
            </product>
          </sum>
        </product>
      </function>
      <output>external_reactions/tether-hold/n</output>
    </fcs_function>
  </channel>
</system>
