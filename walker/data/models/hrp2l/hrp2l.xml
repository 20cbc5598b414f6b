<!--
  HRP-2L-like biped: the leg module of HRP-2 (Kajita et al., Introduction to
  Humanoid Robotics, ch. 4), 12 DOF, 58.2 kg. Dimensions, masses and gains are
  documented, with their sources and reasons, in README.md beside this file.
  Angles in this file are in DEGREES (stated explicitly below).
-->
<mujoco model="hrp2l">
  <compiler angle="degree" autolimits="true"/>

  <option timestep="0.001" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <default>
    <default class="hrp2l">
      <joint type="hinge" damping="2" armature="0.3" frictionloss="0"/>
      <position kp="20000" kv="1200" timeconst="0.005" inheritrange="1"/>
      <default class="visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" density="0" rgba="0.72 0.74 0.78 1"/>
      </default>
      <default class="collision">
        <geom type="box" group="3" density="0" friction="1.0 0.02 0.001"
              solref="0.01 2" solimp="0.3 0.99 0.0012" condim="6" priority="1"/>
      </default>
      <default class="hip_yaw">
        <joint axis="0 0 1" range="-45 45" armature="0.1"/>
        <position forcerange="-150 150"/>
      </default>
      <default class="hip_roll">
        <joint axis="1 0 0" range="-30 30"/>
        <position forcerange="-300 300"/>
      </default>
      <default class="hip_pitch">
        <joint axis="0 1 0" range="-125 42"/>
        <position forcerange="-300 300"/>
      </default>
      <default class="knee">
        <joint axis="0 1 0" range="-2 150"/>
        <position forcerange="-400 400"/>
      </default>
      <default class="ankle_pitch">
        <joint axis="0 1 0" range="-75 42"/>
        <position forcerange="-300 300"/>
      </default>
      <default class="ankle_roll">
        <joint axis="1 0 0" range="-30 30" armature="0.1"/>
        <position forcerange="-200 200"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="pelvis" childclass="hrp2l" pos="0 0 0.64">
      <freejoint name="root"/>
      <inertial pos="0 0 0.03" mass="6.0" diaginertia="0.06 0.04 0.07"/>
      <geom name="pelvis_visual" class="visual" type="box" size="0.09 0.13 0.05" pos="0 0 0.03"/>
      <site name="imu" pos="0 0 0.05" size="0.01"/>
      <site name="pelvis" pos="0 0 0" size="0.01"/>

      <body name="battery" pos="-0.04 0 0.13">
        <inertial pos="0 0 0" mass="11.4" diaginertia="0.10 0.06 0.12"/>
        <geom name="battery_visual" class="visual" type="box" size="0.08 0.12 0.05" rgba="0.20 0.22 0.26 1"/>
      </body>
      <body name="upper_body_dummy" pos="-0.02 0 0.36">
        <inertial pos="0 0 0" mass="22.6" diaginertia="0.45 0.35 0.30"/>
        <geom name="dummy_visual" class="visual" type="box" size="0.10 0.15 0.13" rgba="0.55 0.35 0.25 1"/>
      </body>

      <!-- Left leg: hip axes intersect at the hip point, ankle axes at the ankle point. -->
      <body name="left_hip_yaw_link" pos="0 0.08 0">
        <inertial pos="0 0 0.02" mass="0.6" diaginertia="0.002 0.002 0.002"/>
        <joint name="left_hip_yaw" class="hip_yaw"/>
        <body name="left_hip_roll_link">
          <inertial pos="0 0 0" mass="0.9" diaginertia="0.003 0.003 0.003"/>
          <joint name="left_hip_roll" class="hip_roll"/>
          <geom class="visual" type="sphere" size="0.06"/>
          <body name="left_thigh">
            <inertial pos="0 0 -0.15" mass="3.6" diaginertia="0.035 0.035 0.006"/>
            <joint name="left_hip_pitch" class="hip_pitch"/>
            <geom class="visual" fromto="0 0 0 0 0 -0.30" size="0.055"/>
            <body name="left_shank" pos="0 0 -0.30">
              <inertial pos="0 0 -0.13" mass="2.4" diaginertia="0.022 0.022 0.004"/>
              <joint name="left_knee" class="knee"/>
              <geom class="visual" fromto="0 0 0 0 0 -0.30" size="0.045"/>
              <body name="left_ankle_pitch_link" pos="0 0 -0.30">
                <inertial pos="0 0 0" mass="0.3" diaginertia="0.0005 0.0005 0.0005"/>
                <joint name="left_ankle_pitch" class="ankle_pitch"/>
                <body name="left_foot">
                  <inertial pos="0 0 -0.07" mass="1.3" diaginertia="0.004 0.008 0.010"/>
                  <joint name="left_ankle_roll" class="ankle_roll"/>
                  <site name="left_ankle_ft" pos="0 0 0" size="0.015"/>
                  <geom class="visual" type="box" size="0.03 0.03 0.04" pos="0 0 -0.05"/>
                  <geom name="left_sole_visual" class="visual" type="box" size="0.12 0.07 0.01"
                        pos="0 0 -0.09" rgba="0.25 0.45 0.85 1"/>
                  <geom name="left_sole" class="collision" size="0.12 0.07 0.01" pos="0 0 -0.09"
                        rgba="0.25 0.45 0.85 1"/>
                  <site name="left_sole" pos="0 0 -0.10" size="0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- Right leg: the mirror image of the left. -->
      <body name="right_hip_yaw_link" pos="0 -0.08 0">
        <inertial pos="0 0 0.02" mass="0.6" diaginertia="0.002 0.002 0.002"/>
        <joint name="right_hip_yaw" class="hip_yaw"/>
        <body name="right_hip_roll_link">
          <inertial pos="0 0 0" mass="0.9" diaginertia="0.003 0.003 0.003"/>
          <joint name="right_hip_roll" class="hip_roll"/>
          <geom class="visual" type="sphere" size="0.06"/>
          <body name="right_thigh">
            <inertial pos="0 0 -0.15" mass="3.6" diaginertia="0.035 0.035 0.006"/>
            <joint name="right_hip_pitch" class="hip_pitch"/>
            <geom class="visual" fromto="0 0 0 0 0 -0.30" size="0.055"/>
            <body name="right_shank" pos="0 0 -0.30">
              <inertial pos="0 0 -0.13" mass="2.4" diaginertia="0.022 0.022 0.004"/>
              <joint name="right_knee" class="knee"/>
              <geom class="visual" fromto="0 0 0 0 0 -0.30" size="0.045"/>
              <body name="right_ankle_pitch_link" pos="0 0 -0.30">
                <inertial pos="0 0 0" mass="0.3" diaginertia="0.0005 0.0005 0.0005"/>
                <joint name="right_ankle_pitch" class="ankle_pitch"/>
                <body name="right_foot">
                  <inertial pos="0 0 -0.07" mass="1.3" diaginertia="0.004 0.008 0.010"/>
                  <joint name="right_ankle_roll" class="ankle_roll"/>
                  <site name="right_ankle_ft" pos="0 0 0" size="0.015"/>
                  <geom class="visual" type="box" size="0.03 0.03 0.04" pos="0 0 -0.05"/>
                  <geom name="right_sole_visual" class="visual" type="box" size="0.12 0.07 0.01"
                        pos="0 0 -0.09" rgba="0.85 0.35 0.25 1"/>
                  <geom name="right_sole" class="collision" size="0.12 0.07 0.01" pos="0 0 -0.09"
                        rgba="0.85 0.35 0.25 1"/>
                  <site name="right_sole" pos="0 0 -0.10" size="0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="left_hip_yaw" joint="left_hip_yaw" class="hip_yaw"/>
    <position name="left_hip_roll" joint="left_hip_roll" class="hip_roll"/>
    <position name="left_hip_pitch" joint="left_hip_pitch" class="hip_pitch"/>
    <position name="left_knee" joint="left_knee" class="knee"/>
    <position name="left_ankle_pitch" joint="left_ankle_pitch" class="ankle_pitch"/>
    <position name="left_ankle_roll" joint="left_ankle_roll" class="ankle_roll"/>
    <position name="right_hip_yaw" joint="right_hip_yaw" class="hip_yaw"/>
    <position name="right_hip_roll" joint="right_hip_roll" class="hip_roll"/>
    <position name="right_hip_pitch" joint="right_hip_pitch" class="hip_pitch"/>
    <position name="right_knee" joint="right_knee" class="knee"/>
    <position name="right_ankle_pitch" joint="right_ankle_pitch" class="ankle_pitch"/>
    <position name="right_ankle_roll" joint="right_ankle_roll" class="ankle_roll"/>
  </actuator>

  <sensor>
    <force name="left_ankle_force" site="left_ankle_ft"/>
    <torque name="left_ankle_torque" site="left_ankle_ft"/>
    <force name="right_ankle_force" site="right_ankle_ft"/>
    <torque name="right_ankle_torque" site="right_ankle_ft"/>
    <contact name="left_foot_contact" geom1="left_sole" num="1" reduce="netforce" data="found force torque pos"/>
    <contact name="right_foot_contact" geom1="right_sole" num="1" reduce="netforce" data="found force torque pos"/>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_accel" site="imu"/>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <subtreecom name="com" body="pelvis"/>
    <subtreelinvel name="com_vel" body="pelvis"/>
  </sensor>
  <keyframe>
    <!-- Standing on both feet, knees bent 44 deg, soles flat on the floor at z = 0. -->
    <key name="home" qpos="0 0 0.6563103 1 0 0 0 0 0 -0.3839724 0.7679449 -0.3839724 0 0 0 -0.3839724 0.7679449 -0.3839724 0"
         ctrl="0 0 -0.3839724 0.7679449 -0.3839724 0 0 0 -0.3839724 0.7679449 -0.3839724 0"
         act="0 0 -0.3839724 0.7679449 -0.3839724 0 0 0 -0.3839724 0.7679449 -0.3839724 0"/>
  </keyframe>
</mujoco>
