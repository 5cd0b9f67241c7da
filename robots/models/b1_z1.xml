<!--
b1_z1: imported from example-robot-data://b1_description/urdf/b1-z1.urdf by legged-waiter's URDF import (robots/urdf_import.py).
Unitree B1 and Z1 descriptions (unitree_ros, MPL-2.0) as packaged by example-robot-data (BSD-3-Clause)
-->
<mujoco model="b1_z1">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <default>
    <joint armature="0" damping="0"/>
    <geom contype="2" conaffinity="1" condim="3" friction="0.001 0.005 0.0001" rgba="0.7 0.7 0.7 1"/>
    <site group="3" rgba="1 0 0 1"/>
  </default>
  <worldbody>
    <body name="base" pos="0 0 0">
      <freejoint name="root"/>
      <inertial pos="0.014787446513667969 0.0021321579828896663 0.004935003778141558" quat="0.9994205259658973 -0.0065149000037579815 -0.03340452871663819 0.0005530074227405839" mass="26.26947581000001" diaginertia="0.1921067447928216 0.8469240838189532 0.8759464006994466"/>
      <site name="trunk" pos="0 0 0" quat="1.0 0 0 0" size="0.01"/>
      <geom name="trunk" type="box" size="0.3235 0.15 0.075" pos="0 0 0" quat="1.0 0 0 0"/>
      <site name="imu_link" pos="0 0 0" quat="1.0 0 0 0" size="0.01"/>
      <geom name="imu_link" type="box" size="0.0005 0.0005 0.0005" pos="0 0 0" quat="1.0 0 0 0"/>
      <site name="FR_hip_rotor" pos="0.1955 -0.072 0" quat="1.0 0 0 0" size="0.01"/>
      <geom name="FR_hip_rotor" type="cylinder" size="0.05 0.01" pos="0.1955 -0.072 0" quat="0.7071067811865476 0 0.7071067811865475 0"/>
      <site name="FL_hip_rotor" pos="0.1955 0.072 0" quat="1.0 0 0 0" size="0.01"/>
      <geom name="FL_hip_rotor" type="cylinder" size="0.05 0.01" pos="0.1955 0.072 0" quat="0.7071067811865476 0 0.7071067811865475 0"/>
      <site name="RR_hip_rotor" pos="-0.1955 -0.072 0" quat="1.0 0 0 0" size="0.01"/>
      <geom name="RR_hip_rotor" type="cylinder" size="0.05 0.01" pos="-0.1955 -0.072 0" quat="0.7071067811865476 0 0.7071067811865475 0"/>
      <site name="RL_hip_rotor" pos="-0.1955 0.072 0" quat="1.0 0 0 0" size="0.01"/>
      <geom name="RL_hip_rotor" type="cylinder" size="0.05 0.01" pos="-0.1955 0.072 0" quat="0.7071067811865476 0 0.7071067811865475 0"/>
      <site name="link00" pos="0.35 0 0.09" quat="1.0 0 0 0" size="0.01"/>
      <geom name="link00" type="cylinder" size="0.0325 0.0255" pos="0.35 0 0.11549999999999999" quat="1.0 0 0 0"/>
      <body name="RL_hip" pos="-0.3455 0.072 0" quat="1.0 0 0 0">
        <inertial pos="0.01801597633136095 0.009712130177514792 9.674556213017753e-05" quat="0.7070863033188928 -0.7066036953740575 0.01984968140497003 -0.018605576870127486" mass="2.366" diaginertia="0.0045361950237042675 0.006643322768708156 0.009806963589186403"/>
        <joint name="RL_hip_joint" type="hinge" axis="1.0 0 0" range="-0.75 0.75"/>
        <geom name="RL_hip" type="cylinder" size="0.09 0.02" pos="0 0.12675 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
        <site name="RL_thigh_rotor" pos="0 0.00935 0" quat="1.0 0 0 0" size="0.01"/>
        <geom name="RL_thigh_rotor" type="cylinder" size="0.05 0.01" pos="0 0.00935 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
        <body name="RL_thigh" pos="0 0.12675 0" quat="1.0 0 0 0">
          <inertial pos="-0.00022011666666666666 -0.03017308 -0.05073829666666667" quat="0.5749604688509159 -0.44766048158978666 -0.4667434061554868 -0.5011697769138813" mass="4.2" diaginertia="0.008148019010447802 0.0459333743376726 0.04871770683880419"/>
          <joint name="RL_thigh_joint" type="hinge" axis="0 1.0 0" range="-1.0 3.5"/>
          <geom name="RL_thigh" type="box" size="0.175 0.025 0.04" pos="0 0 -0.175" quat="0.7071067811865476 0 0.7071067811865475 0"/>
          <site name="RL_calf_rotor" pos="0 -0.0519 0" quat="1.0 0 0 0" size="0.01"/>
          <geom name="RL_calf_rotor" type="cylinder" size="0.05 0.01" pos="0 -0.0519 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
          <body name="RL_calf" pos="0 0 -0.35" quat="1.0 0 0 0">
            <inertial pos="0.0049483009922822495 0 -0.210919388092613" quat="-0.4964871410203629 0.4966695853323716 0.5032912298945765 0.5035054912495007" mass="0.907" diaginertia="0.000406130667864775 0.01606951554170395 0.01621635628263171"/>
            <joint name="RL_calf_joint" type="hinge" axis="0 1.0 0" range="-2.6 -0.6"/>
            <geom name="RL_calf" type="box" size="0.175 0.02 0.025" pos="0 0 -0.175" quat="0.7071067811865476 0 0.7071067811865475 0"/>
            <site name="RL_foot" pos="0 0 -0.35" quat="1.0 0 0 0" size="0.01"/>
            <geom name="RL_foot" type="sphere" size="0.04" pos="0 0 -0.35" quat="1.0 0 0 0"/>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.3455 -0.072 0" quat="1.0 0 0 0">
        <inertial pos="0.01801597633136095 -0.009712130177514792 9.674556213017753e-05" quat="0.7066036953740574 -0.7070863033188929 -0.018605576870127493 0.01984968140497003" mass="2.366" diaginertia="0.0045361950237042675 0.006643322768708156 0.009806963589186403"/>
        <joint name="RR_hip_joint" type="hinge" axis="1.0 0 0" range="-0.75 0.75"/>
        <geom name="RR_hip" type="cylinder" size="0.09 0.02" pos="0 -0.12675 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
        <site name="RR_thigh_rotor" pos="0 -0.00935 0" quat="1.0 0 0 0" size="0.01"/>
        <geom name="RR_thigh_rotor" type="cylinder" size="0.05 0.01" pos="0 -0.00935 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
        <body name="RR_thigh" pos="0 -0.12675 0" quat="1.0 0 0 0">
          <inertial pos="-0.00022011666666666666 0.03017308 -0.05073829666666667" quat="-0.44766048158978666 0.5749604688509159 0.5011697769138813 0.4667434061554868" mass="4.2" diaginertia="0.008148019010447802 0.0459333743376726 0.04871770683880419"/>
          <joint name="RR_thigh_joint" type="hinge" axis="0 1.0 0" range="-1.0 3.5"/>
          <geom name="RR_thigh" type="box" size="0.175 0.025 0.04" pos="0 0 -0.175" quat="0.7071067811865476 0 0.7071067811865475 0"/>
          <site name="RR_calf_rotor" pos="0 0.0519 0" quat="1.0 0 0 0" size="0.01"/>
          <geom name="RR_calf_rotor" type="cylinder" size="0.05 0.01" pos="0 0.0519 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
          <body name="RR_calf" pos="0 0 -0.35" quat="1.0 0 0 0">
            <inertial pos="0.0049483009922822495 0 -0.210919388092613" quat="-0.4964871410203629 0.4966695853323716 0.5032912298945765 0.5035054912495007" mass="0.907" diaginertia="0.000406130667864775 0.01606951554170395 0.01621635628263171"/>
            <joint name="RR_calf_joint" type="hinge" axis="0 1.0 0" range="-2.6 -0.6"/>
            <geom name="RR_calf" type="box" size="0.175 0.02 0.025" pos="0 0 -0.175" quat="0.7071067811865476 0 0.7071067811865475 0"/>
            <site name="RR_foot" pos="0 0 -0.35" quat="1.0 0 0 0" size="0.01"/>
            <geom name="RR_foot" type="sphere" size="0.04" pos="0 0 -0.35" quat="1.0 0 0 0"/>
          </body>
        </body>
      </body>
      <body name="FL_hip" pos="0.3455 0.072 0" quat="1.0 0 0 0">
        <inertial pos="-0.01801597633136095 0.009712130177514792 9.674556213017753e-05" quat="0.7070863033188928 -0.7066036953740575 -0.01984968140497003 0.018605576870127486" mass="2.366" diaginertia="0.0045361950237042675 0.006643322768708156 0.009806963589186403"/>
        <joint name="FL_hip_joint" type="hinge" axis="1.0 0 0" range="-0.75 0.75"/>
        <geom name="FL_hip" type="cylinder" size="0.09 0.02" pos="0 0.12675 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
        <site name="FL_thigh_rotor" pos="0 0.00935 0" quat="1.0 0 0 0" size="0.01"/>
        <geom name="FL_thigh_rotor" type="cylinder" size="0.05 0.01" pos="0 0.00935 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
        <body name="FL_thigh" pos="0 0.12675 0" quat="1.0 0 0 0">
          <inertial pos="-0.00022011666666666666 -0.03017308 -0.05073829666666667" quat="0.5749604688509159 -0.44766048158978666 -0.4667434061554868 -0.5011697769138813" mass="4.2" diaginertia="0.008148019010447802 0.0459333743376726 0.04871770683880419"/>
          <joint name="FL_thigh_joint" type="hinge" axis="0 1.0 0" range="-1.0 3.5"/>
          <geom name="FL_thigh" type="box" size="0.175 0.025 0.04" pos="0 0 -0.175" quat="0.7071067811865476 0 0.7071067811865475 0"/>
          <site name="FL_calf_rotor" pos="0 -0.0519 0" quat="1.0 0 0 0" size="0.01"/>
          <geom name="FL_calf_rotor" type="cylinder" size="0.05 0.01" pos="0 -0.0519 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
          <body name="FL_calf" pos="0 0 -0.35" quat="1.0 0 0 0">
            <inertial pos="0.0049483009922822495 0 -0.210919388092613" quat="-0.4964871410203629 0.4966695853323716 0.5032912298945765 0.5035054912495007" mass="0.907" diaginertia="0.000406130667864775 0.01606951554170395 0.01621635628263171"/>
            <joint name="FL_calf_joint" type="hinge" axis="0 1.0 0" range="-2.6 -0.6"/>
            <geom name="FL_calf" type="box" size="0.175 0.02 0.025" pos="0 0 -0.175" quat="0.7071067811865476 0 0.7071067811865475 0"/>
            <site name="FL_foot" pos="0 0 -0.35" quat="1.0 0 0 0" size="0.01"/>
            <geom name="FL_foot" type="sphere" size="0.04" pos="0 0 -0.35" quat="1.0 0 0 0"/>
          </body>
        </body>
      </body>
      <body name="FR_hip" pos="0.3455 -0.072 0" quat="1.0 0 0 0">
        <inertial pos="-0.01801597633136095 -0.009712130177514792 9.674556213017753e-05" quat="0.7066036953740574 -0.7070863033188929 0.018605576870127493 -0.01984968140497003" mass="2.366" diaginertia="0.0045361950237042675 0.006643322768708156 0.009806963589186403"/>
        <joint name="FR_hip_joint" type="hinge" axis="1.0 0 0" range="-0.75 0.75"/>
        <geom name="FR_hip" type="cylinder" size="0.09 0.02" pos="0 -0.12675 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
        <site name="FR_thigh_rotor" pos="0 -0.00935 0" quat="1.0 0 0 0" size="0.01"/>
        <geom name="FR_thigh_rotor" type="cylinder" size="0.05 0.01" pos="0 -0.00935 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
        <body name="FR_thigh" pos="0 -0.12675 0" quat="1.0 0 0 0">
          <inertial pos="-0.00022011666666666666 0.03017308 -0.05073829666666667" quat="-0.44766048158978666 0.5749604688509159 0.5011697769138813 0.4667434061554868" mass="4.2" diaginertia="0.008148019010447802 0.0459333743376726 0.04871770683880419"/>
          <joint name="FR_thigh_joint" type="hinge" axis="0 1.0 0" range="-1.0 3.5"/>
          <geom name="FR_thigh" type="box" size="0.175 0.025 0.04" pos="0 0 -0.175" quat="0.7071067811865476 0 0.7071067811865475 0"/>
          <site name="FR_calf_rotor" pos="0 0.0519 0" quat="1.0 0 0 0" size="0.01"/>
          <geom name="FR_calf_rotor" type="cylinder" size="0.05 0.01" pos="0 0.0519 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
          <body name="FR_calf" pos="0 0 -0.35" quat="1.0 0 0 0">
            <inertial pos="0.0049483009922822495 0 -0.210919388092613" quat="-0.4964871410203629 0.4966695853323716 0.5032912298945765 0.5035054912495007" mass="0.907" diaginertia="0.000406130667864775 0.01606951554170395 0.01621635628263171"/>
            <joint name="FR_calf_joint" type="hinge" axis="0 1.0 0" range="-2.6 -0.6"/>
            <geom name="FR_calf" type="box" size="0.175 0.02 0.025" pos="0 0 -0.175" quat="0.7071067811865476 0 0.7071067811865475 0"/>
            <site name="FR_foot" pos="0 0 -0.35" quat="1.0 0 0 0" size="0.01"/>
            <geom name="FR_foot" type="sphere" size="0.04" pos="0 0 -0.35" quat="1.0 0 0 0"/>
          </body>
        </body>
      </body>
      <body name="link01" pos="0.35 0 0.1485" quat="1.0 0 0 0">
        <inertial pos="2.47e-06 -0.00025198 0.02317169" quat="0.5012389979722375 0.49870607585013194 -0.5008409512775516 -0.49920943334971857" mass="0.67332551" diaginertia="0.0007193079115368317 0.0008393617215586214 0.001283280366904547"/>
        <joint name="joint1" type="hinge" axis="0 0 1.0" range="-2.6179938779914944 2.6179938779914944"/>
        <body name="link02" pos="0 0 0.045" quat="1.0 0 0 0">
          <inertial pos="-0.11012601 0.00240029 0.00158266" quat="0.9999064933528412 0.00280487093575942 7.204246888042938e-05 -0.013384022554561897" mass="1.19132258" diaginertia="0.0010046826887863416 0.024311255173694906 0.02466115213751874"/>
          <joint name="joint2" type="hinge" axis="0 1.0 0" range="0 2.9670597283903604"/>
          <geom name="link02" type="cylinder" size="0.0325 0.051" pos="0 0 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
          <geom name="link02_1" type="cylinder" size="0.0225 0.1175" pos="-0.16249999999999998 0 0" quat="0.7071067811865476 0 0.7071067811865475 0"/>
          <geom name="link02_2" type="cylinder" size="0.0325 0.0255" pos="-0.35 0 0" quat="0.7071067811865476 0.7071067811865475 0 0"/>
          <body name="link03" pos="-0.35 0 0" quat="1.0 0 0 0">
            <inertial pos="0.10609208 -0.00541815 0.03476383" quat="0.6836844049687693 0.7194206696701054 -0.08077915610443534 0.09211005587324447" mass="0.83940874" diaginertia="0.0005584319847385677 0.009387114176283285 0.009543653838978138"/>
            <joint name="joint3" type="hinge" axis="0 1.0 0" range="-2.8797932657906435 0"/>
            <geom name="link03" type="cylinder" size="0.02 0.058" pos="0.128 0 0.055" quat="0.7071067811865476 0 0.7071067811865475 0"/>
            <geom name="link03_1" type="cylinder" size="0.0325 0.0295" pos="0.2205 0 0.055" quat="0.5 -0.5 0.5 0.5"/>
            <body name="link04" pos="0.218 0 0.057" quat="1.0 0 0 0">
              <inertial pos="0.04366681 0.00364738 -0.00170192" quat="0.997396796859216 0.00961319732855475 0.029951060820953175 -0.06488566873969778" mass="0.56404563" diaginertia="0.000302654756848166 0.0009405295884601543 0.0009816556546916799"/>
              <joint name="joint4" type="hinge" axis="0 1.0 0" range="-1.5184364492350666 1.5184364492350666"/>
              <geom name="link04" type="cylinder" size="0.0325 0.0335" pos="0.072 0 0" quat="1.0 0 0 0"/>
              <body name="link05" pos="0.07 0 0" quat="1.0 0 0 0">
                <inertial pos="0.03121533 0 0.00646316" quat="0.7071458302053673 0.7029764353514154 0.05348965550378609 -0.05392367678363244" mass="0.38938492" diaginertia="0.0001673321977923664 0.0005473169661462474 0.0005589608360613861"/>
                <joint name="joint5" type="hinge" axis="0 0 1.0" range="-1.3439035240356338 1.3439035240356338"/>
                <body name="link06" pos="0.0492 0 0" quat="1.0 0 0 0">
                  <inertial pos="0.0826163358321378 0.0009882557453846975 -0.0006187420428856029" quat="0.9998518668696924 0.01403096670528643 0.006750883918330865 0.007334974902979575" mass="1.09100764" diaginertia="0.0007593034369988412 0.0024897219692005985 0.0025530989018834826"/>
                  <joint name="joint6" type="hinge" axis="1.0 0 0" range="-2.792526803190927 2.792526803190927"/>
                  <geom name="link06" type="cylinder" size="0.0325 0.0255" pos="0.0255 0 0" quat="0.7071067811865476 0 0.7071067811865475 0"/>
                  <site name="gripperStator" pos="0.051 0 0" quat="1.0 0 0 0" size="0.01"/>
                  <geom name="gripperStator" type="box" size="0.05345333151588766 0.03252716026895378 0.03216623090684226" pos="0.09864427 -0.00035819 -0.00249162" quat="0.7960192152270327 -0.5919035250410014 0.09762173564549884 0.08045882650732619"/>
                  <site name="gripperMover" pos="0.1 0 0" quat="1.0 0 0 0" size="0.01"/>
                  <geom name="gripperMover" type="box" size="0.04984769680779447 0.03761451331861033 0.021386284128284107" pos="0.11320633000000001 0.00476708 0.00380534" quat="0.9949133810245984 -0.0010825816377617722 -0.04871023973751235 -0.08816748164665975"/>
                  <body name="tray" pos="0.1 0 0.2" quat="1.0 0 0 0">
                    <inertial pos="0 0 0" mass="1.0" diaginertia="0.0033546666666666673 0.0033546666666666673 0.006666666666666668"/>
                    <geom name="tray" type="box" size="0.1 0.1 0.008" rgba="0.3 0.3 0.9 1"/>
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
    <motor name="RL_hip_joint" joint="RL_hip_joint" ctrlrange="-91.0035 91.0035" ctrllimited="true" gear="1"/>
    <motor name="RL_thigh_joint" joint="RL_thigh_joint" ctrlrange="-93.33 93.33" ctrllimited="true" gear="1"/>
    <motor name="RL_calf_joint" joint="RL_calf_joint" ctrlrange="-140.0 140.0" ctrllimited="true" gear="1"/>
    <motor name="RR_hip_joint" joint="RR_hip_joint" ctrlrange="-91.0035 91.0035" ctrllimited="true" gear="1"/>
    <motor name="RR_thigh_joint" joint="RR_thigh_joint" ctrlrange="-93.33 93.33" ctrllimited="true" gear="1"/>
    <motor name="RR_calf_joint" joint="RR_calf_joint" ctrlrange="-140.0 140.0" ctrllimited="true" gear="1"/>
    <motor name="FL_hip_joint" joint="FL_hip_joint" ctrlrange="-91.0035 91.0035" ctrllimited="true" gear="1"/>
    <motor name="FL_thigh_joint" joint="FL_thigh_joint" ctrlrange="-93.33 93.33" ctrllimited="true" gear="1"/>
    <motor name="FL_calf_joint" joint="FL_calf_joint" ctrlrange="-140.0 140.0" ctrllimited="true" gear="1"/>
    <motor name="FR_hip_joint" joint="FR_hip_joint" ctrlrange="-91.0035 91.0035" ctrllimited="true" gear="1"/>
    <motor name="FR_thigh_joint" joint="FR_thigh_joint" ctrlrange="-93.33 93.33" ctrllimited="true" gear="1"/>
    <motor name="FR_calf_joint" joint="FR_calf_joint" ctrlrange="-140.0 140.0" ctrllimited="true" gear="1"/>
    <motor name="joint1" joint="joint1" ctrlrange="-30.0 30.0" ctrllimited="true" gear="1"/>
    <motor name="joint2" joint="joint2" ctrlrange="-60.0 60.0" ctrllimited="true" gear="1"/>
    <motor name="joint3" joint="joint3" ctrlrange="-30.0 30.0" ctrllimited="true" gear="1"/>
    <motor name="joint4" joint="joint4" ctrlrange="-30.0 30.0" ctrllimited="true" gear="1"/>
    <motor name="joint5" joint="joint5" ctrlrange="-30.0 30.0" ctrllimited="true" gear="1"/>
    <motor name="joint6" joint="joint6" ctrlrange="-30.0 30.0" ctrllimited="true" gear="1"/>
  </actuator>
  <custom>
    <numeric name="velocity_limit:RL_hip_joint" data="19.69"/>
    <numeric name="velocity_limit:RL_thigh_joint" data="23.32"/>
    <numeric name="velocity_limit:RL_calf_joint" data="15.55"/>
    <numeric name="velocity_limit:RR_hip_joint" data="19.69"/>
    <numeric name="velocity_limit:RR_thigh_joint" data="23.32"/>
    <numeric name="velocity_limit:RR_calf_joint" data="15.55"/>
    <numeric name="velocity_limit:FL_hip_joint" data="19.69"/>
    <numeric name="velocity_limit:FL_thigh_joint" data="23.32"/>
    <numeric name="velocity_limit:FL_calf_joint" data="15.55"/>
    <numeric name="velocity_limit:FR_hip_joint" data="19.69"/>
    <numeric name="velocity_limit:FR_thigh_joint" data="23.32"/>
    <numeric name="velocity_limit:FR_calf_joint" data="15.55"/>
    <numeric name="velocity_limit:joint1" data="3.1415"/>
    <numeric name="velocity_limit:joint2" data="3.1415"/>
    <numeric name="velocity_limit:joint3" data="3.1415"/>
    <numeric name="velocity_limit:joint4" data="3.1415"/>
    <numeric name="velocity_limit:joint5" data="3.1415"/>
    <numeric name="velocity_limit:joint6" data="3.1415"/>
  </custom>
</mujoco>
