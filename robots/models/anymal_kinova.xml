<!--
anymal_kinova: imported from example-robot-data://anymal_b_simple_description/robots/anymal-kinova.urdf by legged-waiter's URDF import (robots/urdf_import.py).
ANYmal B simple description (ANYbotics, BSD-3-Clause) and Kinova Jaco2 description (Kinova, BSD) as packaged by example-robot-data (BSD-3-Clause)
-->
<mujoco model="anymal_kinova">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <default>
    <joint armature="0" damping="0"/>
    <geom contype="2" conaffinity="1" condim="3" friction="0.001 0.005 0.0001" rgba="0.7 0.7 0.7 1"/>
    <site group="3" rgba="1 0 0 1"/>
  </default>
  <worldbody>
    <body name="base" pos="0 0 0">
      <freejoint name="root"/>
      <inertial pos="0.01276727913583674 -0.0011650571133804794 0.05443685063646832" quat="0.732988296910756 0.6798118649211111 -0.016407601827400923 0.017741913837696223" mass="17.690448758" diaginertia="0.22660599956063351 0.7011859859991064 0.725187582260545"/>
      <geom name="base" type="box" size="0.2655 0.135 0.12" pos="0 0 0.08" quat="1.0 0 0 0"/>
      <geom name="base_1" type="cylinder" size="0.05 0.05" pos="0.227 0.116 0" quat="0.7071067811882789 0 0.7071067811848164 0"/>
      <geom name="base_2" type="cylinder" size="0.05 0.05" pos="0.227 -0.116 0" quat="0.7071067811882789 0 0.7071067811848164 0"/>
      <geom name="base_3" type="cylinder" size="0.05 0.05" pos="-0.227 0.116 0" quat="0.7071067811882789 0 0.7071067811848164 0"/>
      <geom name="base_4" type="cylinder" size="0.05 0.05" pos="-0.227 -0.116 0" quat="0.7071067811882789 0 0.7071067811848164 0"/>
      <geom name="base_5" type="box" size="0.05 0.05 0.035" pos="0.2155 0 -0.09" quat="1.0 0 0 0"/>
      <geom name="base_6" type="box" size="0.05 0.05 0.035" pos="-0.2155 0 -0.09" quat="1.0 0 0 0"/>
      <geom name="base_7" type="box" size="0.2655 0.01 0.035" pos="0 0 -0.09" quat="1.0 0 0 0"/>
      <site name="base_inertia" pos="0 0 0" quat="1.0 0 0 0" size="0.01"/>
      <site name="imu_link" pos="0.038 0.06245 0.1837" quat="-1.0341155355510722e-13 0 1.0 0" size="0.01"/>
      <geom name="imu_link" type="box" size="0.029 0.029 0.011" pos="0.03799999999999772 0.06245 0.1727" quat="-1.0341155355510722e-13 0 1.0 0"/>
      <site name="jaco_front_hatch_support_v2" pos="0.2692 0 0.06713" quat="1.0 0 0 0" size="0.01"/>
      <geom name="jaco_front_hatch_support_v2" type="sphere" size="0.031" pos="0.2692 0 0.09037999999999999" quat="1.0 0 0 0"/>
      <site name="jaco_mounting_block" pos="0.3142 0 0.059503999999999994" quat="1.0 0 0 0" size="0.01"/>
      <geom name="jaco_mounting_block" type="sphere" size="0.031" pos="0.3142 0 0.082754" quat="1.0 0 0 0"/>
      <site name="j2s6s200_link_base" pos="0.3142 0 0.059503999999999994" quat="0.7071067811882789 0 0 0.7071067811848164" size="0.01"/>
      <geom name="j2s6s200_link_base" type="box" size="0.06999982571406875 0.03464101615137754 0.03464101615137754" pos="0.3142 0 0.185004" quat="0.5000000000012241 -0.49999999999877587 0.5000000000012241 0.49999999999877587"/>
      <body name="RH_HIP" pos="-0.277 -0.116 0" quat="1.0 0 0 0">
        <inertial pos="-0.064516258147 0.0037871017020000004 -0.000152184388" quat="0.6870710231306544 -0.07257530250431023 -0.722710538427314 -0.018860336335958863" mass="1.42462064" diaginertia="0.001977582982614994 0.0023024880410333036 0.0024334107857217034"/>
        <joint name="RH_HAA" type="hinge" axis="1.0 0 0" range="-9.42 9.42"/>
        <geom name="RH_HIP" type="cylinder" size="0.08 0.05" pos="-0.0635 0.009 0" quat="0.7071067811882789 -0.7071067811848164 0 0"/>
        <geom name="RH_HIP_1" type="cylinder" size="0.045 0.015" pos="-0.0635 0.074 0" quat="0.7071067811882789 -0.7071067811848164 0 0"/>
        <body name="RH_THIGH" pos="-0.0635 -0.041 0" quat="1.0 0 0 0">
          <inertial pos="0.003897968082 -0.054226618537 -0.21458337379500003" quat="0.4248973229951606 0.5516993450591573 0.5144755298214171 -0.5004048628738686" mass="1.634976467" diaginertia="0.0022830178320809363 0.01204268467945117 0.012269681468077892"/>
          <joint name="RH_HFE" type="hinge" axis="0 1.0 0" range="-9.42 9.42"/>
          <geom name="RH_THIGH" type="box" size="0.04 0.02 0.125" pos="0 -0.035 -0.125" quat="0.9973730259718263 -0.07243650366909361 0 0"/>
          <geom name="RH_THIGH_1" type="cylinder" size="0.06 0.06" pos="0 -0.069 -0.25" quat="0.7071067811882789 0.7071067811848164 0 0"/>
          <geom name="RH_THIGH_2" type="cylinder" size="0.066 0.06" pos="0 0.005 0" quat="0.6540288870892167 -0.7564695729854841 0 0"/>
          <body name="RH_SHANK" pos="0 -0.109 -0.25" quat="1.0 0 0 0">
            <inertial pos="-0.05885169240371904 0.010850733141026957 -0.09870488633304345" quat="0.4442727751331527 0.43616249327154416 0.5830271776816559 -0.5219801632468425" mass="0.34837506900000004" diaginertia="0.0006750260418347161 0.007237827582249759 0.007773389187772064"/>
            <joint name="RH_KFE" type="hinge" axis="0 1.0 0" range="-9.42 9.42"/>
            <geom name="RH_SHANK" type="box" size="0.04 0.035 0.065" pos="-0.065 0.015 0.01" quat="0.7071067811882789 0 0.7071067811848164 0"/>
            <site name="RH_ADAPTER" pos="-0.1 0.02 0" quat="1.0 0 0 0" size="0.01"/>
            <geom name="RH_ADAPTER" type="cylinder" size="0.015 0.160625" pos="-0.1 0.02 -0.160625" quat="1.0 0 0 0"/>
            <site name="RH_FOOT" pos="-0.1 0.02 -0.32125" quat="1.0 0 0 0" size="0.01"/>
            <geom name="RH_FOOT" type="sphere" size="0.031" pos="-0.1 0.02 -0.298" quat="1.0 0 0 0"/>
          </body>
        </body>
      </body>
      <body name="LH_HIP" pos="-0.277 0.116 0" quat="1.0 0 0 0">
        <inertial pos="-0.064516258147 -0.0037871017020000004 -0.000152184388" quat="0.01886033633595883 0.722710538427314 0.07257530250431023 -0.6870710231306544" mass="1.42462064" diaginertia="0.001977582982614994 0.0023024880410333036 0.0024334107857217034"/>
        <joint name="LH_HAA" type="hinge" axis="1.0 0 0" range="-9.42 9.42"/>
        <geom name="LH_HIP" type="cylinder" size="0.08 0.05" pos="-0.0635 -0.009 0" quat="0.7071067811882789 -0.7071067811848164 0 0"/>
        <geom name="LH_HIP_1" type="cylinder" size="0.045 0.015" pos="-0.0635 -0.074 0" quat="0.7071067811882789 -0.7071067811848164 0 0"/>
        <body name="LH_THIGH" pos="-0.0635 0.041 0" quat="1.0 0 0 0">
          <inertial pos="0.003897968082 0.054226618537 -0.21458337379500003" quat="0.5516993450591573 0.4248973229951606 0.5004048628738686 -0.5144755298214171" mass="1.634976467" diaginertia="0.0022830178320809363 0.01204268467945117 0.012269681468077892"/>
          <joint name="LH_HFE" type="hinge" axis="0 1.0 0" range="-9.42 9.42"/>
          <geom name="LH_THIGH" type="box" size="0.04 0.02 0.125" pos="0 0.035 -0.125" quat="0.9973730259718263 0.07243650366909361 0 0"/>
          <geom name="LH_THIGH_1" type="cylinder" size="0.06 0.06" pos="0 0.069 -0.25" quat="0.7071067811882789 0.7071067811848164 0 0"/>
          <geom name="LH_THIGH_2" type="cylinder" size="0.066 0.06" pos="0 -0.005 0" quat="0.6540288870892167 0.7564695729854841 0 0"/>
          <body name="LH_SHANK" pos="0 0.109 -0.25" quat="1.0 0 0 0">
            <inertial pos="-0.05885169240371904 -0.01085073432556275 -0.09870488633304345" quat="-0.43616249946630853 -0.44427276904034646 -0.5219801689594007 0.5830271725757222" mass="0.34837506900000004" diaginertia="0.0006750260468138225 0.0072378275916688785 0.007773389188476087"/>
            <joint name="LH_KFE" type="hinge" axis="0 1.0 0" range="-9.42 9.42"/>
            <geom name="LH_SHANK" type="box" size="0.04 0.035 0.065" pos="-0.065 -0.015 0.01" quat="0.7071067811882789 0 0.7071067811848164 0"/>
            <site name="LH_ADAPTER" pos="-0.1 -0.02 0" quat="1.0 0 0 0" size="0.01"/>
            <geom name="LH_ADAPTER" type="cylinder" size="0.015 0.160625" pos="-0.1 -0.02 -0.160625" quat="1.0 0 0 0"/>
            <site name="LH_FOOT" pos="-0.1 -0.02 -0.32125" quat="1.0 0 0 0" size="0.01"/>
            <geom name="LH_FOOT" type="sphere" size="0.031" pos="-0.1 -0.02 -0.298" quat="1.0 0 0 0"/>
          </body>
        </body>
      </body>
      <body name="RF_HIP" pos="0.277 -0.116 0" quat="1.0 0 0 0">
        <inertial pos="0.064516258147 0.0037871017020000004 -0.000152184388" quat="0.722710538427314 0.01886033633595883 -0.6870710231306544 0.07257530250431023" mass="1.42462064" diaginertia="0.001977582982614994 0.0023024880410333036 0.0024334107857217034"/>
        <joint name="RF_HAA" type="hinge" axis="1.0 0 0" range="-9.42 9.42"/>
        <geom name="RF_HIP" type="cylinder" size="0.08 0.05" pos="0.0635 0.009 0" quat="0.7071067811882789 0.7071067811848164 0 0"/>
        <geom name="RF_HIP_1" type="cylinder" size="0.045 0.015" pos="0.0635 0.074 0" quat="0.7071067811882789 0.7071067811848164 0 0"/>
        <body name="RF_THIGH" pos="0.0635 -0.041 0" quat="1.0 0 0 0">
          <inertial pos="-0.003897968082 -0.054226618537 -0.21458337379500003" quat="0.500404862873869 0.514475529821417 0.5516993450591572 -0.42489732299516075" mass="1.634976467" diaginertia="0.0022830178320809363 0.01204268467945117 0.012269681468077892"/>
          <joint name="RF_HFE" type="hinge" axis="0 1.0 0" range="-9.42 9.42"/>
          <geom name="RF_THIGH" type="box" size="0.04 0.02 0.125" pos="0 -0.035 -0.125" quat="0.9973730259718263 -0.07243650366909361 0 0"/>
          <geom name="RF_THIGH_1" type="cylinder" size="0.06 0.06" pos="0 -0.069 -0.25" quat="0.7071067811882789 0.7071067811848164 0 0"/>
          <geom name="RF_THIGH_2" type="cylinder" size="0.066 0.06" pos="0 0.005 0" quat="0.6540288870892167 -0.7564695729854841 0 0"/>
          <body name="RF_SHANK" pos="0 -0.109 -0.25" quat="1.0 0 0 0">
            <inertial pos="0.058851691706838606 0.010850733141026957 -0.09870488633304345" quat="0.5219801624134286 0.5830271773151384 0.43616249379819716 -0.44427277607628696" mass="0.34837506900000004" diaginertia="0.0006750260292505992 0.0072378275748413295 0.007773389167805362"/>
            <joint name="RF_KFE" type="hinge" axis="0 1.0 0" range="-9.42 9.42"/>
            <geom name="RF_SHANK" type="box" size="0.04 0.035 0.065" pos="0.065 0.015 0.01" quat="0.7071067811882789 0 0.7071067811848164 0"/>
            <site name="RF_ADAPTER" pos="0.1 0.02 0" quat="1.0 0 0 0" size="0.01"/>
            <geom name="RF_ADAPTER" type="cylinder" size="0.015 0.160625" pos="0.1 0.02 -0.160625" quat="1.0 0 0 0"/>
            <site name="RF_FOOT" pos="0.1 0.02 -0.32125" quat="1.0 0 0 0" size="0.01"/>
            <geom name="RF_FOOT" type="sphere" size="0.031" pos="0.1 0.02 -0.298" quat="1.0 0 0 0"/>
          </body>
        </body>
      </body>
      <body name="LF_HIP" pos="0.277 0.116 0" quat="1.0 0 0 0">
        <inertial pos="0.064516258147 -0.0037871017020000004 -0.000152184388" quat="0.07257530250431023 -0.6870710231306544 0.01886033633595883 0.722710538427314" mass="1.42462064" diaginertia="0.001977582982614994 0.0023024880410333036 0.0024334107857217034"/>
        <joint name="LF_HAA" type="hinge" axis="1.0 0 0" range="-9.42 9.42"/>
        <geom name="LF_HIP" type="cylinder" size="0.08 0.05" pos="0.0635 -0.009 0" quat="0.7071067811882789 0.7071067811848164 0 0"/>
        <geom name="LF_HIP_1" type="cylinder" size="0.045 0.015" pos="0.0635 -0.074 0" quat="0.7071067811882789 0.7071067811848164 0 0"/>
        <body name="LF_THIGH" pos="0.0635 0.041 0" quat="1.0 0 0 0">
          <inertial pos="-0.003897968082 0.054226618537 -0.21458337379500003" quat="0.5144755298214173 0.5004048628738686 0.4248973229951607 -0.5516993450591573" mass="1.634976467" diaginertia="0.0022830178320809363 0.01204268467945117 0.012269681468077892"/>
          <joint name="LF_HFE" type="hinge" axis="0 1.0 0" range="-9.42 9.42"/>
          <geom name="LF_THIGH" type="box" size="0.04 0.02 0.125" pos="0 0.035 -0.125" quat="0.9973730259718263 0.07243650366909361 0 0"/>
          <geom name="LF_THIGH_1" type="cylinder" size="0.06 0.06" pos="0 0.069 -0.25" quat="0.7071067811882789 0.7071067811848164 0 0"/>
          <geom name="LF_THIGH_2" type="cylinder" size="0.066 0.06" pos="0 -0.005 0" quat="0.6540288870892167 0.7564695729854841 0 0"/>
          <body name="LF_SHANK" pos="0 0.109 -0.25" quat="1.0 0 0 0">
            <inertial pos="0.058851691706838606 -0.01085073432556275 -0.09870488633304345" quat="0.5830271739308124 0.5219801661923709 0.4442727714855989 -0.4361624984756715" mass="0.34837506900000004" diaginertia="0.0006750260343047605 0.007237827583719603 0.007773389168975173"/>
            <joint name="LF_KFE" type="hinge" axis="0 1.0 0" range="-9.42 9.42"/>
            <geom name="LF_SHANK" type="box" size="0.04 0.035 0.065" pos="0.065 -0.015 0.01" quat="0.7071067811882789 0 0.7071067811848164 0"/>
            <site name="LF_ADAPTER" pos="0.1 -0.02 0" quat="1.0 0 0 0" size="0.01"/>
            <geom name="LF_ADAPTER" type="cylinder" size="0.015 0.160625" pos="0.1 -0.02 -0.160625" quat="1.0 0 0 0"/>
            <site name="LF_FOOT" pos="0.1 -0.02 -0.32125" quat="1.0 0 0 0" size="0.01"/>
            <geom name="LF_FOOT" type="sphere" size="0.031" pos="0.1 -0.02 -0.298" quat="1.0 0 0 0"/>
          </body>
        </body>
      </body>
      <body name="j2s6s200_link_1" pos="0.3142 0 0.216254" quat="-7.312301077203117e-14 -0.7071067811848163 0.7071067811882787 -7.312301077167311e-14">
        <inertial pos="0 -0.002 -0.0605" quat="0.7071067811865476 0 0.7071067811865475 0" mass="0.7477" diaginertia="0.00059816 0.00152031725204 0.00152031725204"/>
        <joint name="j2s6s200_joint_1" type="hinge" axis="0 0 1.0" range="-6.28318530718 6.28318530718"/>
        <geom name="j2s6s200_link_1" type="box" size="0.06999982571406874 0.034641016151377546 0.034641016151377546" pos="0 -0.002 -0.0605" quat="0.7071067811865476 0 0.7071067811865475 0"/>
        <body name="j2s6s200_link_2" pos="0 0.0016 -0.11875" quat="-7.312301077203117e-14 7.312301077167311e-14 -0.7071067811848163 0.7071067811882787">
          <inertial pos="0 -0.2065 -0.01" quat="0.7071067811865476 0 0 -0.7071067811865475" mass="0.99" diaginertia="0.000792 0.010502207991 0.010502207991"/>
          <joint name="j2s6s200_joint_2" type="hinge" axis="0 0 1.0" range="0.820304748437 5.46288055874"/>
          <geom name="j2s6s200_link_2" type="box" size="0.17499963628533632 0.03464101615137753 0.03464101615137753" pos="0 -0.2065 -0.01" quat="0.7071067811865476 0 0 -0.7071067811865475"/>
          <body name="j2s6s200_link_3" pos="0 -0.41 0" quat="-1.0341155355510722e-13 0 1.0 0">
            <inertial pos="0 0.081 -0.0086" quat="0.7071067811865476 0 0 -0.7071067811865475" mass="0.6763" diaginertia="0.000304335 0.00142022431908 0.00142022431908"/>
            <joint name="j2s6s200_joint_3" type="hinge" axis="0 0 1.0" range="0.331612557879 5.9515727493"/>
            <geom name="j2s6s200_link_3" type="box" size="0.07499983199981185 0.02598076211353316 0.02598076211353316" pos="0 0.081 -0.0086" quat="0.7071067811865476 0 0 -0.7071067811865475"/>
            <body name="j2s6s200_link_4" pos="0 0.2073 -0.0114" quat="-7.312301077203117e-14 7.312301077167311e-14 -0.7071067811848163 0.7071067811882787">
              <inertial pos="0 0.0028848942000000003 -0.0541932613" quat="0.7071067811865476 0 0.7071067811865475 0" mass="0.463" diaginertia="9.26e-05 0.0004321316048 0.0004321316048"/>
              <joint name="j2s6s200_joint_4" type="hinge" axis="0 0 1.0" range="-6.28318530718 6.28318530718"/>
              <geom name="j2s6s200_link_4" type="box" size="0.04999988799987456 0.01732050807568877 0.01732050807568877" pos="0 0.0028848942 -0.0541932613" quat="0.7071067811865476 0 0.7071067811865475 0"/>
              <body name="j2s6s200_link_5" pos="0 0 -0.10375" quat="-7.312301077203117e-14 -7.312301077167311e-14 0.7071067811848163 0.7071067811882787">
                <inertial pos="0 0.0497208855 -0.0028562765" quat="0.7071067811865476 0 0 -0.7071067811865475" mass="0.463" diaginertia="9.26e-05 0.0004321316048 0.0004321316048"/>
                <joint name="j2s6s200_joint_5" type="hinge" axis="0 0 1.0" range="0.523598775598 5.75958653158"/>
                <geom name="j2s6s200_link_5" type="box" size="0.04999988799987456 0.01732050807568877 0.01732050807568877" pos="0 0.0497208855 -0.0028562765" quat="0.7071067811865476 0 0 -0.7071067811865475"/>
                <body name="j2s6s200_link_6" pos="0 0.10375 0" quat="-7.312301077203117e-14 7.312301077167311e-14 -0.7071067811848163 0.7071067811882787">
                  <inertial pos="-9.699321047527162e-05 -1.0516024951362799e-19 -0.06320960489521213" quat="0.5673454364567685 -0.422041651652813 -0.42204165165427293 0.5673454364589336" mass="1.031" diaginertia="0.0006119140725920365 0.0007758125877743323 0.0008037802384423362"/>
                  <joint name="j2s6s200_joint_6" type="hinge" axis="0 0 1.0" range="-6.28318530718 6.28318530718"/>
                  <geom name="j2s6s200_link_6" type="box" size="0.029685217216859325 0.029685217216859325 0.012853913294001049" pos="0 0 -0.06" quat="1.0 0 0 0"/>
                  <site name="j2s6s200_end_effector" pos="0 0 -0.16" quat="-7.312301077203118e-14 0.7071067811882789 -7.312301077167312e-14 -0.7071067811848164" size="0.01"/>
                  <site name="j2s6s200_link_finger_1" pos="-0.0025 0.03095 -0.11482" quat="-0.31440455031560316 0.6333638596737597 0.3144045504455104 -0.6333638596092753" size="0.01"/>
                  <geom name="j2s6s200_link_finger_1" type="box" size="0.014999968399966715 0.0034641016151377543 0.0034641016151377543" pos="-0.002500000000000061 0.04847365819757391 -0.1281211805256" quat="-0.44463517921999846 0.8957117602220035 9.185834017196545e-11 4.559732363055979e-11"/>
                  <site name="j2s6s200_link_finger_tip_1" pos="-0.002500000000615439 0.06781111373954782 -0.13903277129698538" quat="-0.31440455031560316 0.6333638596737597 0.3144045504455104 -0.6333638596092753" size="0.01"/>
                  <geom name="j2s6s200_link_finger_tip_1" type="box" size="0.014999968399966715 0.0034641016151377543 0.0034641016151377543" pos="-0.0025000000006155003 0.08533477193712173 -0.15233395182258538" quat="-0.44463517921999846 0.8957117602220035 9.185834017196545e-11 4.559732363055979e-11"/>
                  <site name="j2s6s200_link_finger_2" pos="-0.0025 -0.03095 -0.11482" quat="0.6333638596092742 -0.31440455044550825 0.6333638596737609 -0.3144045503156054" size="0.01"/>
                  <geom name="j2s6s200_link_finger_2" type="box" size="0.014999968399966715 0.0034641016151377543 0.0034641016151377543" pos="-0.002500000000000061 -0.04847365819757391 -0.1281211805256" quat="-4.559887606599063e-11 -9.185521281106966e-11 0.8957117602220035 -0.44463517921999846"/>
                  <site name="j2s6s200_link_finger_tip_2" pos="-0.0024999999993848185 -0.06781111373954782 -0.13903277129698538" quat="0.6333638596092742 -0.31440455044550825 0.6333638596737609 -0.3144045503156054" size="0.01"/>
                  <geom name="j2s6s200_link_finger_tip_2" type="box" size="0.014999968399966715 0.0034641016151377543 0.0034641016151377543" pos="-0.0024999999993848797 -0.08533477193712173 -0.15233395182258538" quat="-4.559887606599063e-11 -9.185521281106966e-11 0.8957117602220035 -0.44463517921999846"/>
                  <body name="tray" pos="0 0 -0.16" quat="-7.312301077203118e-14 0.7071067811882789 -7.312301077167312e-14 -0.7071067811848164">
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
    <motor name="RH_HAA" joint="RH_HAA" ctrlrange="-80.0 80.0" ctrllimited="true" gear="1"/>
    <motor name="RH_HFE" joint="RH_HFE" ctrlrange="-80.0 80.0" ctrllimited="true" gear="1"/>
    <motor name="RH_KFE" joint="RH_KFE" ctrlrange="-80.0 80.0" ctrllimited="true" gear="1"/>
    <motor name="LH_HAA" joint="LH_HAA" ctrlrange="-80.0 80.0" ctrllimited="true" gear="1"/>
    <motor name="LH_HFE" joint="LH_HFE" ctrlrange="-80.0 80.0" ctrllimited="true" gear="1"/>
    <motor name="LH_KFE" joint="LH_KFE" ctrlrange="-80.0 80.0" ctrllimited="true" gear="1"/>
    <motor name="RF_HAA" joint="RF_HAA" ctrlrange="-80.0 80.0" ctrllimited="true" gear="1"/>
    <motor name="RF_HFE" joint="RF_HFE" ctrlrange="-80.0 80.0" ctrllimited="true" gear="1"/>
    <motor name="RF_KFE" joint="RF_KFE" ctrlrange="-80.0 80.0" ctrllimited="true" gear="1"/>
    <motor name="LF_HAA" joint="LF_HAA" ctrlrange="-80.0 80.0" ctrllimited="true" gear="1"/>
    <motor name="LF_HFE" joint="LF_HFE" ctrlrange="-80.0 80.0" ctrllimited="true" gear="1"/>
    <motor name="LF_KFE" joint="LF_KFE" ctrlrange="-80.0 80.0" ctrllimited="true" gear="1"/>
    <motor name="j2s6s200_joint_1" joint="j2s6s200_joint_1" ctrlrange="-40.0 40.0" ctrllimited="true" gear="1"/>
    <motor name="j2s6s200_joint_2" joint="j2s6s200_joint_2" ctrlrange="-80.0 80.0" ctrllimited="true" gear="1"/>
    <motor name="j2s6s200_joint_3" joint="j2s6s200_joint_3" ctrlrange="-40.0 40.0" ctrllimited="true" gear="1"/>
    <motor name="j2s6s200_joint_4" joint="j2s6s200_joint_4" ctrlrange="-20.0 20.0" ctrllimited="true" gear="1"/>
    <motor name="j2s6s200_joint_5" joint="j2s6s200_joint_5" ctrlrange="-20.0 20.0" ctrllimited="true" gear="1"/>
    <motor name="j2s6s200_joint_6" joint="j2s6s200_joint_6" ctrlrange="-20.0 20.0" ctrllimited="true" gear="1"/>
  </actuator>
  <custom>
    <numeric name="velocity_limit:RH_HAA" data="15.0"/>
    <numeric name="velocity_limit:RH_HFE" data="15.0"/>
    <numeric name="velocity_limit:RH_KFE" data="15.0"/>
    <numeric name="velocity_limit:LH_HAA" data="15.0"/>
    <numeric name="velocity_limit:LH_HFE" data="15.0"/>
    <numeric name="velocity_limit:LH_KFE" data="15.0"/>
    <numeric name="velocity_limit:RF_HAA" data="15.0"/>
    <numeric name="velocity_limit:RF_HFE" data="15.0"/>
    <numeric name="velocity_limit:RF_KFE" data="15.0"/>
    <numeric name="velocity_limit:LF_HAA" data="15.0"/>
    <numeric name="velocity_limit:LF_HFE" data="15.0"/>
    <numeric name="velocity_limit:LF_KFE" data="15.0"/>
    <numeric name="velocity_limit:j2s6s200_joint_1" data="0.628318530718"/>
    <numeric name="velocity_limit:j2s6s200_joint_2" data="0.628318530718"/>
    <numeric name="velocity_limit:j2s6s200_joint_3" data="0.628318530718"/>
    <numeric name="velocity_limit:j2s6s200_joint_4" data="0.837758040957"/>
    <numeric name="velocity_limit:j2s6s200_joint_5" data="0.837758040957"/>
    <numeric name="velocity_limit:j2s6s200_joint_6" data="0.837758040957"/>
  </custom>
</mujoco>
