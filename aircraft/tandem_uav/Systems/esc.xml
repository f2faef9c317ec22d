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
    <fcs_function name="fcs/esc-freewheel-norm">
      <function>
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
      </function>
    </fcs_function>
    <switch name="fcs/esc-throttle-norm">
      <default value="fcs/throttle-cmd-norm"/>
      <test value="fcs/esc-freewheel-norm">
        fcs/throttle-cmd-norm le 0
      </test>
      <output>fcs/throttle-pos-norm</output>
    </switch>
  </channel>
</system>
