<!--
  Kitchen (the paper's Franka Kitchen task, Sec. IV-B, built from primitives): the same arm as
  block_reach.xml on a counter with seven articulated objects in Franka Kitchen's order,
  o1..o7 = microwave, kettle, bottom burner, top burner, light switch, slide cabinet, hinge
  cabinet. Loaded by both MuJoCo and Drake's MJCF parser, so primitives only, every body with
  an explicit inertial. studies/README.md ("The kitchen scene") lists every departure from
  Franka Kitchen.

  World frame as block_reach.xml: z up, counter top at z = 0, arm base at the origin. Every
  interaction is one the end-effector controller (gripper held pointing down) can do: the
  gripper closes on a handle, a vertical rod (capsule, radius 0.01 m, top at z = 0.16 m), and
  drags it along its joint's path, or picks the kettle up and puts it down on the other
  burner. Each object's state is its first joint's position (hinge: rad, slide: m) or, for
  the kettle, its centre (m):
  - microwave: door on a vertical hinge at its right edge; it opens toward the robot
    (axis -z, so the position grows as it opens); handle 4 cm before the door's free end.
  - kettle: a 5 cm box on the bottom-left burner plate; moved to the top-left plate.
  - bottom burner, top burner: a burner knob turns in Franka Kitchen; a slider knob (a rod on
    a slide joint along +x) stands in for each.
  - light switch: a slider (along -y) stands in for the wall switch.
  - slide cabinet: a door sliding along -y with a handle on its front.
  - hinge cabinet: a door on a vertical hinge at its left edge (axis +z), opening toward the
    robot, mirrored from the microwave.
  The objects' joints have damping and friction loss, so a door stays where it is left; each
  joint's range ends a little past its goal. Static carcasses (microwave housing, cabinet
  boxes, burner plates, tracks) are drawn but do not collide (contype 0): only the handles,
  the doors, the kettle and the counter do. Collision bits as block_reach.xml.
  Drake ignores the MuJoCo-only parts, as in block_reach.xml.
-->
<mujoco model="kitchen">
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
    <default class="handle">
      <geom type="capsule" size="0.01" contype="1" conaffinity="3" condim="4"
            friction="1 0.02 0.001" rgba="0.75 0.75 0.78 1"/>
    </default>
    <default class="door">
      <joint damping="2" frictionloss="0.2" armature="0.01"/>
      <geom type="box" contype="1" conaffinity="3"/>
    </default>
    <default class="carcass">
      <geom type="box" contype="0" conaffinity="0" rgba="0.85 0.85 0.82 1"/>
    </default>
  </default>

  <worldbody>
    <geom name="counter" class="object" type="box" pos="0.3 0 -0.2" size="0.55 0.6 0.2"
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

    <!-- o1 microwave: housing behind a door hinged at (0.62, 0.42). -->
    <geom name="microwave_housing" class="carcass" pos="0.72 0.33 0.075" size="0.09 0.09 0.075"
          rgba="0.3 0.3 0.32 1"/>
    <body name="microwave" pos="0.62 0.42 0" childclass="door">
      <inertial pos="0 -0.09 0.08" mass="0.5" diaginertia="0.003 0.0015 0.0015"/>
      <joint name="microwave_hinge" type="hinge" axis="0 0 -1" range="0 0.9"/>
      <geom name="microwave_door" pos="0 -0.09 0.08" size="0.008 0.085 0.07"
            rgba="0.2 0.2 0.22 1"/>
      <geom name="microwave_standoff" pos="-0.02 -0.165 0.12" size="0.02 0.006 0.006"
            rgba="0.75 0.75 0.78 1"/>
      <geom name="microwave_handle" class="handle" fromto="-0.04 -0.165 0.09 -0.04 -0.165 0.15"/>
    </body>

    <!-- o2 kettle: on the bottom-left burner plate; its goal is the top-left plate. -->
    <geom name="plate_bottom_left" class="carcass" type="cylinder" pos="0.42 0.14 0.001"
          size="0.045 0.001" rgba="0.15 0.15 0.15 1"/>
    <geom name="plate_top_left" class="carcass" type="cylinder" pos="0.54 0.14 0.001"
          size="0.045 0.001" rgba="0.15 0.15 0.15 1"/>
    <body name="kettle" pos="0.42 0.14 0.025">
      <freejoint name="kettle_joint"/>
      <inertial pos="0 0 0" mass="0.1" diaginertia="4.17e-5 4.17e-5 4.17e-5"/>
      <geom name="kettle" class="object" type="box" size="0.025 0.025 0.025" condim="4"
            friction="1 0.02 0.001" rgba="0.55 0.6 0.2 1"/>
      <geom name="kettle_spout" class="carcass" pos="0.032 0 0.01" size="0.008 0.006 0.006"
            rgba="0.55 0.6 0.2 1"/>
    </body>

    <!-- o3 bottom burner, o4 top burner: slider knobs along +x on visual tracks. -->
    <geom name="bottom_burner_track" class="carcass" pos="0.39 0.0 0.005" size="0.05 0.012 0.005"/>
    <body name="bottom_burner" pos="0.36 0.0 0" childclass="door">
      <inertial pos="0 0 0.09" mass="0.05" diaginertia="2e-5 2e-5 2e-6"/>
      <joint name="bottom_burner_slide" type="slide" axis="1 0 0" range="0 0.07"/>
      <geom name="bottom_burner_knob" class="handle" fromto="0 0 0.03 0 0 0.15"
            rgba="0.8 0.3 0.1 1"/>
    </body>
    <geom name="top_burner_track" class="carcass" pos="0.53 -0.04 0.005" size="0.05 0.012 0.005"/>
    <body name="top_burner" pos="0.50 -0.04 0" childclass="door">
      <inertial pos="0 0 0.09" mass="0.05" diaginertia="2e-5 2e-5 2e-6"/>
      <joint name="top_burner_slide" type="slide" axis="1 0 0" range="0 0.07"/>
      <geom name="top_burner_knob" class="handle" fromto="0 0 0.03 0 0 0.15"
            rgba="0.9 0.5 0.1 1"/>
    </body>

    <!-- o5 light switch: a slider along -y. -->
    <geom name="light_switch_track" class="carcass" pos="0.32 -0.185 0.005" size="0.012 0.04 0.005"/>
    <body name="light_switch" pos="0.32 -0.16 0" childclass="door">
      <inertial pos="0 0 0.09" mass="0.05" diaginertia="2e-5 2e-5 2e-6"/>
      <joint name="light_switch_slide" type="slide" axis="0 -1 0" range="0 0.06"/>
      <geom name="light_switch_knob" class="handle" fromto="0 0 0.03 0 0 0.15"
            rgba="0.95 0.9 0.3 1"/>
    </body>

    <!-- o6 slide cabinet: a door sliding along -y, its handle on the robot's side. -->
    <geom name="slide_cabinet_carcass" class="carcass" pos="0.54 -0.19 0.075" size="0.05 0.12 0.075"/>
    <body name="slide_cabinet" pos="0.44 -0.12 0" childclass="door">
      <inertial pos="0.04 -0.06 0.08" mass="0.3" diaginertia="0.001 0.001 0.001"/>
      <joint name="slide_cabinet_slide" type="slide" axis="0 -1 0" range="0 0.15"/>
      <geom name="slide_cabinet_door" pos="0.042 -0.06 0.075" size="0.006 0.06 0.07"
            rgba="0.5 0.7 0.85 1"/>
      <geom name="slide_cabinet_standoff" pos="0.02 0 0.12" size="0.02 0.006 0.006"
            rgba="0.75 0.75 0.78 1"/>
      <geom name="slide_cabinet_handle" class="handle" fromto="0 0 0.09 0 0 0.15"/>
    </body>

    <!-- o7 hinge cabinet: a door hinged at (0.64, -0.44), opening toward the robot. -->
    <geom name="hinge_cabinet_carcass" class="carcass" pos="0.74 -0.35 0.075" size="0.09 0.09 0.075"/>
    <body name="hinge_cabinet" pos="0.64 -0.44 0" childclass="door">
      <inertial pos="0 0.09 0.08" mass="0.5" diaginertia="0.003 0.0015 0.0015"/>
      <joint name="hinge_cabinet_hinge" type="hinge" axis="0 0 1" range="0 0.9"/>
      <geom name="hinge_cabinet_door" pos="0 0.09 0.08" size="0.008 0.085 0.07"
            rgba="0.5 0.7 0.85 1"/>
      <geom name="hinge_cabinet_standoff" pos="-0.02 0.165 0.12" size="0.02 0.006 0.006"
            rgba="0.75 0.75 0.78 1"/>
      <geom name="hinge_cabinet_handle" class="handle" fromto="-0.04 0.165 0.09 -0.04 0.165 0.15"/>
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
    <!-- qpos: 7 arm joints, 2 fingers (open), the microwave hinge, the kettle's free joint,
         the burners', the light switch's and the slide cabinet's slides, the hinge cabinet. -->
    <key name="home"
         qpos="0 -0.785 0 -2.356 0 1.571 0.785  0.04 0.04
               0  0.42 0.14 0.025 1 0 0 0  0 0 0 0 0"
         ctrl="0 -0.785 0 -2.356 0 1.571 0.785  0.04"/>
  </keyframe>
</mujoco>
