<!--
  HyQ (IIT) for quadstep, paper-era numbers (example-robot-data hyq_no_sensors.urdf / dwl
  sample, lower leg 0.346 m). Facts: /work/shared/reference/hyq-and-authors-parameters.md §4.

  Frames follow the URDF joint frames (every joint rotates about its local z), so the CoMs and
  inertias of the fact sheet are used as written, in the link frames; eulerseq="XYZ" makes
  euler="r p y" mean the URDF's fixed-axis roll-pitch-yaw.

  Robot only, no floor: the simulation splices terrain geoms (group 0, contype/conaffinity 1)
  into the single worldbody element below (the literal opening tag appears once in this
  file, so a string search finds it; keep it that way).

  qpos = [base pos (3), base quat w x y z (4), 12 joints LF, RF, LH, RH x HAA, HFE, KFE].
  Total mass 86.756 kg (trunk 60.96 + 4 x 6.449).
-->
<mujoco model="hyq">
  <compiler angle="radian" eulerseq="XYZ" inertiafromgeom="false"/>

  <!--
    Contact and integration, chosen for stable point-foot contact at 1 kHz:
    - timestep 0.001: the paper's joint PD / torque loop rate.
    - cone="elliptic" with impratio="100": MuJoCo's regularized soft contact lets a loaded
      foot creep even inside the friction cone; a high friction-to-normal impedance ratio makes
      friction nearly hard, as the MuJoCo Menagerie quadrupeds do (go1.xml). impratio exists
      and works with the elliptic cone in 2.2.2.
    - integrator Euler (semi-implicit): it already integrates joint damping implicitly, which
      is all the velocity-dependent passive force this model has; "implicit" costs more per
      step in 2.2.2 for no gain here.
    - noslip_iterations="10": a post-pass that makes friction hard inside the cone (forces
      still bounded by mu). Measured standing on a PD (kp 300): foot creep 4 mm/s with the
      elliptic cone at impratio 1, 6 mm/s pyramidal, ~60 um/s at impratio 100, 0 with noslip;
      step time unchanged (~15 us).
    - solver Newton (default): exact enough for the elliptic cone at few iterations.
  -->
  <option timestep="0.001" cone="elliptic" impratio="100" noslip_iterations="10"
          integrator="Euler" solver="Newton" iterations="50" tolerance="1e-10"/>

  <!-- Contacts against stepped terrain (many boxes) can exceed the small default buffers. -->
  <size njmax="1500" nconmax="300"/>

  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <!-- The controller enforces this (MuJoCo has no joint velocity limit): 12 rad/s, all joints. -->
  <custom>
    <numeric name="joint_velocity_limit" data="12"/>
  </custom>

  <default>
    <!--
      Joint dynamics from the fact sheet (damping 0.1, friction 0). armature 0.01 kg m^2 stands
      for the actuators' moving parts and keeps the explicit integration of the controller's
      joint PD (stiff kd on light distal links, dt = 1 ms) well inside its stability margin; it
      is small next to the link inertias seen at the joints (>= ~0.03 kg m^2). RobotModel reads
      the same file, so M(q) includes it.
    -->
    <joint type="hinge" axis="0 0 1" limited="true" damping="0.1" armature="0.01" frictionloss="0"/>
    <!-- Torque actuators for the torque WBC (not position servos): 150 N m on every joint. -->
    <motor ctrllimited="true" ctrlrange="-150 150" gear="1"/>
    <!--
      Robot geoms: group 2 (the depth sensor's ray mask excludes it); contype 2 / conaffinity 1
      so they touch the terrain (contype/conaffinity 1) but never each other. Friction 0.7.
    -->
    <geom group="2" contype="2" conaffinity="1" condim="3" friction="0.7 0.005 0.0001"
          solref="0.02 1" solimp="0.9 0.95 0.001"/>
    <default class="visual">
      <geom contype="0" conaffinity="0" rgba="0.35 0.35 0.4 1"/>
    </default>
    <!--
      Feet: stiffer than the default contact (time constant 5 ms = 5 timesteps, above the
      2-timestep minimum that keeps the contact spring resolvable), critically damped, so a
      loaded foot sinks only a fraction of a millimetre and does not bounce.
      Friction 0.05, below any terrain's: MuJoCo gives a contact the larger of its two geoms'
      frictions, so a foot's contact takes the terrain's coefficient (per terrain and per element,
      terrains/*.yaml `friction`: an icy patch is one); contact priority would do the same but also
      replace the foot's solver parameters with the terrain geom's.
    -->
    <default class="foot">
      <geom type="sphere" size="0.02175" condim="3" friction="0.05 0.005 0.0001"
            solref="0.005 1" solimp="0.95 0.99 0.001" rgba="0.1 0.1 0.1 1"/>
    </default>
    <!-- Shins can hit stair edges: a capsule r 0.02 along the lower leg, stopped short of the
         foot sphere so that a standing foot makes one contact, not two. -->
    <default class="shin">
      <geom type="capsule" size="0.02" fromto="0 0 0 0.30 0 0" rgba="0.6 0.6 0.65 1"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" directional="true" pos="0 0 5" dir="-0.3 0.2 -1" diffuse="0.8 0.8 0.8"
           specular="0.1 0.1 0.1" castshadow="true"/>

    <body name="trunk" pos="0 0 0.59925">
      <freejoint name="base"/>
      <inertial pos="0.056 0.0215 0.00358" mass="60.96"
                fullinertia="1.5725937 8.5015928 9.1954911 0.028375 -0.203139 -0.004462"/>
      <!-- About 1.0 x 0.36 x 0.2 m, between the hips (HAA at y = +-0.207): detects falls. -->
      <geom name="trunk" type="box" size="0.5 0.18 0.1" rgba="0.75 0.75 0.8 1"/>
      <site name="imu" pos="0 0 0"/>

      <!-- ===== LF: HAA axis along -x of the trunk (URDF rpy 0 pi/2 pi) ===== -->
      <body name="lf_hipassembly" pos="0.3735 0.207 0" euler="0 1.5707963267948966 3.141592653589793">
        <joint name="lf_haa_joint" range="-1.2217305 0.4363323"/>
        <inertial pos="0.04263 0 0.16931" mass="2.93"
                  fullinertia="0.05071 0.05486 0.00571 -4e-05 -0.00159 -5e-05"/>
        <geom class="visual" type="capsule" size="0.045" fromto="0 0 0 0.08 0 0"/>
        <body name="lf_upperleg" pos="0.08 0 0" euler="1.5707963267948966 0 0">
          <joint name="lf_hfe_joint" range="-0.8726646 1.2217305"/>
          <inertial pos="0.15074 -0.02625 0" mass="2.638"
                    fullinertia="0.00368 0.02719 0.02811 -0.00302 0.0001 2e-05"/>
          <geom class="visual" type="capsule" size="0.035" fromto="0 0 0 0.35 0 0"/>
          <body name="lf_lowerleg" pos="0.35 0 0">
            <joint name="lf_kfe_joint" range="-2.4434610 -0.3490659"/>
            <inertial pos="0.1254 4e-05 -0.0001" mass="0.881"
                      fullinertia="0.00047 0.01256 0.01233 6e-05 -1e-05 0"/>
            <geom name="lf_shin" class="shin"/>
            <geom name="lf_foot" class="foot" pos="0.346 0 0"/>
            <site name="lf_foot" pos="0.346 0 0"/>
          </body>
        </body>
      </body>

      <!-- ===== RF: HAA axis along +x of the trunk (URDF rpy 0 pi/2 0) ===== -->
      <body name="rf_hipassembly" pos="0.3735 -0.207 0" euler="0 1.5707963267948966 0">
        <joint name="rf_haa_joint" range="-1.2217305 0.4363323"/>
        <inertial pos="0.04263 0 -0.16931" mass="2.93"
                  fullinertia="0.05071 0.05486 0.00571 4e-05 0.00159 -5e-05"/>
        <geom class="visual" type="capsule" size="0.045" fromto="0 0 0 0.08 0 0"/>
        <body name="rf_upperleg" pos="0.08 0 0" euler="-1.5707963267948966 0 0">
          <joint name="rf_hfe_joint" range="-0.8726646 1.2217305"/>
          <inertial pos="0.15074 -0.02625 0" mass="2.638"
                    fullinertia="0.00368 0.02719 0.02811 -0.00302 0.0001 2e-05"/>
          <geom class="visual" type="capsule" size="0.035" fromto="0 0 0 0.35 0 0"/>
          <body name="rf_lowerleg" pos="0.35 0 0">
            <joint name="rf_kfe_joint" range="-2.4434610 -0.3490659"/>
            <inertial pos="0.1254 4e-05 -0.0001" mass="0.881"
                      fullinertia="0.00047 0.01256 0.01233 6e-05 -1e-05 0"/>
            <geom name="rf_shin" class="shin"/>
            <geom name="rf_foot" class="foot" pos="0.346 0 0"/>
            <site name="rf_foot" pos="0.346 0 0"/>
          </body>
        </body>
      </body>

      <!-- ===== LH ===== -->
      <body name="lh_hipassembly" pos="-0.3735 0.207 0" euler="0 1.5707963267948966 3.141592653589793">
        <joint name="lh_haa_joint" range="-1.2217305 0.4363323"/>
        <inertial pos="0.04263 0 -0.16931" mass="2.93"
                  fullinertia="0.05071 0.05486 0.00571 4e-05 0.00159 -5e-05"/>
        <geom class="visual" type="capsule" size="0.045" fromto="0 0 0 0.08 0 0"/>
        <body name="lh_upperleg" pos="0.08 0 0" euler="1.5707963267948966 0 0">
          <joint name="lh_hfe_joint" range="-1.2217305 0.8726646"/>
          <inertial pos="0.15074 0.02625 0" mass="2.638"
                    fullinertia="0.00368 0.02719 0.02811 0.00302 -0.0001 2e-05"/>
          <geom class="visual" type="capsule" size="0.035" fromto="0 0 0 0.35 0 0"/>
          <body name="lh_lowerleg" pos="0.35 0 0">
            <joint name="lh_kfe_joint" range="0.3490659 2.4434610"/>
            <inertial pos="0.1254 -4e-05 0.0001" mass="0.881"
                      fullinertia="0.00047 0.01256 0.01233 -6e-05 1e-05 0"/>
            <geom name="lh_shin" class="shin"/>
            <geom name="lh_foot" class="foot" pos="0.346 0 0"/>
            <site name="lh_foot" pos="0.346 0 0"/>
          </body>
        </body>
      </body>

      <!-- ===== RH ===== -->
      <body name="rh_hipassembly" pos="-0.3735 -0.207 0" euler="0 1.5707963267948966 0">
        <joint name="rh_haa_joint" range="-1.2217305 0.4363323"/>
        <inertial pos="0.04263 0 0.16931" mass="2.93"
                  fullinertia="0.05071 0.05486 0.00571 -4e-05 -0.00159 -5e-05"/>
        <geom class="visual" type="capsule" size="0.045" fromto="0 0 0 0.08 0 0"/>
        <body name="rh_upperleg" pos="0.08 0 0" euler="-1.5707963267948966 0 0">
          <joint name="rh_hfe_joint" range="-1.2217305 0.8726646"/>
          <inertial pos="0.15074 0.02625 0" mass="2.638"
                    fullinertia="0.00368 0.02719 0.02811 0.00302 -0.0001 2e-05"/>
          <geom class="visual" type="capsule" size="0.035" fromto="0 0 0 0.35 0 0"/>
          <body name="rh_lowerleg" pos="0.35 0 0">
            <joint name="rh_kfe_joint" range="0.3490659 2.4434610"/>
            <inertial pos="0.1254 -4e-05 0.0001" mass="0.881"
                      fullinertia="0.00047 0.01256 0.01233 -6e-05 1e-05 0"/>
            <geom name="rh_shin" class="shin"/>
            <geom name="rh_foot" class="foot" pos="0.346 0 0"/>
            <site name="rh_foot" pos="0.346 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="lf_haa" joint="lf_haa_joint"/>
    <motor name="lf_hfe" joint="lf_hfe_joint"/>
    <motor name="lf_kfe" joint="lf_kfe_joint"/>
    <motor name="rf_haa" joint="rf_haa_joint"/>
    <motor name="rf_hfe" joint="rf_hfe_joint"/>
    <motor name="rf_kfe" joint="rf_kfe_joint"/>
    <motor name="lh_haa" joint="lh_haa_joint"/>
    <motor name="lh_hfe" joint="lh_hfe_joint"/>
    <motor name="lh_kfe" joint="lh_kfe_joint"/>
    <motor name="rh_haa" joint="rh_haa_joint"/>
    <motor name="rh_hfe" joint="rh_hfe_joint"/>
    <motor name="rh_kfe" joint="rh_kfe_joint"/>
  </actuator>

  <!-- The trunk IMU (sim::ProprioceptiveSensors adds its noise and biases, config/estimation.yaml
       sensors.imu): specific force and angular rate at the imu site, trunk frame. -->
  <sensor>
    <accelerometer name="imu_accel" site="imu"/>
    <gyro name="imu_gyro" site="imu"/>
  </sensor>

  <!-- Default standing posture (fact sheet: ERD SRDF "standing"): HAA -0.2, HFE +0.75 front /
       -0.75 hind, KFE -1.5 front / +1.5 hind; base at 0.5775 m (foot centres) + foot radius. -->
  <keyframe>
    <key name="stand"
         qpos="0 0 0.59925 1 0 0 0
               -0.2 0.75 -1.5  -0.2 0.75 -1.5  -0.2 -0.75 1.5  -0.2 -0.75 1.5"/>
  </keyframe>
</mujoco>
