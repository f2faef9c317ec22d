<?xml version="1.0" encoding="utf-8"?>
<!--
  Tandem-wing air-deployed UAV of Zhang et al., Drones 2025, 9, 679 (pullup-jsb).
  Structural frame: x aft from the nose tip, y right, z up; SI units throughout (unit attributes).
  Generated parts: aerodynamics.xml and the metrics / mass_balance blocks come from
  scripts/generate_tables.py (see README.md beside this file); edit the generator, not the numbers.
-->
<fdm_config name="tandem_uav" version="2.0" release="BETA"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">

  <fileheader>
    <author>pullup-jsb developers</author>
    <filecreationdate>2026-12-13</filecreationdate>
    <version>0.1</version>
    <description>Tandem-wing 5.65 kg UAV with rear-wing elevons and a tail pusher propeller,
      dropped nose-down from a carrier (pullup-jsb).</description>
    <reference refID="Zhang2025" author="Zhang et al."
               title="Optimization Design and Flight Validation of Pull-Up Control for Air-Deployed UAVs Based on Improved NSGA-II"
               date="2025"/>
  </fileheader>

  <!-- BEGIN GENERATED metrics -->
  <metrics>
    <wingarea unit="M2"> 0.15142 </wingarea>
    <wingspan unit="M"> 1.357 </wingspan>
    <chord unit="M"> 0.0651552635 </chord>
    <location name="AERORP" unit="M"> <x> 0.354325258 </x> <y> 0 </y> <z> 0.00403893805 </z> </location>
    <location name="EYEPOINT" unit="M"> <x> 0.1 </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="VRP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>
  <!-- END GENERATED metrics -->

  <!-- BEGIN GENERATED mass_balance -->
  <mass_balance>
    <!-- Six equal point masses (+-a, +-b, +-c about the CG) carry ALL the mass and
         reproduce Ixx=0.1487827, Iyy=0.259230746, Izz=0.401387263 kg m2 (Ixz = 0,
         symmetric-distribution assumption). Scaling every
         inertia/pointmass-weight-lbs[i] by k scales mass and inertia by k. -->
    <ixx unit="KG*M2"> 0 </ixx>
    <iyy unit="KG*M2"> 0 </iyy>
    <izz unit="KG*M2"> 0 </izz>
    <emptywt unit="KG"> 0 </emptywt>
    <location name="CG" unit="M"> <x> 0.354325258 </x> <y> 0 </y> <z> 0.00403893805 </z> </location>
    <pointmass name="inertia-fwd"> <weight unit="KG"> 0.941666667 </weight>
      <location unit="M"> <x> -0.0143012205 </x> <y> 0 </y> <z> 0.00403893805 </z> </location> </pointmass>
    <pointmass name="inertia-aft"> <weight unit="KG"> 0.941666667 </weight>
      <location unit="M"> <x> 0.722951736 </x> <y> 0 </y> <z> 0.00403893805 </z> </location> </pointmass>
    <pointmass name="inertia-left"> <weight unit="KG"> 0.941666667 </weight>
      <location unit="M"> <x> 0.354325258 </x> <y> -0.277921752 </y> <z> 0.00403893805 </z> </location> </pointmass>
    <pointmass name="inertia-right"> <weight unit="KG"> 0.941666667 </weight>
      <location unit="M"> <x> 0.354325258 </x> <y> 0.277921752 </y> <z> 0.00403893805 </z> </location> </pointmass>
    <pointmass name="inertia-down"> <weight unit="KG"> 0.941666667 </weight>
      <location unit="M"> <x> 0.354325258 </x> <y> 0 </y> <z> -0.0379034462 </z> </location> </pointmass>
    <pointmass name="inertia-up"> <weight unit="KG"> 0.941666667 </weight>
      <location unit="M"> <x> 0.354325258 </x> <y> 0 </y> <z> 0.0459813223 </z> </location> </pointmass>
  </mass_balance>
  <!-- END GENERATED mass_balance -->

  <ground_reactions>
    <!-- Structural contact points only (nose, wing tips, tail): the model never lands wheels. -->
    <contact type="STRUCTURE" name="NOSE">
      <location unit="M"> <x> 0.0 </x> <y> 0 </y> <z> -0.04 </z> </location>
      <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 3000 </spring_coeff> <damping_coeff unit="N/M/SEC"> 150 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="LEFT_TIP">
      <location unit="M"> <x> 0.25 </x> <y> -0.68 </y> <z> 0 </z> </location>
      <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 3000 </spring_coeff> <damping_coeff unit="N/M/SEC"> 150 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="RIGHT_TIP">
      <location unit="M"> <x> 0.25 </x> <y> 0.68 </y> <z> 0 </z> </location>
      <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 3000 </spring_coeff> <damping_coeff unit="N/M/SEC"> 150 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="TAIL">
      <location unit="M"> <x> 0.828 </x> <y> 0 </y> <z> -0.04 </z> </location>
      <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 3000 </spring_coeff> <damping_coeff unit="N/M/SEC"> 150 </damping_coeff>
    </contact>
  </ground_reactions>

  <!-- BEGIN GENERATED external_reactions -->
  <external_reactions>
    <!-- The carrier's release fitting during the hang phase (Systems/tether.xml): the tether's
         pull at the fitting (LOCAL north, east, down) and the fitting's holding moment (BODY
         l, m, n). The system writes their components external_reactions/tether/x, y, z and
         external_reactions/tether-hold/l, m, n while the UAV hangs; their magnitude is
         pullup/tether/engaged, so both are zero once released. -->
    <force name="tether" frame="LOCAL">
      <function> <property>pullup/tether/engaged</property> </function>
      <location unit="M"> <x> 0.86 </x> <y> 0 </y> <z> 0 </z> </location>
      <direction> <x> 0 </x> <y> 0 </y> <z> -1 </z> </direction>
    </force>
    <moment name="tether-hold" frame="BODY">
      <function> <property>pullup/tether/engaged</property> </function>
      <direction> <x> 1 </x> <y> 0 </y> <z> 0 </z> </direction>
    </moment>
    <!-- Thrust perturbation and calibration: adds (pullup/scale/thrust x k - 1) times the
         thrust of engine 0 along body x, at its propeller, k the calibration factor
         pullup/calib/thrust while the propeller pushes and pullup/calib/windmill-drag while it
         brakes (Systems/calibration.xml): a scaled-thrust case needs no edit of the engine
         files, and at k = 1 the force is the perturbation's alone, bit for bit. -->
    <force name="thrust-scale" frame="BODY">
      <function>
        <product>
          <difference>
            <product>
              <property>pullup/scale/thrust</property>
              <ifthen>
                <lt> <property>propulsion/engine[0]/thrust-lbs</property> <value>0</value> </lt>
                <property>pullup/calib/windmill-drag</property>
                <property>pullup/calib/thrust</property>
              </ifthen>
            </product>
            <value>1</value>
          </difference>
          <property>propulsion/engine[0]/thrust-lbs</property>
        </product>
      </function>
      <location unit="M"> <x> 0.86 </x> <y> 0 </y> <z> 0 </z> </location>
      <direction> <x> 1 </x> <y> 0 </y> <z> 0 </z> </direction>
    </force>
  </external_reactions>
  <!-- END GENERATED external_reactions -->

  <!-- BEGIN propulsion -->
  <!-- Electric pusher: Torcster A4130/8-360 brushless motor (Engines/a4130_360kv.xml) driving an
       APC 14x8.5E (Engines/apc_14x8.5e.xml, generated by scripts/tables/propeller.py). The disk
       sits at x = 0.86 m, just behind the fuselage end (0.828 m), where the tether and the
       thrust-scale force act; thrust along +x body (forward). No tank: JSBSim's
       brushless_dc_motor ignores fuel (the engine is always "running"). Zero throttle in JSBSim
       shorts the coil (strong braking); README.md, Propulsion, says what the FCS must do. -->
  <propulsion>
    <engine file="a4130_360kv">
      <thruster file="apc_14x8.5e">
        <location unit="M"> <x> 0.86 </x> <y> 0 </y> <z> 0 </z> </location>
        <orient unit="DEG"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </orient>
        <sense> 1 </sense>
      </thruster>
    </engine>
  </propulsion>
  <!-- END propulsion -->

  <system file="perturbation"/>
  <system file="calibration"/>
  <system file="tether"/>
  <system file="sensors"/>
  <system file="elevons"/>
  <system file="esc"/>

  <aerodynamics file="aerodynamics"/>

</fdm_config>
