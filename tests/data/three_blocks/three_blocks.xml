<!--
  Block reach: a Franka-Panda-like arm at one end of a table, two 5 cm cubes side by side at the
  other end. Loaded by both MuJoCo (simulation) and Drake's MJCF parser (kinematics, signed
  distances), so it uses primitives only and gives every body an explicit, non-zero inertial.

  World frame: z up, table top at z = 0, arm base at the origin, blocks at x = 0.55 m,
  y = +0.10 m (block_left) and y = -0.10 m (block_right); the observer stands at +x, across the
  table, facing the robot. The table is a solid box 0.4 m deep, so that anything pushed into it
  has its shortest way out through the top (signed distances stay meaningful for the optimizer).

  Kinematics: the Panda chain in Craig's modified DH convention as Franka publishes it. Link i
  sits at pos = (a, -sin(alpha) d, cos(alpha) d), quat = rotation about x by alpha, and turns
  about its local z. The flange is 0.107 m beyond frame 7; the hand is turned -45 deg about the
  flange z; the end-effector frame `ee` (TCP, between the finger pads) is 0.1034 m beyond the
  flange.

  Inertials: masses and centres of mass close to Franka's published identification, principal
  moments only. Arm bodies have gravcomp="1" (position servos without steady-state sag).
  The gripper's two slide joints are coupled by an equality and driven together through a
  tendon by one position actuator, `gripper`, whose target is each finger's opening (0-0.04 m).
  Collision bits: arm geoms contype 2 / conaffinity 1, table and blocks contype 1 /
  conaffinity 3, so the arm collides with the table and blocks but never with itself.
  Drake ignores the MuJoCo-only parts (options, gravcomp, site, tendon, equality, gripper
  actuator, keyframe, contype bits, torsional friction); none of them affects kinematics.
-->
<!-- tests/data/three_blocks: studies/scenes/block_reach.xml with a third block between the
     two, the three 15 cm apart; the proof that block reach takes its blocks from the scene. -->
<mujoco model="block_reach">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <default>
    <default class="arm">
      <joint damping="1" armature="0.1"/>
      <geom type="capsule" contype="2" conaffinity="1" rgba="0.92 0.92 0.95 1"/>
      <default class="finger">
        <joint type="slide" damping="10" armature="0.05" range="0 0.04"/>
        <geom type="box" condim="4" friction="1.5 0.02 0.001" solref="0.01 1"
              solimp="0.95 0.99 0.001" rgba="0.25 0.25 0.28 1"/>
      </default>
    </default>
    <default class="object">
      <geom contype="1" conaffinity="3"/>
    </default>
  </default>

  <worldbody>
    <geom name="table" class="object" type="box" pos="0.3 0 -0.2" size="0.55 0.5 0.2"
          friction="1 0.005 0.0001" rgba="0.62 0.48 0.34 1"/>

    <body name="link0" childclass="arm">
      <inertial pos="-0.041 0 0.05" mass="0.63" diaginertia="0.00315 0.00388 0.00429"/>
      <geom name="link0" fromto="-0.04 0 0.07 0 0 0.07" size="0.07"/>

      <body name="link1" pos="0 0 0.333" gravcomp="1">
        <inertial pos="0.0039 0.0021 -0.0476" mass="4.97" diaginertia="0.7034 0.7066 0.0091"/>
        <joint name="joint1" range="-2.8973 2.8973"/>
        <geom name="link1" fromto="0 0 -0.19 0 0 -0.02" size="0.06"/>

        <body name="link2" quat="0.7071067811865476 -0.7071067811865476 0 0" gravcomp="1">
          <inertial pos="-0.0031 -0.0287 0.0035" mass="0.65" diaginertia="0.0080 0.0281 0.0260"/>
          <joint name="joint2" range="-1.7628 1.7628"/>
          <geom name="link2" fromto="0 0 0 0 -0.14 0" size="0.06"/>

          <body name="link3" pos="0 -0.316 0" quat="0.7071067811865476 0.7071067811865476 0 0"
                gravcomp="1">
            <inertial pos="0.0275 0.0393 -0.0665" mass="3.23" diaginertia="0.0372 0.0362 0.0108"/>
            <joint name="joint3" range="-2.8973 2.8973"/>
            <geom name="link3" fromto="0 0 -0.16 0 0 -0.02" size="0.06"/>
            <geom name="link3_elbow" fromto="0 0 0 0.0825 0 0" size="0.055"/>

            <body name="link4" pos="0.0825 0 0" quat="0.7071067811865476 0.7071067811865476 0 0"
                  gravcomp="1">
              <inertial pos="-0.0532 0.1044 0.0275" mass="3.59" diaginertia="0.0259 0.0196 0.0283"/>
              <joint name="joint4" range="-3.0718 -0.0698"/>
              <geom name="link4" fromto="0 0 -0.055 0 0 0.055" size="0.055"/>
              <geom name="link4_arm" fromto="-0.0825 0.06 0 -0.0825 0.16 0" size="0.055"/>

              <body name="link5" pos="-0.0825 0.384 0"
                    quat="0.7071067811865476 -0.7071067811865476 0 0" gravcomp="1">
                <inertial pos="-0.0120 0.0411 -0.0384" mass="1.23" diaginertia="0.0355 0.0295 0.0086"/>
                <joint name="joint5" range="-2.8973 2.8973"/>
                <geom name="link5" fromto="0 0 -0.26 0 0 -0.06" size="0.055"/>

                <body name="link6" quat="0.7071067811865476 0.7071067811865476 0 0" gravcomp="1">
                  <inertial pos="0.0601 -0.0141 -0.0105" mass="1.67" diaginertia="0.0020 0.0044 0.0054"/>
                  <joint name="joint6" range="-0.0175 3.7525"/>
                  <geom name="link6" fromto="0 0 0 0.088 0 0" size="0.05"/>

                  <body name="link7" pos="0.088 0 0" quat="0.7071067811865476 0.7071067811865476 0 0"
                        gravcomp="1">
                    <inertial pos="0.0105 -0.0043 0.0616" mass="0.74" diaginertia="0.0125 0.0100 0.0048"/>
                    <joint name="joint7" range="-2.8973 2.8973"/>
                    <geom name="link7" fromto="0 0 0.0 0 0 0.06" size="0.045"/>

                    <!-- Hand at the flange, turned -45 deg about the flange z. -->
                    <body name="hand" pos="0 0 0.107" quat="0.9238795325112867 0 0 -0.3826834323650898"
                          gravcomp="1">
                      <inertial pos="-0.01 0 0.03" mass="0.73" diaginertia="0.0010 0.0025 0.0017"/>
                      <geom name="hand" type="box" pos="0 0 0.03" size="0.025 0.1 0.028"/>

                      <!-- TCP: centre of the finger pads, 0.1034 m beyond the flange. -->
                      <body name="ee" pos="0 0 0.1034">
                        <inertial pos="0 0 0" mass="0.001" diaginertia="1e-7 1e-7 1e-7"/>
                        <site name="ee_site" size="0.005" rgba="1 0 0 1"/>
                      </body>

                      <!-- Fingers slide apart along the hand's +y / -y; each joint is the
                           distance from the pad's inner face to the hand's centre plane. -->
                      <body name="finger1" pos="0 0 0.0584" gravcomp="1" childclass="finger">
                        <inertial pos="0 0.01 0.03" mass="0.015" diaginertia="2.4e-6 2.4e-6 7.5e-7"/>
                        <joint name="finger_joint1" axis="0 1 0"/>
                        <geom name="finger1" pos="0 0.006 0.0325" size="0.011 0.006 0.0325"/>
                      </body>
                      <body name="finger2" pos="0 0 0.0584" gravcomp="1" childclass="finger">
                        <inertial pos="0 -0.01 0.03" mass="0.015" diaginertia="2.4e-6 2.4e-6 7.5e-7"/>
                        <joint name="finger_joint2" axis="0 -1 0"/>
                        <geom name="finger2" pos="0 -0.006 0.0325" size="0.011 0.006 0.0325"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>

    <body name="block_left" pos="0.55 0.15 0.025">
      <freejoint name="block_left_joint"/>
      <inertial pos="0 0 0" mass="0.1" diaginertia="4.17e-5 4.17e-5 4.17e-5"/>
      <geom name="block_left" class="object" type="box" size="0.025 0.025 0.025" condim="4"
            friction="1 0.02 0.001" rgba="0.85 0.2 0.2 1"/>
    </body>
    <body name="block_middle" pos="0.55 0.0 0.025">
      <freejoint name="block_middle_joint"/>
      <inertial pos="0 0 0" mass="0.1" diaginertia="4.17e-5 4.17e-5 4.17e-5"/>
      <geom name="block_middle" class="object" type="box" size="0.025 0.025 0.025" condim="4"
            friction="1 0.02 0.001" rgba="0.2 0.65 0.2 1"/>
    </body>
    <body name="block_right" pos="0.55 -0.15 0.025">
      <freejoint name="block_right_joint"/>
      <inertial pos="0 0 0" mass="0.1" diaginertia="4.17e-5 4.17e-5 4.17e-5"/>
      <geom name="block_right" class="object" type="box" size="0.025 0.025 0.025" condim="4"
            friction="1 0.02 0.001" rgba="0.2 0.3 0.85 1"/>
    </body>
  </worldbody>

  <!-- The two fingers move together: the gripper drives their mean opening. -->
  <tendon>
    <fixed name="finger_split">
      <joint joint="finger_joint1" coef="0.5"/>
      <joint joint="finger_joint2" coef="0.5"/>
    </fixed>
  </tendon>
  <equality>
    <joint joint1="finger_joint1" joint2="finger_joint2" solref="0.005 1"/>
  </equality>

  <actuator>
    <position name="act_joint1" joint="joint1" kp="4500" kv="450"/>
    <position name="act_joint2" joint="joint2" kp="4500" kv="450"/>
    <position name="act_joint3" joint="joint3" kp="3500" kv="350"/>
    <position name="act_joint4" joint="joint4" kp="3500" kv="350"/>
    <position name="act_joint5" joint="joint5" kp="2000" kv="200"/>
    <position name="act_joint6" joint="joint6" kp="2000" kv="200"/>
    <position name="act_joint7" joint="joint7" kp="2000" kv="200"/>
    <position name="gripper" tendon="finger_split" kp="800" kv="20" ctrlrange="0 0.04"
              forcerange="-40 40"/>
  </actuator>

  <keyframe>
    <!-- qpos: 7 arm joints, 2 fingers (open), block_left, block_middle, block_right free joints. -->
    <key name="home"
         qpos="0 -0.785 0 -2.356 0 1.571 0.785  0.04 0.04
               0.55 0.15 0.025 1 0 0 0  0.55 0 0.025 1 0 0 0  0.55 -0.15 0.025 1 0 0 0"
         ctrl="0 -0.785 0 -2.356 0 1.571 0.785  0.04"/>
  </keyframe>
</mujoco>
