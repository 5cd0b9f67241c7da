<!--
  DogBot V4 quadruped with a 6-DoF arm and a tray: the robot-only model of legged-waiter.

  Derived from "DogBot V4 by React Robotics, CC-BY 4.0" (https://creativecommons.org/licenses/by/4.0/,
  author Nic Greenway): trunk and leg kinematics, masses and inertias are the maker's estimates from
  its URDF, rewritten here as MJCF with primitive collision geometry. The arm and the tray follow the
  nonprehensile-transport paper (six 0.5 kg links, a 0.2 x 0.2 x 0.016 m, 1 kg tray); their link
  centres of mass and rod inertias are this project's estimates. Changes from the source: visual
  meshes dropped, collision shapes simplified to primitives, arm limits set to 60 N m and 6 rad/s,
  the tray inertia replaced by the box's own.

  This file is the single source for MuJoCo and Pinocchio (pin.buildModelFromMJCF). It holds no
  world and no object: scenes add those with MjSpec (robots/scenes.py).
  Axes: the trunk's long axis is +y (front), x lateral (left legs at x < 0), z up; the arm sits at
  the -y end and the robot walks toward -y, arm first.
  Sites: <leg>_foot (the foot contact point frame, near the sphere's bottom when standing), tray_top (the tray contact frame, on the top
  face's centre, z along the tray normal). Joint velocity limits are custom numerics
  "velocity_limit:<joint>" (MuJoCo has no native joint velocity limit).
-->
<mujoco model="dogbot_v4_arm_tray">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <joint armature="0" damping="0" limited="true"/>
    <geom contype="2" conaffinity="1" condim="3" friction="0.001 0.005 0.0001" rgba="0.7 0.7 0.7 1"/>
    <site group="3" rgba="1 0 0 1"/>
    <default class="leg">
      <joint type="hinge"/>
      <motor ctrlrange="-60 60" ctrllimited="true" gear="1"/>
    </default>
    <default class="arm">
      <joint type="hinge" range="-6.28 6.28"/>
      <motor ctrlrange="-60 60" ctrllimited="true" gear="1"/>
    </default>
    <default class="collision">
      <geom group="0"/>
    </default>
    <default class="foot">
      <geom rgba="0.1 0.1 0.1 1"/>
    </default>
  </default>

  <worldbody>
    <body name="trunk" pos="0 0 0.426">
      <freejoint name="root"/>
      <inertial pos="0 0 0" mass="9.3" diaginertia="0.41 0.091 0.482"/>
      <geom name="trunk_box" class="collision" type="box" size="0.0885 0.2165 0.0525" rgba="0.8 0.1 0.1 1"/>
      <geom class="collision" type="cylinder" size="0.0525 0.2165" pos="0.0885 0 0" zaxis="0 1 0" rgba="0.8 0.1 0.1 1"/>
      <geom class="collision" type="cylinder" size="0.0525 0.2165" pos="-0.0885 0 0" zaxis="0 1 0" rgba="0.8 0.1 0.1 1"/>

      <body name="fl_hip" pos="-0.088 0.2875 0">
        <inertial pos="-0.0074 0 0" mass="0.836" diaginertia="0.00213 0.00147 0.00172"/>
        <joint name="fl_roll" class="leg" axis="0 1 0" range="-1.7453 1.7453"/>
        <geom class="collision" type="cylinder" size="0.0525 0.04" pos="-0.020 0 0" zaxis="1 0 0"/>
        <body name="fl_upperleg" pos="-0.09875 0 0">
          <inertial pos="-0.0418 0 -0.0517" mass="1.851" diaginertia="0.0238 0.0252 0.0044"/>
          <joint name="fl_pitch" class="leg" axis="-1 0 0" range="-1.5707963 3.1415927"/>
          <geom class="collision" type="capsule" size="0.033" fromto="0 0 -0.03 0 0 -0.285"/>
          <body name="fl_lowerleg" pos="0 0 -0.315">
            <inertial pos="0 -0.029 -0.1439" mass="0.302" diaginertia="0.00527 0.00509 0.0008"/>
            <joint name="fl_knee" class="leg" axis="1 0 0" range="-2.61795 0.02"/>
            <geom class="collision" type="capsule" size="0.012" fromto="0 -0.03 -0.03 0 -0.035 -0.26"/>
            <body name="fl_foot_body">
              <inertial pos="0 -0.035 -0.3" mass="0.001" diaginertia="1.6667e-10 1.6667e-10 1.6667e-10"/>
              <geom name="fl_foot" class="foot" type="sphere" size="0.028" pos="0 -0.035 -0.3"/>
              <site name="fl_foot" pos="-2.06e-05 -0.016585 -0.3211" size="0.01"/>
            </body>
          </body>
        </body>
      </body>
      <body name="fr_hip" pos="0.088 0.2875 0">
        <inertial pos="0.0074 0 0" mass="0.836" diaginertia="0.00213 0.00147 0.00172"/>
        <joint name="fr_roll" class="leg" axis="0 1 0" range="-1.7453 1.7453"/>
        <geom class="collision" type="cylinder" size="0.0525 0.04" pos="0.020 0 0" zaxis="1 0 0"/>
        <body name="fr_upperleg" pos="0.09875 0 0">
          <inertial pos="0.0418 0 -0.0517" mass="1.851" diaginertia="0.0238 0.0252 0.0044"/>
          <joint name="fr_pitch" class="leg" axis="1 0 0" range="-3.1415927 1.5707963"/>
          <geom class="collision" type="capsule" size="0.033" fromto="0 0 -0.03 0 0 -0.285"/>
          <body name="fr_lowerleg" pos="0 0 -0.315">
            <inertial pos="0 -0.029 -0.1439" mass="0.302" diaginertia="0.00527 0.00509 0.0008"/>
            <joint name="fr_knee" class="leg" axis="-1 0 0" range="-0.02 2.61795"/>
            <geom class="collision" type="capsule" size="0.012" fromto="0 -0.03 -0.03 0 -0.035 -0.26"/>
            <body name="fr_foot_body">
              <inertial pos="0 -0.035 -0.3" mass="0.001" diaginertia="1.6667e-10 1.6667e-10 1.6667e-10"/>
              <geom name="fr_foot" class="foot" type="sphere" size="0.028" pos="0 -0.035 -0.3"/>
              <site name="fr_foot" pos="-2.06e-05 -0.016585 -0.3211" size="0.01"/>
            </body>
          </body>
        </body>
      </body>
      <body name="bl_hip" pos="-0.088 -0.2875 0">
        <inertial pos="-0.0074 0 0" mass="0.836" diaginertia="0.00213 0.00147 0.00172"/>
        <joint name="bl_roll" class="leg" axis="0 -1 0" range="-1.7453 1.7453"/>
        <geom class="collision" type="cylinder" size="0.0525 0.04" pos="-0.020 0 0" zaxis="1 0 0"/>
        <body name="bl_upperleg" pos="-0.09875 0 0">
          <inertial pos="-0.0418 0 -0.0517" mass="1.851" diaginertia="0.0238 0.0252 0.0044"/>
          <joint name="bl_pitch" class="leg" axis="-1 0 0" range="-1.5707963 3.1415927"/>
          <geom class="collision" type="capsule" size="0.033" fromto="0 0 -0.03 0 0 -0.285"/>
          <body name="bl_lowerleg" pos="0 0 -0.315">
            <inertial pos="0 -0.029 -0.1439" mass="0.302" diaginertia="0.00527 0.00509 0.0008"/>
            <joint name="bl_knee" class="leg" axis="1 0 0" range="-2.61795 0.02"/>
            <geom class="collision" type="capsule" size="0.012" fromto="0 -0.03 -0.03 0 -0.035 -0.26"/>
            <body name="bl_foot_body">
              <inertial pos="0 -0.035 -0.3" mass="0.001" diaginertia="1.6667e-10 1.6667e-10 1.6667e-10"/>
              <geom name="bl_foot" class="foot" type="sphere" size="0.028" pos="0 -0.035 -0.3"/>
              <site name="bl_foot" pos="-2.06e-05 -0.016585 -0.3211" size="0.01"/>
            </body>
          </body>
        </body>
      </body>
      <body name="br_hip" pos="0.088 -0.2875 0">
        <inertial pos="0.0074 0 0" mass="0.836" diaginertia="0.00213 0.00147 0.00172"/>
        <joint name="br_roll" class="leg" axis="0 -1 0" range="-1.7453 1.7453"/>
        <geom class="collision" type="cylinder" size="0.0525 0.04" pos="0.020 0 0" zaxis="1 0 0"/>
        <body name="br_upperleg" pos="0.09875 0 0">
          <inertial pos="0.0418 0 -0.0517" mass="1.851" diaginertia="0.0238 0.0252 0.0044"/>
          <joint name="br_pitch" class="leg" axis="1 0 0" range="-3.1415927 1.5707963"/>
          <geom class="collision" type="capsule" size="0.033" fromto="0 0 -0.03 0 0 -0.285"/>
          <body name="br_lowerleg" pos="0 0 -0.315">
            <inertial pos="0 -0.029 -0.1439" mass="0.302" diaginertia="0.00527 0.00509 0.0008"/>
            <joint name="br_knee" class="leg" axis="-1 0 0" range="-0.02 2.61795"/>
            <geom class="collision" type="capsule" size="0.012" fromto="0 -0.03 -0.03 0 -0.035 -0.26"/>
            <body name="br_foot_body">
              <inertial pos="0 -0.035 -0.3" mass="0.001" diaginertia="1.6667e-10 1.6667e-10 1.6667e-10"/>
              <geom name="br_foot" class="foot" type="sphere" size="0.028" pos="0 -0.035 -0.3"/>
              <site name="br_foot" pos="-2.06e-05 -0.016585 -0.3211" size="0.01"/>
            </body>
          </body>
        </body>
      </body>
      <body name="arm_link1" pos="0 -0.453 0.005">
        <inertial pos="0 0 -0.0485" mass="0.5" diaginertia="4.7e-4 4.7e-4 1.5625e-4"/>
        <joint name="shoulder_adduction" class="arm" axis="0 0 1"/>
        <geom class="collision" type="capsule" size="0.025" fromto="0 0 0 0 0 -0.097"/>
        <body name="arm_link2" pos="0 0 -0.097">
          <inertial pos="0 -0.0625 0" mass="0.5" diaginertia="7.29e-4 1.5625e-4 7.29e-4"/>
          <joint name="shoulder_flexion" class="arm" axis="1 0 0"/>
          <geom class="collision" type="capsule" size="0.025" fromto="0 0 0 0 -0.125 0"/>
          <body name="arm_link3" pos="0 -0.125 0">
            <inertial pos="0 -0.0625 0" mass="0.5" diaginertia="7.29e-4 1.5625e-4 7.29e-4"/>
            <joint name="humerus_rotation" class="arm" axis="0 -1 0"/>
            <geom class="collision" type="capsule" size="0.025" fromto="0 0 0 0 -0.125 0"/>
            <body name="arm_link4" pos="0 -0.125 0">
              <inertial pos="0 0 0.0625" mass="0.5" diaginertia="7.29e-4 7.29e-4 1.5625e-4"/>
              <joint name="elbow_flexion" class="arm" axis="1 0 0"/>
              <geom class="collision" type="capsule" size="0.025" fromto="0 0 0 0 0 0.125"/>
              <body name="arm_link5" pos="0 0 0.125">
                <inertial pos="0 0 0.0625" mass="0.5" diaginertia="7.29e-4 7.29e-4 1.5625e-4"/>
                <joint name="wrist_rotation" class="arm" axis="0 0 1"/>
                <geom class="collision" type="capsule" size="0.025" fromto="0 0 0 0 0 0.125"/>
                <body name="arm_link6" pos="0 0 0.125">
                  <inertial pos="0 0 0.02" mass="0.5" diaginertia="1.45e-4 1.45e-4 1.5625e-4"/>
                  <joint name="wrist_flexion" class="arm" axis="1 0 0"/>
                  <geom class="collision" type="capsule" size="0.025" fromto="0 0 0 0 0 0.005"/>
                  <body name="tray" pos="0 0 0.04">
                    <inertial pos="0 0 0" mass="1.0" diaginertia="3.3547e-3 3.3547e-3 6.6667e-3"/>
                    <geom name="tray" class="collision" type="box" size="0.1 0.1 0.008" rgba="0.3 0.3 0.9 1"/>
                    <site name="tray_top" pos="0 0 0.008" size="0.01"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="fl_roll" joint="fl_roll" class="leg"/>
    <motor name="fl_pitch" joint="fl_pitch" class="leg"/>
    <motor name="fl_knee" joint="fl_knee" class="leg"/>
    <motor name="fr_roll" joint="fr_roll" class="leg"/>
    <motor name="fr_pitch" joint="fr_pitch" class="leg"/>
    <motor name="fr_knee" joint="fr_knee" class="leg"/>
    <motor name="bl_roll" joint="bl_roll" class="leg"/>
    <motor name="bl_pitch" joint="bl_pitch" class="leg"/>
    <motor name="bl_knee" joint="bl_knee" class="leg"/>
    <motor name="br_roll" joint="br_roll" class="leg"/>
    <motor name="br_pitch" joint="br_pitch" class="leg"/>
    <motor name="br_knee" joint="br_knee" class="leg"/>
    <motor name="shoulder_adduction" joint="shoulder_adduction" class="arm"/>
    <motor name="shoulder_flexion" joint="shoulder_flexion" class="arm"/>
    <motor name="humerus_rotation" joint="humerus_rotation" class="arm"/>
    <motor name="elbow_flexion" joint="elbow_flexion" class="arm"/>
    <motor name="wrist_rotation" joint="wrist_rotation" class="arm"/>
    <motor name="wrist_flexion" joint="wrist_flexion" class="arm"/>
  </actuator>

  <custom>
    <numeric name="velocity_limit:fl_roll" data="6"/>
    <numeric name="velocity_limit:fl_pitch" data="6"/>
    <numeric name="velocity_limit:fl_knee" data="6"/>
    <numeric name="velocity_limit:fr_roll" data="6"/>
    <numeric name="velocity_limit:fr_pitch" data="6"/>
    <numeric name="velocity_limit:fr_knee" data="6"/>
    <numeric name="velocity_limit:bl_roll" data="6"/>
    <numeric name="velocity_limit:bl_pitch" data="6"/>
    <numeric name="velocity_limit:bl_knee" data="6"/>
    <numeric name="velocity_limit:br_roll" data="6"/>
    <numeric name="velocity_limit:br_pitch" data="6"/>
    <numeric name="velocity_limit:br_knee" data="6"/>
    <numeric name="velocity_limit:shoulder_adduction" data="6"/>
    <numeric name="velocity_limit:shoulder_flexion" data="6"/>
    <numeric name="velocity_limit:humerus_rotation" data="6"/>
    <numeric name="velocity_limit:elbow_flexion" data="6"/>
    <numeric name="velocity_limit:wrist_rotation" data="6"/>
    <numeric name="velocity_limit:wrist_flexion" data="6"/>
  </custom>
</mujoco>
