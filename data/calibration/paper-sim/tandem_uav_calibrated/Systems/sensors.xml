<?xml version="1.0" encoding="utf-8"?>
<!--
  Sensed signals of the flight controller, in SI units and degrees (pullup-jsb).
  Written from the harness's signal table (harness/model/signals.py): edit the table, not this
  file. Each channel is the true value plus zero-mean Gaussian noise whose standard deviation is a
  property (sensors/noise/*, default 0). The noise draws come from the FDM's own random generator
  (seeded by simulation/randomseed), so a seed reproduces a run exactly.
  The first seven signals (imu, air data) are always computed. Their draws are made only while
  one of their standard deviations is above zero (sensors/noise/on); then every one of them
  draws, in channel order, whether its own deviation is zero or not, so a noisy run takes the
  same draws whichever of them carries noise. Without noise a channel is its true value, the
  value the noisy sum gives with a zero deviation (but for the sign of an exact zero).
  Every other signal is computed only while its switch sensors/on/NAME is 1 (the harness sets
  the switches of the signals a control law declares) and draws only while its own deviation
  is above zero, so without noise of its own it never moves the draws of the first seven.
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
  <property value="0"> sensors/noise/ay-sd-mps2 </property>
  <property value="0"> sensors/noise/r-sd-dps </property>
  <property value="0"> sensors/noise/psi-sd-deg </property>
  <property value="0"> sensors/noise/alpha-sd-deg </property>
  <property value="0"> sensors/noise/beta-sd-deg </property>
  <property value="0"> sensors/noise/tas-sd-mps </property>
  <property value="0"> sensors/noise/qbar-sd-pa </property>
  <property value="0"> sensors/noise/alt-sd-m </property>
  <property value="0"> sensors/noise/hagl-sd-m </property>
  <property value="0"> sensors/on/ay-mps2 </property>
  <property value="0"> sensors/on/r-dps </property>
  <property value="0"> sensors/on/psi-deg </property>
  <property value="0"> sensors/on/alpha-deg </property>
  <property value="0"> sensors/on/beta-deg </property>
  <property value="0"> sensors/on/tas-mps </property>
  <property value="0"> sensors/on/qbar-pa </property>
  <property value="0"> sensors/on/alt-m </property>
  <property value="0"> sensors/on/hagl-m </property>
  <property value="0"> sensors/on/elevator-deg </property>
  <property value="0"> sensors/on/aileron-deg </property>
  <property value="0"> sensors/on/throttle-norm </property>
  <property value="0"> sensors/on/qdot-dps2 </property>
  <property value="0"> sensors/on/elevator-lag-deg </property>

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
    <!-- ax_mps2: body-x specific force (accelerometer; hanging nose-down reads -9.81), m/s²; true value + zero-mean Gaussian noise -->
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
    <!-- az_mps2: body-z specific force (accelerometer; level flight reads -9.81), m/s²; true value + zero-mean Gaussian noise -->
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
    <!-- theta_deg: pitch angle θ, positive nose-up, deg; true value + zero-mean Gaussian noise -->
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
    <!-- phi_deg: roll angle φ, positive right wing down, deg; true value + zero-mean Gaussian noise -->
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
    <!-- q_dps: body pitch rate q (gyro), deg/s; true value + zero-mean Gaussian noise -->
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
    <!-- p_dps: body roll rate p (gyro), deg/s; true value + zero-mean Gaussian noise -->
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
    <!-- ias_mps: indicated (calibrated) airspeed V_I (pitot), m/s; true value + zero-mean Gaussian noise -->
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

  <channel name="ay_mps2" execute="sensors/on/ay-mps2">
    <!-- ay_mps2: body-y specific force (accelerometer), m/s²; true value + zero-mean Gaussian noise -->
    <fcs_function name="sensors/ay-mps2">
      <function>
        <ifthen>
          <gt> <property>sensors/noise/ay-sd-mps2</property> <value>0</value> </gt>
          <sum>
            <product> <property>accelerations/Ny</property> <value>9.80665</value> </product>
            <product> <property>sensors/noise/ay-sd-mps2</property> <random/> </product>
          </sum>
          <product> <property>accelerations/Ny</property> <value>9.80665</value> </product>
        </ifthen>
      </function>
    </fcs_function>
  </channel>

  <channel name="r_dps" execute="sensors/on/r-dps">
    <!-- r_dps: body yaw rate r (gyro), deg/s; true value + zero-mean Gaussian noise -->
    <fcs_function name="sensors/r-dps">
      <function>
        <ifthen>
          <gt> <property>sensors/noise/r-sd-dps</property> <value>0</value> </gt>
          <sum>
            <product> <property>velocities/r-rad_sec</property> <value>57.29577951308232</value> </product>
            <product> <property>sensors/noise/r-sd-dps</property> <random/> </product>
          </sum>
          <product> <property>velocities/r-rad_sec</property> <value>57.29577951308232</value> </product>
        </ifthen>
      </function>
    </fcs_function>
  </channel>

  <channel name="psi_deg" execute="sensors/on/psi-deg">
    <!-- psi_deg: heading ψ, true, deg; true value + zero-mean Gaussian noise -->
    <fcs_function name="sensors/psi-deg">
      <function>
        <ifthen>
          <gt> <property>sensors/noise/psi-sd-deg</property> <value>0</value> </gt>
          <sum>
            <property>attitude/psi-deg</property>
            <product> <property>sensors/noise/psi-sd-deg</property> <random/> </product>
          </sum>
          <property>attitude/psi-deg</property>
        </ifthen>
      </function>
    </fcs_function>
  </channel>

  <channel name="alpha_deg" execute="sensors/on/alpha-deg">
    <!-- alpha_deg: angle of attack α (vane), deg; true value + zero-mean Gaussian noise -->
    <fcs_function name="sensors/alpha-deg">
      <function>
        <ifthen>
          <gt> <property>sensors/noise/alpha-sd-deg</property> <value>0</value> </gt>
          <sum>
            <property>aero/alpha-deg</property>
            <product> <property>sensors/noise/alpha-sd-deg</property> <random/> </product>
          </sum>
          <property>aero/alpha-deg</property>
        </ifthen>
      </function>
    </fcs_function>
  </channel>

  <channel name="beta_deg" execute="sensors/on/beta-deg">
    <!-- beta_deg: sideslip β (vane), deg; true value + zero-mean Gaussian noise -->
    <fcs_function name="sensors/beta-deg">
      <function>
        <ifthen>
          <gt> <property>sensors/noise/beta-sd-deg</property> <value>0</value> </gt>
          <sum>
            <property>aero/beta-deg</property>
            <product> <property>sensors/noise/beta-sd-deg</property> <random/> </product>
          </sum>
          <property>aero/beta-deg</property>
        </ifthen>
      </function>
    </fcs_function>
  </channel>

  <channel name="tas_mps" execute="sensors/on/tas-mps">
    <!-- tas_mps: true airspeed, m/s; true value + zero-mean Gaussian noise -->
    <fcs_function name="sensors/tas-mps">
      <function>
        <ifthen>
          <gt> <property>sensors/noise/tas-sd-mps</property> <value>0</value> </gt>
          <sum>
            <product> <property>velocities/vt-fps</property> <value>0.3048</value> </product>
            <product> <property>sensors/noise/tas-sd-mps</property> <random/> </product>
          </sum>
          <product> <property>velocities/vt-fps</property> <value>0.3048</value> </product>
        </ifthen>
      </function>
    </fcs_function>
  </channel>

  <channel name="qbar_pa" execute="sensors/on/qbar-pa">
    <!-- qbar_pa: dynamic pressure (pitot-static), Pa; true value + zero-mean Gaussian noise -->
    <fcs_function name="sensors/qbar-pa">
      <function>
        <ifthen>
          <gt> <property>sensors/noise/qbar-sd-pa</property> <value>0</value> </gt>
          <sum>
            <product> <property>aero/qbar-psf</property> <value>47.88025898033584</value> </product>
            <product> <property>sensors/noise/qbar-sd-pa</property> <random/> </product>
          </sum>
          <product> <property>aero/qbar-psf</property> <value>47.88025898033584</value> </product>
        </ifthen>
      </function>
    </fcs_function>
  </channel>

  <channel name="alt_m" execute="sensors/on/alt-m">
    <!-- alt_m: altitude above sea level (barometer), m; true value + zero-mean Gaussian noise -->
    <fcs_function name="sensors/alt-m">
      <function>
        <ifthen>
          <gt> <property>sensors/noise/alt-sd-m</property> <value>0</value> </gt>
          <sum>
            <product> <property>position/h-sl-ft</property> <value>0.3048</value> </product>
            <product> <property>sensors/noise/alt-sd-m</property> <random/> </product>
          </sum>
          <product> <property>position/h-sl-ft</property> <value>0.3048</value> </product>
        </ifthen>
      </function>
    </fcs_function>
  </channel>

  <channel name="hagl_m" execute="sensors/on/hagl-m">
    <!-- hagl_m: height above ground (rangefinder), m; true value + zero-mean Gaussian noise -->
    <fcs_function name="sensors/hagl-m">
      <function>
        <ifthen>
          <gt> <property>sensors/noise/hagl-sd-m</property> <value>0</value> </gt>
          <sum>
            <product> <property>position/h-agl-ft</property> <value>0.3048</value> </product>
            <product> <property>sensors/noise/hagl-sd-m</property> <random/> </product>
          </sum>
          <product> <property>position/h-agl-ft</property> <value>0.3048</value> </product>
        </ifthen>
      </function>
    </fcs_function>
  </channel>

  <channel name="elevator_deg" execute="sensors/on/elevator-deg">
    <!-- elevator_deg: elevator position: the mean of the elevon deflections, positive trailing edge down, deg; true value (servo feedback) -->
    <fcs_function name="sensors/elevator-deg">
      <function>
        <product> <value>0.5</value> <sum> <property>fcs/elevon-left-pos-deg</property> <property>fcs/elevon-right-pos-deg</property> </sum> </product>
      </function>
    </fcs_function>
  </channel>

  <channel name="aileron_deg" execute="sensors/on/aileron-deg">
    <!-- aileron_deg: aileron position: half the left minus the right elevon deflection, positive rolls right, deg; true value (servo feedback) -->
    <fcs_function name="sensors/aileron-deg">
      <function>
        <product> <value>0.5</value> <difference> <property>fcs/elevon-left-pos-deg</property> <property>fcs/elevon-right-pos-deg</property> </difference> </product>
      </function>
    </fcs_function>
  </channel>

  <channel name="throttle_norm" execute="sensors/on/throttle-norm">
    <!-- throttle_norm: throttle position 0..1, 1; true value (ESC command) -->
    <fcs_function name="sensors/throttle-norm">
      <function>
        <property>fcs/throttle-pos-norm</property>
      </function>
    </fcs_function>
  </channel>

  <channel name="qdot_dps2" execute="sensors/on/qdot-dps2">
    <!-- sensed q through 1/(tau s + 1), deg/s -->
    <lag_filter name="sensors/filter/q-lag-dps">
      <input>sensors/q-dps</input>
      <c1>25</c1>
    </lag_filter>
    <!-- q-dot estimate (q - lag(q)) / tau = s/(tau s + 1) q, deg/s2 -->
    <fcs_function name="sensors/qdot-dps2">
      <function>
        <product> <difference> <property>sensors/q-dps</property> <property>sensors/filter/q-lag-dps</property> </difference> <value>25</value> </product>
      </function>
    </fcs_function>
  </channel>

  <channel name="elevator_lag_deg" execute="sensors/on/elevator-lag-deg">
    <!-- elevator position, deg -->
    <fcs_function name="sensors/filter/elevator-deg">
      <function>
        <product> <value>0.5</value> <sum> <property>fcs/elevon-left-pos-deg</property> <property>fcs/elevon-right-pos-deg</property> </sum> </product>
      </function>
    </fcs_function>
    <!-- elevator position through 1/(tau s + 1), deg -->
    <lag_filter name="sensors/elevator-lag-deg">
      <input>sensors/filter/elevator-deg</input>
      <c1>25</c1>
    </lag_filter>
  </channel>
</system>
