<?xml version="1.0" encoding="utf-8"?>
<!--
  Electronic speed controller at zero throttle (pullup-jsb).
  JSBSim's brushless_dc_motor at throttle 0 shorts the coil, a strong regenerative brake that
  stops the propeller within 0.5 s of release (and a stopped JSBSim propeller has no drag).
  A real ESC at zero throttle switches its bridge off: the motor freewheels until the back-EMF
  exceeds the pack voltage, when the FET body diodes rectify into the pack and brake.
  Modelled by driving the motor at its own back-EMF plus the no-load drop (I = I0, no shaft
  torque), clamped at the pack voltage: pos = min((rpm/Kv + I0*R)/Vmax, 1), with the motor's
  Kv = 360 rpm/V, I0*R = 1.5 A * 0.063 ohm, Vmax = 22.2 V (Engines/a4130_360kv.xml).
  Above zero throttle JSBSim's voltage model stands (an active-freewheeling ESC).
-->
<system name="esc">
  <channel name="esc">
    <!-- One function: the throttle command while above zero, else the freewheel drive (the
         back-EMF formula is evaluated only then). -->
    <fcs_function name="fcs/esc-throttle-norm">
      <function>
        <ifthen>
          <le> <property>fcs/throttle-cmd-norm</property> <value>0</value> </le>
          <min>
            <value>1</value>
            <quotient>
              <sum>
                <quotient>
                  <property>propulsion/engine[0]/propeller-rpm</property>
                  <value>360</value>
                </quotient>
                <value>0.0945</value>
              </sum>
              <value>22.2</value>
            </quotient>
          </min>
          <property>fcs/throttle-cmd-norm</property>
        </ifthen>
      </function>
      <output>fcs/throttle-pos-norm</output>
    </fcs_function>
  </channel>
</system>
