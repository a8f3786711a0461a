<?xml version="1.0"?>
<!-- jet-humanoid: the default robot of jetsim. A 23-DoF jet-powered humanoid with the published
     kinematics and lumped mass properties of the iRonCub-Mk1_1 (see README.md beside this file),
     primitive geometry only. The <visual> elements were redrawn after the export as a humanoid with jets
     (docs/decisions/027-faster-frames.md); inertials, collisions, joints and frames are the export's. -->
<robot name="jet-humanoid">
  <link name="root_link">
    <inertial>
      <origin xyz="0.024882099999999994 0.00010394699999999019 -0.044080600000000011" rpy="0 0 0"/>
      <mass value="5.0914299999999999"/>
      <inertia ixx="0.024912400000000001" ixy="-1.5545799999995137e-05" ixz="0.0017096799999999979" iyy="0.0139679" iyz="5.9348800000007657e-06" izz="0.020211199999999999"/>
    </inertial>
    <visual>
      <origin xyz="0.012 0.0 -0.062" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.115 0.165 0.085"/></geometry>
      <material name="root_link_0"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.012 0.0 -0.12" rpy="-1.570796 -1.570796 0.0"/>
      <geometry><cylinder radius="0.036" length="0.18"/></geometry>
      <material name="root_link_1"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="l_hip_1">
    <inertial>
      <origin xyz="-0.00051079999999999182 0.038092299999999982 -8.2999999999999741e-05" rpy="0 0 0"/>
      <mass value="0.91972500000000001"/>
      <inertia ixx="0.00057898200000000002" ixy="-9.6451400000007793e-07" ixz="-1.0602799999999969e-06" iyy="0.00040453899999999998" iyz="1.18502e-06" izz="0.00057331500000000002"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.02955 0.0" rpy="-1.570796 1.570796 0.0"/>
      <geometry><cylinder radius="0.04" length="0.0691"/></geometry>
      <material name="l_hip_1_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="l_hip_2">
    <inertial>
      <origin xyz="-0.0010706384100671502 9.649107633913809e-05 -0.053522917515524703" rpy="0 0 0"/>
      <mass value="0.54219899999999999"/>
      <inertia ixx="0.010450952123552104" ixy="-7.6749014607361897e-08" ixz="7.3452412293012963e-06" iyy="0.010618856189212695" iyz="1.8236958658504449e-06" izz="0.010279841479709203"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.03435" rpy="3.141593 0.0 -1.570796"/>
      <geometry><cylinder radius="0.04" length="0.0887"/></geometry>
      <material name="l_hip_2_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="l_upper_leg">
    <inertial>
      <origin xyz="0.0033868999999999913 0.00010179999999998524 -0.078916000000000014" rpy="0 0 0"/>
      <mass value="2.1684000000000001"/>
      <inertia ixx="0.0077654145346884125" ixy="-4.7651012250345302e-06" ixz="-0.00016405457894194374" iyy="0.0077761274071817942" iyz="-0.00014893806511719564" izz="0.001753647693486041"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.055412" rpy="3.141593 0.0 -1.570796"/>
      <geometry><cylinder radius="0.047" length="0.150825"/></geometry>
      <material name="l_upper_leg_0"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
  </link>
  <link name="l_lower_leg">
    <inertial>
      <origin xyz="0.00099979999999999514 0.0034968999999999695 -0.088567000000000007" rpy="0 0 0"/>
      <mass value="1.8324"/>
      <inertia ixx="0.005687448808126723" ixy="8.414880319886146e-05" ixz="-0.00029014597407562626" iyy="0.0052729239781857187" iyz="-0.00029820080035259679" izz="0.0018943923873043853"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 3.141593"/>
      <geometry><sphere radius="0.042"/></geometry>
      <material name="l_lower_leg_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0 0.0 -0.09275" rpy="3.141593 0.0 -1.570796"/>
      <geometry><cylinder radius="0.04" length="0.1555"/></geometry>
      <material name="l_lower_leg_1"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.012 0.0 -0.075" rpy="0.0 0.0 3.141593"/>
      <geometry><box size="0.05 0.07 0.09"/></geometry>
      <material name="l_lower_leg_2"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
  </link>
  <link name="l_ankle_1">
    <inertial>
      <origin xyz="0.015153099999999989 0.00090200000000001401 4.1999999999986493e-05" rpy="0 0 0"/>
      <mass value="0.67979999999999996"/>
      <inertia ixx="0.0003076030453774591" ixy="3.0466510577589965e-05" ixz="2.57265834141302e-06" iyy="0.00040447429734460005" iyz="-1.1322603878053538e-06" izz="0.0004478873540695352"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 3.141593"/>
      <geometry><sphere radius="0.032"/></geometry>
      <material name="l_ankle_1_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="l_ankle_2">
    <inertial>
      <origin xyz="0.018294438291903893 0.0031767701819191679 -0.050820547590612442" rpy="0 0 0"/>
      <mass value="0.64809000000000005"/>
      <inertia ixx="0.010346247585091846" ixy="3.3561041221453564e-05" ixz="8.2696155007511379e-05" iyy="0.011412261363427555" iyz="1.7095033114991721e-05" izz="0.011553594927476452"/>
    </inertial>
    <visual>
      <origin xyz="0.0265 0.005 -0.0575" rpy="0.0 0.0 3.141593"/>
      <geometry><box size="0.165 0.078 0.014"/></geometry>
      <material name="l_ankle_2_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0215 0.005 -0.0345" rpy="0.0 0.0 3.141593"/>
      <geometry><box size="0.15 0.07 0.032"/></geometry>
      <material name="l_ankle_2_1"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0 0.0 -0.025" rpy="0.0 0.0 3.141593"/>
      <geometry><box size="0.06 0.06 0.03"/></geometry>
      <material name="l_ankle_2_2"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.026499999999999996 0.0049999999999999984 -0.065000000000000002" rpy="3.1415926535897931 -0 0"/>
      <geometry><box size="0.16 0.071999999999999995 0.001"/></geometry>
    </collision>
  </link>
  <link name="r_hip_1">
    <inertial>
      <origin xyz="-0.00051450000000001495 -0.038075299999999986 -7.099999999998774e-05" rpy="0 0 0"/>
      <mass value="0.91997799999999996"/>
      <inertia ixx="0.00058002499999999996" ixy="1.1105499999999224e-06" ixz="-7.6947399999999823e-07" iyy="0.000404268" iyz="-1.2685199999999991e-06" izz="0.00057474100000000003"/>
    </inertial>
    <visual>
      <origin xyz="0.0 -0.02955 0.0" rpy="1.570796 -1.570796 0.0"/>
      <geometry><cylinder radius="0.04" length="0.0691"/></geometry>
      <material name="r_hip_1_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="r_hip_2">
    <inertial>
      <origin xyz="-0.00096140040596603353 7.5504592791950632e-05 -0.053748472703882041" rpy="0 0 0"/>
      <mass value="0.53945399999999999"/>
      <inertia ixx="0.010445049397466898" ixy="7.0394763436347438e-08" ixz="2.9012194389913435e-06" iyy="0.010610291951721777" iyz="1.2845304033379708e-06" izz="0.010277117603965193"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.03435" rpy="3.141593 0.0 -1.570796"/>
      <geometry><cylinder radius="0.04" length="0.0887"/></geometry>
      <material name="r_hip_2_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="r_upper_leg">
    <inertial>
      <origin xyz="0.0033999999999999933 -2.9100000000018e-05 -0.078953999999999996" rpy="0 0 0"/>
      <mass value="2.1635"/>
      <inertia ixx="0.0077581397411668595" ixy="6.576333365504114e-06" ixz="-0.00016388268004075698" iyy="0.0077705029312875665" iyz="0.00015544502130009121" izz="0.001750687934586949"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.055412" rpy="3.141593 0.0 -1.570796"/>
      <geometry><cylinder radius="0.047" length="0.150825"/></geometry>
      <material name="r_upper_leg_0"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
  </link>
  <link name="r_lower_leg">
    <inertial>
      <origin xyz="0.0012363999999999917 -0.0035131000000000329 -0.08879400000000004" rpy="0 0 0"/>
      <mass value="1.8320000000000001"/>
      <inertia ixx="0.0056921258577832543" ixy="-6.9153825660201294e-05" ixz="-0.00032873071873207234" iyy="0.0052768714865410356" iyz="0.00028477462873653582" izz="0.0018929220081157446"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 3.141593"/>
      <geometry><sphere radius="0.042"/></geometry>
      <material name="r_lower_leg_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0 0.0 -0.09275" rpy="3.141593 0.0 -1.570796"/>
      <geometry><cylinder radius="0.04" length="0.1555"/></geometry>
      <material name="r_lower_leg_1"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.012 0.0 -0.075" rpy="0.0 0.0 3.141593"/>
      <geometry><box size="0.05 0.07 0.09"/></geometry>
      <material name="r_lower_leg_2"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
  </link>
  <link name="r_ankle_1">
    <inertial>
      <origin xyz="0.01514359999999999 -0.00086860000000001114 4.1999999999986493e-05" rpy="0 0 0"/>
      <mass value="0.68030000000000002"/>
      <inertia ixx="0.00030823593913944066" ixy="-3.0134946769058175e-05" ixz="2.5726697409004772e-06" iyy="0.00040461884893176308" iyz="7.4981928694506312e-07" izz="0.00044863365466369986"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 3.141593"/>
      <geometry><sphere radius="0.032"/></geometry>
      <material name="r_ankle_1_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="r_ankle_2">
    <inertial>
      <origin xyz="0.018253059513139124 -0.0031725331737624792 -0.050829251680586739" rpy="0 0 0"/>
      <mass value="0.64798800000000001"/>
      <inertia ixx="0.010346113033653549" ixy="-3.3444094094144816e-05" ixz="8.2391925620384801e-05" iyy="0.01140878472188105" iyz="-1.7215569481037228e-05" izz="0.011550253705167692"/>
    </inertial>
    <visual>
      <origin xyz="0.0265 -0.005 -0.0575" rpy="0.0 0.0 3.141593"/>
      <geometry><box size="0.165 0.078 0.014"/></geometry>
      <material name="r_ankle_2_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0215 -0.005 -0.0345" rpy="0.0 0.0 3.141593"/>
      <geometry><box size="0.15 0.07 0.032"/></geometry>
      <material name="r_ankle_2_1"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0 0.0 -0.025" rpy="0.0 0.0 3.141593"/>
      <geometry><box size="0.06 0.06 0.03"/></geometry>
      <material name="r_ankle_2_2"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.026499999999999996 -0.0050000000000000018 -0.065000000000000002" rpy="3.1415926535897931 -0 0"/>
      <geometry><box size="0.16 0.071999999999999995 0.001"/></geometry>
    </collision>
  </link>
  <link name="torso_1">
    <inertial>
      <origin xyz="0.027092135899999994 0.02914798 -0.00043979999999999714" rpy="0 0 0"/>
      <mass value="0.67144000000000004"/>
      <inertia ixx="0.00040911000000000002" ixy="-1.0452200000000001e-06" ixz="-1.0251599999999999e-06" iyy="0.00038414100000000001" iyz="6.5070800000000002e-06" izz="0.00029944500000000002"/>
    </inertial>
    <visual>
      <origin xyz="0.027046 0.0075 0.0" rpy="-1.570796 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.055"/></geometry>
      <material name="torso_1_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="torso_2">
    <inertial>
      <origin xyz="-0.00011350780926499999 0.036152500000000004 0.05709630000000001" rpy="0 0 0"/>
      <mass value="0.42568499999999998"/>
      <inertia ixx="0.00082923399999999998" ixy="2.37006e-08" ixz="9.2523100000000006e-08" iyy="0.00043651699999999998" iyz="-1.7481399999999999e-07" izz="0.00060480199999999999"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.028 0.057345" rpy="-1.570796 0.0 0.0"/>
      <geometry><cylinder radius="0.052" length="0.06"/></geometry>
      <material name="torso_2_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="chest">
    <inertial>
      <origin xyz="0.0008554373679457725 0.084753037360640993 -0.076650451281861778" rpy="0 0 0"/>
      <mass value="16.994032000000001"/>
      <inertia ixx="0.19071927401018524" ixy="0.00032372076453493145" ixz="-0.00051435583329859612" iyy="0.26427392226331414" iyz="-0.02659195707144292" izz="0.29028349822379285"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.058 0.002503" rpy="-1.570796 1.570796 0.0"/>
      <geometry><box size="0.12 0.17 0.12"/></geometry>
      <material name="chest_0"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0 0.093 0.004503" rpy="-1.570796 0.0 1.570796"/>
      <geometry><cylinder radius="0.038" length="0.2"/></geometry>
      <material name="chest_1"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0 0.0 0.006503" rpy="-1.570796 1.570796 0.0"/>
      <geometry><box size="0.1 0.13 0.04"/></geometry>
      <material name="chest_2"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0 0.1655 0.006503" rpy="-1.570796 0.0 0.0"/>
      <geometry><cylinder radius="0.028" length="0.095"/></geometry>
      <material name="chest_3"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0 0.263 0.010503" rpy="-1.570796 1.570796 0.0"/>
      <geometry><sphere radius="0.072"/></geometry>
      <material name="chest_4"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0 0.258 0.066503" rpy="-1.570796 1.570796 0.0"/>
      <geometry><box size="0.05 0.105 0.05"/></geometry>
      <material name="chest_5"><color rgba="0.06 0.06 0.08 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.027 0.261 0.085503" rpy="-1.570796 1.570796 0.0"/>
      <geometry><sphere radius="0.013"/></geometry>
      <material name="chest_6"><color rgba="0.95 0.97 1.0 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.027 0.261 0.085503" rpy="-1.570796 1.570796 0.0"/>
      <geometry><sphere radius="0.013"/></geometry>
      <material name="chest_7"><color rgba="0.95 0.97 1.0 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0 0.033 -0.090497" rpy="-1.570796 1.570796 0.0"/>
      <geometry><box size="0.07 0.2 0.17"/></geometry>
      <material name="chest_8"><color rgba="0.3 0.31 0.34 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0 -0.052 -0.115497" rpy="-1.570796 0.0 1.570796"/>
      <geometry><cylinder radius="0.014" length="0.24"/></geometry>
      <material name="chest_9"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0 0.088 -0.115497" rpy="-1.570796 0.0 1.570796"/>
      <geometry><cylinder radius="0.014" length="0.24"/></geometry>
      <material name="chest_10"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.17 0.0119 -0.115888" rpy="-1.570796 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.192"/></geometry>
      <material name="chest_11"><color rgba="0.6 0.62 0.66 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.17 0.1169 -0.115888" rpy="-1.570796 0.0 0.0"/>
      <geometry><cylinder radius="0.058" length="0.018"/></geometry>
      <material name="chest_12"><color rgba="0.78 0.79 0.82 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.17 0.1219 -0.115888" rpy="-1.570796 1.570796 0.0"/>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="chest_13"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.17 -0.0991 -0.115888" rpy="-1.570796 0.0 0.0"/>
      <geometry><cylinder radius="0.043" length="0.03"/></geometry>
      <material name="chest_14"><color rgba="0.28 0.28 0.3 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.17 0.0119 -0.115889" rpy="-1.570796 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.192"/></geometry>
      <material name="chest_15"><color rgba="0.6 0.62 0.66 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.17 0.1169 -0.115889" rpy="-1.570796 0.0 0.0"/>
      <geometry><cylinder radius="0.058" length="0.018"/></geometry>
      <material name="chest_16"><color rgba="0.78 0.79 0.82 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.17 0.1219 -0.115889" rpy="-1.570796 1.570796 0.0"/>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="chest_17"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.17 -0.0991 -0.115889" rpy="-1.570796 0.0 0.0"/>
      <geometry><cylinder radius="0.043" length="0.03"/></geometry>
      <material name="chest_18"><color rgba="0.28 0.28 0.3 1"/></material>
    </visual>
  </link>
  <link name="l_shoulder_1">
    <inertial>
      <origin xyz="0.012265033463409528 -3.3000113539710663e-05 -0.0032056591871175155" rpy="0 0 0"/>
      <mass value="0.114882"/>
      <inertia ixx="0.01" ixy="-1.7706400000000002e-08" ixz="3.5595099999999998e-06" iyy="0.01" iyz="6.5759699999999998e-08" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="1.570796 1.047197 0.0"/>
      <geometry><sphere radius="0.042"/></geometry>
      <material name="l_shoulder_1_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="l_shoulder_2">
    <inertial>
      <origin xyz="0.021473511153041913 0.00026800955971750806 -0.019406690705168747" rpy="0 0 0"/>
      <mass value="0.23816200000000001"/>
      <inertia ixx="0.01" ixy="1.1970099999999999e-07" ixz="-1.29687e-05" iyy="0.01" iyz="1.2011199999999999e-06" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0.012657 0.0 -0.002698" rpy="-1.789862 -0.285605 -1.508148"/>
      <geometry><cylinder radius="0.03" length="0.025882"/></geometry>
      <material name="l_shoulder_2_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="l_shoulder_3">
    <inertial>
      <origin xyz="0.062681983696456722 0.00038051954541529459 0.027479615199940383" rpy="0 0 0"/>
      <mass value="1.072994"/>
      <inertia ixx="0.010543309962302667" ixy="-8.8131937654403639e-06" ixz="-0.00032921714987877186" iyy="0.0113989351319991" iyz="1.0451045714894415e-05" izz="0.011309070912898501"/>
    </inertial>
    <visual>
      <origin xyz="0.058915 0.01 0.023551" rpy="-1.209876 -0.035132 -1.439247"/>
      <geometry><cylinder radius="0.034" length="0.148131"/></geometry>
      <material name="l_shoulder_3_0"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
  </link>
  <link name="l_elbow_1">
    <inertial>
      <origin xyz="0.10853532901439215 0.034258664826354611 0.045917144316793959" rpy="0 0 0"/>
      <mass value="2.5589720000000002"/>
      <inertia ixx="0.015736189874787945" ixy="0.00010687313386862273" ixz="-0.00061072679253053644" iyy="0.018714507562462575" iyz="-0.0013020842793496428" izz="0.019234311206236861"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="-3.141593 1.308997 0.0"/>
      <geometry><sphere radius="0.035"/></geometry>
      <material name="l_elbow_1_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.0652 0.0 0.01747" rpy="-1.308997 0.0 -1.570796"/>
      <geometry><cylinder radius="0.031" length="0.135"/></geometry>
      <material name="l_elbow_1_1"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.173867 0.0 0.046587" rpy="-3.141593 1.308997 0.0"/>
      <geometry><box size="0.066 0.032 0.07"/></geometry>
      <material name="l_elbow_1_2"><color rgba="0.74 0.75 0.78 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.231822 0.004 0.062117" rpy="-3.141593 1.308997 0.0"/>
      <geometry><box size="0.06 0.028 0.055"/></geometry>
      <material name="l_elbow_1_3"><color rgba="0.3 0.31 0.35 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.169464 0.005 0.091995" rpy="-0.738028 -0.056175 -1.359355"/>
      <geometry><cylinder radius="0.012" length="0.055"/></geometry>
      <material name="l_elbow_1_4"><color rgba="0.3 0.31 0.35 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.137537 0.053612 0.065323" rpy="-1.832596 0.0 1.570796"/>
      <geometry><cylinder radius="0.048" length="0.196"/></geometry>
      <material name="l_elbow_1_5"><color rgba="0.6 0.62 0.66 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.034183 0.053612 0.037629" rpy="-1.832596 0.0 1.570796"/>
      <geometry><cylinder radius="0.051" length="0.018"/></geometry>
      <material name="l_elbow_1_6"><color rgba="0.78 0.79 0.82 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.029353 0.053612 0.036335" rpy="-3.141593 1.308997 0.0"/>
      <geometry><sphere radius="0.026"/></geometry>
      <material name="l_elbow_1_7"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.244754 0.053612 0.094052" rpy="-1.832596 0.0 1.570796"/>
      <geometry><cylinder radius="0.037" length="0.026"/></geometry>
      <material name="l_elbow_1_8"><color rgba="0.28 0.28 0.3 1"/></material>
    </visual>
    <visual>
      <origin xyz="0.080359 0.026806 0.035767" rpy="-1.019459 -0.220809 -0.577686"/>
      <geometry><cylinder radius="0.012" length="0.069065"/></geometry>
      <material name="l_elbow_1_9"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="r_shoulder_1">
    <inertial>
      <origin xyz="-0.012266467438645498 3.2000000000004247e-05 -0.0032101429043969042" rpy="0 0 0"/>
      <mass value="0.11486200000000001"/>
      <inertia ixx="0.01" ixy="-1.6517300000000001e-08" ixz="-3.5562599999999999e-06" iyy="0.01" iyz="-6.1333699999999996e-08" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="-1.570796 1.047197 -3.141593"/>
      <geometry><sphere radius="0.042"/></geometry>
      <material name="r_shoulder_1_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="r_shoulder_2">
    <inertial>
      <origin xyz="-0.021414170943809915 0.00027172527255132917 -0.019440234453461297" rpy="0 0 0"/>
      <mass value="0.23816200000000001"/>
      <inertia ixx="0.01" ixy="-1.1209099999999999e-07" ixz="1.0257399999999999e-05" iyy="0.01" iyz="1.1978500000000001e-06" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="-0.012673 0.0 -0.002694" rpy="-1.789222 0.285561 1.508341"/>
      <geometry><cylinder radius="0.03" length="0.025912"/></geometry>
      <material name="r_shoulder_2_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <link name="r_shoulder_3">
    <inertial>
      <origin xyz="-0.062638207013532107 0.0003948114767163274 0.027480244820550802" rpy="0 0 0"/>
      <mass value="1.0728329999999999"/>
      <inertia ixx="0.010542860082533067" ixy="8.0490932892126115e-06" ixz="0.00032898166590149372" iyy="0.011397162182691822" iyz="8.930881143417136e-06" izz="0.011307562417645961"/>
    </inertial>
    <visual>
      <origin xyz="-0.058899 -7e-06 0.023546" rpy="-1.206597 -2.5e-05 1.570889"/>
      <geometry><cylinder radius="0.034" length="0.146741"/></geometry>
      <material name="r_shoulder_3_0"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
  </link>
  <link name="r_elbow_1">
    <inertial>
      <origin xyz="-0.10850553566974895 0.054135331739464117 0.046028335238072184" rpy="0 0 0"/>
      <mass value="2.5589720000000002"/>
      <inertia ixx="0.015730423782914761" ixy="-1.3023822353964087e-05" ixz="0.00049122735346222206" iyy="0.018679595141835682" iyz="-0.0013062316269371863" izz="0.019261317700263993"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="-3.141593 1.308997 -3.141593"/>
      <geometry><sphere radius="0.035"/></geometry>
      <material name="r_elbow_1_0"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.0652 0.0 0.01747" rpy="-1.308997 0.0 1.570796"/>
      <geometry><cylinder radius="0.031" length="0.135"/></geometry>
      <material name="r_elbow_1_1"><color rgba="0.9 0.91 0.93 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.173867 0.0 0.046587" rpy="-3.141593 1.308997 -3.141593"/>
      <geometry><box size="0.066 0.032 0.07"/></geometry>
      <material name="r_elbow_1_2"><color rgba="0.74 0.75 0.78 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.231822 0.004 0.062117" rpy="-3.141593 1.308997 -3.141593"/>
      <geometry><box size="0.06 0.028 0.055"/></geometry>
      <material name="r_elbow_1_3"><color rgba="0.3 0.31 0.35 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.169464 0.005 0.091995" rpy="-0.738028 0.056175 1.359355"/>
      <geometry><cylinder radius="0.012" length="0.055"/></geometry>
      <material name="r_elbow_1_4"><color rgba="0.3 0.31 0.35 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.137537 0.073626 0.065323" rpy="-1.832596 0.0 -1.570796"/>
      <geometry><cylinder radius="0.048" length="0.196"/></geometry>
      <material name="r_elbow_1_5"><color rgba="0.6 0.62 0.66 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.034183 0.073626 0.037629" rpy="-1.832596 0.0 -1.570796"/>
      <geometry><cylinder radius="0.051" length="0.018"/></geometry>
      <material name="r_elbow_1_6"><color rgba="0.78 0.79 0.82 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.029353 0.073626 0.036335" rpy="-3.141593 1.308997 -3.141593"/>
      <geometry><sphere radius="0.026"/></geometry>
      <material name="r_elbow_1_7"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.244754 0.073626 0.094052" rpy="-1.832596 0.0 -1.570796"/>
      <geometry><cylinder radius="0.037" length="0.026"/></geometry>
      <material name="r_elbow_1_8"><color rgba="0.28 0.28 0.3 1"/></material>
    </visual>
    <visual>
      <origin xyz="-0.080359 0.036813 0.035767" rpy="-1.132271 0.237495 0.443176"/>
      <geometry><cylinder radius="0.012" length="0.085537"/></geometry>
      <material name="r_elbow_1_9"><color rgba="0.2 0.21 0.24 1"/></material>
    </visual>
  </link>
  <joint name="torso_pitch" type="revolute">
    <origin xyz="0 0.027046299999999992 0" rpy="1.5707963267948961 -0 -1.5707963267948961"/>
    <parent link="root_link"/>
    <child link="torso_1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3490658503988659" upper="1.2217304763960306" effort="50000" velocity="50000"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="torso_roll" type="revolute">
    <origin xyz="0.027046299809264998 0.032000000000000001 -0.057344600000000009" rpy="0 -0 0"/>
    <parent link="torso_1"/>
    <child link="torso_2"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-0.52359877559829882" upper="0.52359877559829882" effort="50000" velocity="50000"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="torso_yaw" type="revolute">
    <origin xyz="0 0.050000000000000003 0.062842100000000012" rpy="0 -0 0"/>
    <parent link="torso_2"/>
    <child link="chest"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.87266462599716477" upper="0.87266462599716477" effort="50000" velocity="50000"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="l_shoulder_pitch" type="revolute">
    <origin xyz="0.120258000190735 0.075299999999999992 0.0080339999999999995" rpy="0 0.52359888379203501 -3.1415926481786811"/>
    <parent link="chest"/>
    <child link="l_shoulder_1"/>
    <axis xyz="-0.96592577537439739 -7.7586929437006618e-15 -0.25881923511858407"/>
    <limit lower="-1.6667894356545847" upper="0.17453292519943295" effort="50000" velocity="50000"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="l_shoulder_roll" type="revolute">
    <origin xyz="0.0075802657322362049 0 0.014210592774007907" rpy="-0.27059761283301476 0.25268017210070187 1.5015567953707369"/>
    <parent link="l_shoulder_1"/>
    <child link="l_shoulder_2"/>
    <axis xyz="-0.25881897708252954 -1.1253321530374904e-17 0.96592584451496744"/>
    <limit lower="0" upper="2.8064894372068823" effort="50000" velocity="50000"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="l_shoulder_yaw" type="revolute">
    <origin xyz="0.025313329844247154 1.2922216940935982e-07 -0.0053968211142901151" rpy="-0.25268954493000922 -0.0085186194433182622 -0.067039893507884696"/>
    <parent link="l_shoulder_2"/>
    <child link="l_shoulder_3"/>
    <axis xyz="0.96592583935232146 -5.7430385021039376e-15 0.25881899634979116"/>
    <limit lower="-0.64577182323790194" upper="1.3962634015954636" effort="50000" velocity="50000"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="l_elbow" type="revolute">
    <origin xyz="0.12748942518249567 0.020000000368316399 0.049689823092527272" rpy="1.0306803006395308e-13 -1.8596235662471372e-15 -1.4925298035473642e-13"/>
    <parent link="l_shoulder_3"/>
    <child link="l_elbow_1"/>
    <axis xyz="-2.8153947961711753e-14 -1 4.1895848768988521e-14"/>
    <limit lower="0.26179938779914941" upper="1.8500490071139892" effort="50000" velocity="50000"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="r_shoulder_pitch" type="revolute">
    <origin xyz="-0.12025799980926501 0.075299999999999992 0.0080339999999999995" rpy="-7.1163919442572456e-33 -0.52359888379203501 3.1415926535897931"/>
    <parent link="chest"/>
    <child link="r_shoulder_1"/>
    <axis xyz="-0.9659257753743975 0 0.25881923511858412"/>
    <limit lower="-1.6667894356545847" upper="0.17453292519943295" effort="50000" velocity="50000"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="r_shoulder_roll" type="revolute">
    <origin xyz="-0.0075804657322736807 0 0.014210246363868029" rpy="-0.27059761158299633 -0.25268015464838306 -1.5015568003498745"/>
    <parent link="r_shoulder_1"/>
    <child link="r_shoulder_2"/>
    <axis xyz="-0.25881895959357543 -2.0285223095611877e-17 -0.9659258492011169"/>
    <limit lower="0" upper="2.8064894372068823" effort="50000" velocity="50000"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="r_shoulder_yaw" type="revolute">
    <origin xyz="-0.025346071323150032 2.3275042729253848e-07 -0.0053876480645656394" rpy="-0.25268954617505751 0.0085186183213969927 0.067039889141968956"/>
    <parent link="r_shoulder_2"/>
    <child link="r_shoulder_3"/>
    <axis xyz="0.96592584388151237 -2.2204460492503126e-16 -0.25881897944661664"/>
    <limit lower="-0.64577182323790194" upper="1.3962634015954636" effort="50000" velocity="50000"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="r_elbow" type="revolute">
    <origin xyz="-0.12745658415255773 -1.4000000000014001e-05 0.049681021931538089" rpy="0 -0 0"/>
    <parent link="r_shoulder_3"/>
    <child link="r_elbow_1"/>
    <axis xyz="2.2204460492503126e-16 1 0"/>
    <limit lower="0.26179938779914941" upper="1.8500490071139892" effort="50000" velocity="50000"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="l_hip_pitch" type="revolute">
    <origin xyz="0.0064514999999999989 -0.026000000000000023 -0.11991299999999999" rpy="0 0 -3.1415926535897931"/>
    <parent link="root_link"/>
    <child link="l_hip_1"/>
    <axis xyz="-2.2204460492503136e-16 -1 0"/>
    <limit lower="-0.78539816339744828" upper="2.3387411976724017" effort="55.5" velocity="5.0999999999999996"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="l_hip_roll" type="revolute">
    <origin xyz="0 0.044099999999999986 0" rpy="0 -0 0"/>
    <parent link="l_hip_1"/>
    <child link="l_hip_2"/>
    <axis xyz="1 0 2.2204460492503136e-16"/>
    <limit lower="-0.3490658503988659" upper="2.0943951023931953" effort="37" velocity="7.6399999999999997"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="l_hip_yaw" type="revolute">
    <origin xyz="-0.00083019999999999622 7.5199999999995729e-05 -0.088699999999999946" rpy="0 -0 0"/>
    <parent link="l_hip_2"/>
    <child link="l_upper_leg"/>
    <axis xyz="0 2.2204460492503136e-16 1"/>
    <limit lower="-1.3962634015954636" upper="1.3962634015954636" effort="37" velocity="7.6399999999999997"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="l_knee" type="revolute">
    <origin xyz="0 0 -0.14582499999999995" rpy="0 -0 0"/>
    <parent link="l_upper_leg"/>
    <child link="l_lower_leg"/>
    <axis xyz="-2.2204460492503136e-16 -1 0"/>
    <limit lower="-2.1642082724729685" upper="0.069813170079773182" effort="37" velocity="7.6399999999999997"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="l_ankle_pitch" type="revolute">
    <origin xyz="0 0 -0.20049999999999996" rpy="0 -0 0"/>
    <parent link="l_lower_leg"/>
    <child link="l_ankle_1"/>
    <axis xyz="2.2204460492503136e-16 1 0"/>
    <limit lower="-0.6108652381980153" upper="0.6108652381980153" effort="37" velocity="7.6399999999999997"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="l_ankle_roll" type="revolute">
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <parent link="l_ankle_1"/>
    <child link="l_ankle_2"/>
    <axis xyz="1 0 2.2204460492503136e-16"/>
    <limit lower="-0.43633231299858238" upper="0.43633231299858238" effort="37" velocity="7.6399999999999997"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="r_hip_pitch" type="revolute">
    <origin xyz="0.006451499999999992 0.025999999999999968 -0.11991299999999999" rpy="0 0 -3.1415926535897931"/>
    <parent link="root_link"/>
    <child link="r_hip_1"/>
    <axis xyz="-2.2204460492503136e-16 -1 0"/>
    <limit lower="-0.78539816339744828" upper="2.3387411976724017" effort="55.5" velocity="5.0999999999999996"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="r_hip_roll" type="revolute">
    <origin xyz="0 -0.044099999999999979 0" rpy="0 -0 0"/>
    <parent link="r_hip_1"/>
    <child link="r_hip_2"/>
    <axis xyz="-1 0 -2.2204460492503136e-16"/>
    <limit lower="-0.3490658503988659" upper="2.0943951023931953" effort="37" velocity="7.6399999999999997"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="r_hip_yaw" type="revolute">
    <origin xyz="-0.00093629999999999408 1.3899999999967729e-05 -0.088699999999999946" rpy="0 -0 0"/>
    <parent link="r_hip_2"/>
    <child link="r_upper_leg"/>
    <axis xyz="0 -2.2204460492503136e-16 -1"/>
    <limit lower="-1.3962634015954636" upper="1.3962634015954636" effort="37" velocity="7.6399999999999997"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="r_knee" type="revolute">
    <origin xyz="0 0 -0.14582499999999995" rpy="0 -0 0"/>
    <parent link="r_upper_leg"/>
    <child link="r_lower_leg"/>
    <axis xyz="-2.2204460492503136e-16 -1 0"/>
    <limit lower="-2.1642082724729685" upper="0.069813170079773182" effort="37" velocity="7.6399999999999997"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="r_ankle_pitch" type="revolute">
    <origin xyz="0 0 -0.20049999999999996" rpy="0 -0 0"/>
    <parent link="r_lower_leg"/>
    <child link="r_ankle_1"/>
    <axis xyz="2.2204460492503136e-16 1 0"/>
    <limit lower="-0.6108652381980153" upper="0.6108652381980153" effort="37" velocity="7.6399999999999997"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <joint name="r_ankle_roll" type="revolute">
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <parent link="r_ankle_1"/>
    <child link="r_ankle_2"/>
    <axis xyz="-1 0 -2.2204460492503136e-16"/>
    <limit lower="-0.43633231299858238" upper="0.43633231299858238" effort="37" velocity="7.6399999999999997"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="base_link"/>
  <joint name="base_link_frame" type="fixed">
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <parent link="root_link"/>
    <child link="base_link"/>
  </joint>
  <link name="l_hip_3"/>
  <joint name="l_hip_3_frame" type="fixed">
    <origin xyz="-0.00083019999999999622 7.5199999999997491e-05 -0.074299999999999949" rpy="3.1415926535897931 -0 0"/>
    <parent link="l_hip_2"/>
    <child link="l_hip_3"/>
  </joint>
  <link name="l_foot"/>
  <joint name="l_foot_frame" type="fixed">
    <origin xyz="-0.0035000000000000031 0 -0.060499999999999998" rpy="3.1415926535897931 -0 0"/>
    <parent link="l_ankle_2"/>
    <child link="l_foot"/>
  </joint>
  <link name="l_sole"/>
  <joint name="l_sole_frame" type="fixed">
    <origin xyz="0 -4.8985871965894174e-19 -0.064500000000000002" rpy="0 -0 0"/>
    <parent link="l_ankle_2"/>
    <child link="l_sole"/>
  </joint>
  <link name="r_hip_3"/>
  <joint name="r_hip_3_frame" type="fixed">
    <origin xyz="-0.00093629999999999408 1.3899999999969492e-05 -0.074299999999999949" rpy="3.1415926535897931 -0 0"/>
    <parent link="r_hip_2"/>
    <child link="r_hip_3"/>
  </joint>
  <link name="r_foot"/>
  <joint name="r_foot_frame" type="fixed">
    <origin xyz="-0.0035000000000000031 0 -0.060499999999999998" rpy="3.1415926535897931 -0 0"/>
    <parent link="r_ankle_2"/>
    <child link="r_foot"/>
  </joint>
  <link name="r_sole"/>
  <joint name="r_sole_frame" type="fixed">
    <origin xyz="0 -4.8985871965894174e-19 -0.064500000000000002" rpy="0 -0 0"/>
    <parent link="r_ankle_2"/>
    <child link="r_sole"/>
  </joint>
  <link name="root_link_imu_frame"/>
  <joint name="root_link_imu_frame_frame" type="fixed">
    <origin xyz="0.085154999999999981 -0.011000000000000022 -0.11230899999999999" rpy="-2.0943952105869323 -4.4408920985006262e-16 -1.5707963267948963"/>
    <parent link="root_link"/>
    <child link="root_link_imu_frame"/>
  </joint>
  <link name="chest_l_jet_turbine"/>
  <joint name="chest_l_jet_turbine_frame" type="fixed">
    <origin xyz="0.17000000019073502 -0.1141002 -0.11588850000000001" rpy="1.5707963294190823 1.3264512049591721 2.2945987515918208e-16"/>
    <parent link="chest"/>
    <child link="chest_l_jet_turbine"/>
  </joint>
  <link name="l_upper_arm"/>
  <joint name="l_upper_arm_frame" type="fixed">
    <origin xyz="0.050930143245202411 0 0.029175829465898032" rpy="0 -1.3089969894682865 3.1415926535896164"/>
    <parent link="l_shoulder_3"/>
    <child link="l_upper_arm"/>
  </joint>
  <link name="l_arm_jet_turbine"/>
  <joint name="l_arm_jet_turbine_frame" type="fixed">
    <origin xyz="0.25731143906804382 0.053612001272175719 0.097416467998612075" rpy="-1.2854912394964517 0.40375898148425882 -1.4560685752339377"/>
    <parent link="l_elbow_1"/>
    <child link="l_arm_jet_turbine"/>
  </joint>
  <link name="head"/>
  <joint name="head_frame" type="fixed">
    <origin xyz="0 0.14245699999999994 0.0054347999999999966" rpy="-0.0096915618950040739 -0 0"/>
    <parent link="chest"/>
    <child link="head"/>
  </joint>
  <link name="imu_frame"/>
  <joint name="imu_frame_frame" type="fixed">
    <origin xyz="0.0095000001907350005 0.27598399999999995 0.013441099999999997" rpy="3.1415926505894589 1.5611047278967134 -1.5707963267948737"/>
    <parent link="chest"/>
    <child link="imu_frame"/>
  </joint>
  <link name="chest_r_jet_turbine"/>
  <joint name="chest_r_jet_turbine_frame" type="fixed">
    <origin xyz="-0.169999999809265 -0.1141002 -0.11588850000000001" rpy="-1.5707963207923916 -0.94247943977748472 -3.1415926514080383"/>
    <parent link="chest"/>
    <child link="chest_r_jet_turbine"/>
  </joint>
  <link name="r_upper_arm"/>
  <joint name="r_upper_arm_frame" type="fixed">
    <origin xyz="-0.050897301766509098 0 0.029167029620599215" rpy="0 -1.3089970069677392 0"/>
    <parent link="r_shoulder_3"/>
    <child link="r_upper_arm"/>
  </joint>
  <link name="r_arm_jet_turbine"/>
  <joint name="r_arm_jet_turbine_frame" type="fixed">
    <origin xyz="-0.25731143930868927 0.073626000000000066 0.097416468063109038" rpy="1.2912969573094166 -0.35347172741960881 -1.4717699551817656"/>
    <parent link="r_elbow_1"/>
    <child link="r_arm_jet_turbine"/>
  </joint>
</robot>
