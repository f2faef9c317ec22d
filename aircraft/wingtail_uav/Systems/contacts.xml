<?xml version="1.0" encoding="utf-8"?>
<!--
  When the structural contacts are evaluated (pullup-jsb).
  The four STRUCTURE contacts of the main file (nose, wing tips, tail; at most 0.7 m from the
  CG) are retractable: JSBSim skips a retracted contact's ground query, and a contact clear
  of the ground exerts no force, so retracting them far from the ground changes nothing but
  the cost of a step. They are down (gear/gear-pos-norm = 1) below 10 m above the ground
  (32.8 ft, read from the state the previous step left, more than a step of travel plus the
  contacts' reach) and up above.
-->
<system name="contacts">
  <channel name="ground proximity">
    <fcs_function name="pullup/contacts/down">
      <function>
        <lt> <property>position/h-agl-ft</property> <value>32.8</value> </lt>
      </function>
      <output>gear/gear-pos-norm</output>
    </fcs_function>
  </channel>
</system>
