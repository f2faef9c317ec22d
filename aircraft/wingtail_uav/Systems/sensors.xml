<?xml version="1.0" encoding="utf-8"?>
<!--
  Sensed signals of the flight controller, in SI units and degrees (pullup-jsb).
  Each channel is the true value plus zero-mean Gaussian noise whose standard deviation is a
  property (sensors/noise/*, default 0). The noise draws come from the FDM's own random generator
  (seeded by simulation/randomseed), so a seed reproduces a run exactly. The draws are made
  only while some standard deviation is above zero (sensors/noise/on); then every channel
  draws, in channel order, whether its own deviation is zero or not, so a noisy run takes the
  same draws whichever channels carry noise. Without noise a channel is its true value, the
  value the noisy sum gives with a zero deviation (but for the sign of an exact zero).
  Accelerations are body-axis specific forces at the CG (accelerometer readings: hanging nose-down
  reads ax = -9.81 m/s2, level flight reads az = -9.81 m/s2).
-->
<system name="sensors">
  <property value="0"> sensors/noise/ax-sd-mps2 </property>
  <property value="0"> sensors/noise/az-sd-mps2 </property>
  <property value="0"> sensors/noise/theta-sd-deg </property>
  <property value="0"> sensors/noise/phi-sd-deg </property>
  <property value="0"> sensors/noise/q-sd-dps </property>
  <property value="0"> sensors/noise/p-sd-dps </property>
  <property value="0"> sensors/noise/ias-sd-mps </property>

  <channel name="noise switch">
    <fcs_function name="sensors/noise/on">
      <function>
        <gt>
          <sum>
            <property>sensors/noise/ax-sd-mps2</property>
            <property>sensors/noise/az-sd-mps2</property>
            <property>sensors/noise/theta-sd-deg</property>
            <property>sensors/noise/phi-sd-deg</property>
            <property>sensors/noise/q-sd-dps</property>
            <property>sensors/noise/p-sd-dps</property>
            <property>sensors/noise/ias-sd-mps</property>
          </sum>
          <value>0</value>
        </gt>
      </function>
    </fcs_function>
  </channel>

  <channel name="imu">
    <fcs_function name="sensors/ax-mps2">
      <function>
        <ifthen>
          <property>sensors/noise/on</property>
          <sum>
            <product> <property>accelerations/Nx</property> <value>9.80665</value> </product>
            <product> <property>sensors/noise/ax-sd-mps2</property> <random/> </product>
          </sum>
          <product> <property>accelerations/Nx</property> <value>9.80665</value> </product>
        </ifthen>
      </function>
    </fcs_function>
    <fcs_function name="sensors/az-mps2">
      <function>
        <ifthen>
          <property>sensors/noise/on</property>
          <sum>
            <product> <property>accelerations/Nz</property> <value>-9.80665</value> </product>
            <product> <property>sensors/noise/az-sd-mps2</property> <random/> </product>
          </sum>
          <product> <property>accelerations/Nz</property> <value>-9.80665</value> </product>
        </ifthen>
      </function>
    </fcs_function>
    <fcs_function name="sensors/theta-deg">
      <function>
        <ifthen>
          <property>sensors/noise/on</property>
          <sum>
            <property>attitude/theta-deg</property>
            <product> <property>sensors/noise/theta-sd-deg</property> <random/> </product>
          </sum>
          <property>attitude/theta-deg</property>
        </ifthen>
      </function>
    </fcs_function>
    <fcs_function name="sensors/phi-deg">
      <function>
        <ifthen>
          <property>sensors/noise/on</property>
          <sum>
            <property>attitude/phi-deg</property>
            <product> <property>sensors/noise/phi-sd-deg</property> <random/> </product>
          </sum>
          <property>attitude/phi-deg</property>
        </ifthen>
      </function>
    </fcs_function>
    <fcs_function name="sensors/q-dps">
      <function>
        <ifthen>
          <property>sensors/noise/on</property>
          <sum>
            <product> <property>velocities/q-rad_sec</property> <value>57.29577951308232</value> </product>
            <product> <property>sensors/noise/q-sd-dps</property> <random/> </product>
          </sum>
          <product> <property>velocities/q-rad_sec</property> <value>57.29577951308232</value> </product>
        </ifthen>
      </function>
    </fcs_function>
    <fcs_function name="sensors/p-dps">
      <function>
        <ifthen>
          <property>sensors/noise/on</property>
          <sum>
            <product> <property>velocities/p-rad_sec</property> <value>57.29577951308232</value> </product>
            <product> <property>sensors/noise/p-sd-dps</property> <random/> </product>
          </sum>
          <product> <property>velocities/p-rad_sec</property> <value>57.29577951308232</value> </product>
        </ifthen>
      </function>
    </fcs_function>
  </channel>

  <channel name="air data">
    <!-- Indicated (calibrated) airspeed: JSBSim's vc, ft/s converted to m/s. -->
    <fcs_function name="sensors/ias-mps">
      <function>
        <ifthen>
          <property>sensors/noise/on</property>
          <sum>
            <product> <property>velocities/vc-fps</property> <value>0.3048</value> </product>
            <product> <property>sensors/noise/ias-sd-mps</property> <random/> </product>
          </sum>
          <product> <property>velocities/vc-fps</property> <value>0.3048</value> </product>
        </ifthen>
      </function>
    </fcs_function>
  </channel>
</system>
