<!--
  Franka Kitchen (Gupta et al. 2019; D4RL's kitchen) as gymnasium-robotics 1.4.2 ships it,
  with the study's Panda: made by python/franka_kitchen.py compose (its module doc lists
  every change); the meshes and textures are linked at franka_kitchen_assets/ on first use.
  Apache License 2.0 (Google LLC, Vikash Kumar), as the package's files.
-->
<mujoco model="franka_kitchen">
  <compiler angle="radian" autolimits="true" inertiafromgeom="auto" inertiagrouprange="3 5" meshdir="franka_kitchen_assets/meshes" texturedir="franka_kitchen_assets/textures" />
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10" />
  <custom>
    <text name="legible:assets" data="gymnasium-robotics==1.4.2" />
    <text name="legible:controller" data="clamp-limits wrist" />
  </custom>
  <asset>
    <texture name="skybox" type="skybox" builtin="gradient" rgb1=".08 .09 .10" rgb2="0 0 0" width="800" height="800" mark="random" markrgb=".8 .8 .8" />
    <texture name="texplane" type="2d" height="1" width="1" file="white_marble_tile2.png" />
    <material name="MatPlane" reflectance="0.05" texture="texplane" texrepeat="4 4" texuniform="true" />
    <mesh file="hood.obj" name="hood" />
    <mesh file="lightswitch.obj" name="lightswitch" />
    <mesh file="lightswitchbase.obj" name="lightswitchbase" />
    <mesh file="knob.obj" name="knob" />
    <mesh file="stoverim.obj" name="stoverim" />
    <mesh file="burnerplate.obj" name="burnerplate" />
    <mesh file="ovenhandle.obj" name="ovenhandle" />
    <mesh file="oven.obj" name="oven" />
    <mesh file="oventop.obj" name="oventop" />
    <mesh file="ovenwindow.obj" name="ovenwindow" />
    <texture name="T_oven_wood" type="cube" height="1" width="1" file="wood1.png" />
    <texture name="T_oven_metal" type="cube" height="1" width="1" file="metal1.png" />
    <material name="oven_wood" texture="T_oven_wood" texrepeat="3 3" reflectance="0.7" shininess=".4" texuniform="false" />
    <material name="oven_metal" rgba="1 1 1 1" texture="T_oven_metal" texrepeat="3 3" reflectance="1" shininess="1" texuniform="false" />
    <material name="oven_black" rgba=".15 .15 .15 1" reflectance=".2" shininess=".2" />
    <material name="oven_burner" rgba="1 0 0 1" reflectance=".2" shininess=".2" />
    <material name="oven_block" rgba=".1 .1 .1 1" />
    <material name="oven_collision_blue" rgba="0.3 0.3 1.0 0.5" shininess="0" specular="0" />
    <mesh file="cabinetdrawer.obj" name="cabinetdrawer" />
    <mesh file="cabinethandle.obj" name="cabinethandle" />
    <mesh file="cabinetbase.obj" name="cabinetbase" />
    <mesh file="countertop.obj" name="countertop" />
    <mesh file="faucet.obj" name="faucet" />
    <texture name="T_counter_metal" type="cube" height="1" width="1" file="metal1.png" />
    <texture name="T_counter_marble" type="cube" height="1" width="1" file="marble1.png" />
    <material name="counter_metal" rgba="1 1 1 1" texture="T_counter_metal" texrepeat="3 3" reflectance=".5" shininess="1" texuniform="false" />
    <material name="counter_marble" texture="T_counter_marble" texrepeat="1 1" reflectance=".2" shininess="1" texuniform="false" />
    <material name="counter_black" rgba=".2 .2 .2 1" reflectance="1" shininess="1" />
    <material name="counter_blue" rgba=".46 .5 .6 1" reflectance="1" shininess="1" />
    <material name="counter_collision_blue" rgba="0.3 0.3 1.0 0.5" shininess="0" specular="0" />
    <texture name="T_wall_marble" type="cube" height="1" width="1" file="marble1.png" />
    <texture name="T_wall_metal" type="cube" height="1" width="1" file="metal1.png" />
    <material name="wall_white" rgba="1 1 1 1" reflectance="0" shininess="0" />
    <material name="wall_blue" rgba=".66 .7 .8 1" reflectance="0" shininess="0" />
    <material name="wall_collision_blue" rgba="0.3 0.3 1.0 0.5" shininess="0" specular="0" />
    <texture name="T_slide_metal" type="cube" height="1" width="1" file="metal1.png" />
    <material name="M_slide_metal" texture="T_slide_metal" texrepeat="3 3" reflectance="0.7" shininess=".4" texuniform="false" />
    <material name="M_slide_blue" rgba=".46 .5 .6 1" reflectance="0.7" shininess=".4" />
    <material name="slide_collision_blue" rgba="0.3 0.3 1.0 0.5" shininess="0" specular="0" />
    <texture name="T_hinge_wood" type="cube" height="1" width="1" file="wood1.png" />
    <texture name="T_hinge_metal" type="cube" height="1" width="1" file="metal1.png" />
    <material name="M_hinge_wood" texture="T_hinge_wood" texrepeat="3 3" reflectance="0.7" shininess=".4" texuniform="false" />
    <material name="M_hinge_metal" texture="T_hinge_metal" texrepeat="3 3" reflectance="0.7" shininess=".4" texuniform="false" />
    <material name="M_hinge_blue" rgba=".46 .5 .6 1" reflectance="0.7" shininess=".4" />
    <material name="hinge_collision_blue" rgba="0.3 0.3 1.0 0.5" shininess="0" specular="0" />
    <mesh file="micro.obj" name="micro" />
    <mesh file="microdoor.obj" name="microdoor" />
    <mesh file="microbutton.obj" name="microbutton" />
    <mesh file="microfeet.obj" name="microfeet" />
    <mesh file="microhandle.obj" name="microhandle" />
    <mesh file="microwindow.obj" name="microwindow" />
    <texture name="T_micro_metal" type="cube" height="1" width="1" file="metal1.png" />
    <material name="micro_metal" rgba="1 1 1 1" texture="T_micro_metal" texrepeat="3 3" reflectance="1" shininess="1" texuniform="false" />
    <material name="micro_black" rgba=".2 .2 .2 1" reflectance="1" shininess="1" />
    <material name="micro_window" rgba=".4 .4 .4 .25" reflectance="1" shininess="1" />
    <material name="micro_collision_blue" rgba="0.3 0.3 1.0 0.5" shininess="0" specular="0" />
    <mesh file="kettle.obj" name="kettle" />
    <mesh file="kettlehandle.obj" name="kettlehandle" />
    <texture name="T_kettle_metal" type="cube" height="1" width="1" file="metal1.png" />
    <texture name="T_kettle_wood" type="cube" height="1" width="1" file="wood1.png" />
    <material name="kettle_wood" rgba="1 1 1 1" texture="T_kettle_wood" texrepeat="3 3" reflectance="1" shininess="1" texuniform="false" />
    <material name="kettle_metal" rgba="1 1 1 1" texture="T_kettle_metal" texrepeat="3 3" reflectance="1" shininess="1" texuniform="false" />
    <material name="kettle_white" rgba=".9 .9 .9 1" reflectance="1" shininess="1" />
    <material name="kettle_collision_blue" rgba="0.3 0.3 1.0 0.5" shininess="0" specular="0" />
  </asset>
  <visual>
    <quality shadowsize="4096" offsamples="8" />
    <global offwidth="2560" offheight="1920" />
    <map force="0.1" fogend="5" />
  </visual>
  <worldbody>
    <light directional="true" diffuse=".3 .3 .3" specular="0.3 0.3 0.3" pos="-1 -1 1" dir="1 1 -1" />
    <light directional="true" diffuse=".3 .3 .3" specular="0.3 0.3 0.3" pos="1 -1 1" dir="-1 1 -1" />
    <light directional="true" diffuse=".3 .3 .3" specular="0.3 0.3 0.3" pos="0 1 1" dir="0 -1 -1" />
    <geom name="floor" pos="0 0 0" size="5 5 .1" conaffinity="3" contype="1" type="plane" material="MatPlane" condim="3" />
    <site name="xaxis" pos=".5 0 0" size=".005 .5" type="capsule" rgba="1 0 0 .25" euler="0 1.57 0" group="3" />
    <site name="yaxis" pos="0 .5 0" size=".005 .5" type="capsule" rgba="0 1 0 .25" euler="1.57 0 0" group="3" />
    <camera name="left_cap" pos="-1.2 -0.5 1.8" quat="0.78 0.49 -0.22 -0.32" />
    <camera name="right_cap" pos="1.2 -0.5 1.8" quat="0.76 0.5 0.21 0.35" />
    <geom name="pedestal" type="cylinder" size=".120 .90" contype="0" conaffinity="0" rgba="0.3 0.3 0.32 1" pos="0 -0.04 0.9" />
    <body name="link0" childclass="arm" pos="0 0 1.8" euler="0 0 1.57">
      <inertial pos="-0.041 0 0.05" mass="0.63" diaginertia="0.00315 0.00388 0.00429" />
      <geom name="link0" fromto="-0.04 0 0.07 0 0 0.07" size="0.07" />
      <body name="link1" pos="0 0 0.333" gravcomp="1">
        <inertial pos="0.0039 0.0021 -0.0476" mass="4.97" diaginertia="0.7034 0.7066 0.0091" />
        <joint name="joint1" range="-2.8973 2.8973" />
        <geom name="link1" fromto="0 0 -0.19 0 0 -0.02" size="0.06" />
        <body name="link2" quat="0.7071067811865476 -0.7071067811865476 0 0" gravcomp="1">
          <inertial pos="-0.0031 -0.0287 0.0035" mass="0.65" diaginertia="0.0080 0.0281 0.0260" />
          <joint name="joint2" range="-1.7628 1.7628" />
          <geom name="link2" fromto="0 0 0 0 -0.14 0" size="0.06" />
          <body name="link3" pos="0 -0.316 0" quat="0.7071067811865476 0.7071067811865476 0 0" gravcomp="1">
            <inertial pos="0.0275 0.0393 -0.0665" mass="3.23" diaginertia="0.0372 0.0362 0.0108" />
            <joint name="joint3" range="-2.8973 2.8973" />
            <geom name="link3" fromto="0 0 -0.16 0 0 -0.02" size="0.06" />
            <geom name="link3_elbow" fromto="0 0 0 0.0825 0 0" size="0.055" />
            <body name="link4" pos="0.0825 0 0" quat="0.7071067811865476 0.7071067811865476 0 0" gravcomp="1">
              <inertial pos="-0.0532 0.1044 0.0275" mass="3.59" diaginertia="0.0259 0.0196 0.0283" />
              <joint name="joint4" range="-3.0718 -0.0698" />
              <geom name="link4" fromto="0 0 -0.055 0 0 0.055" size="0.055" />
              <geom name="link4_arm" fromto="-0.0825 0.06 0 -0.0825 0.16 0" size="0.055" />
              <body name="link5" pos="-0.0825 0.384 0" quat="0.7071067811865476 -0.7071067811865476 0 0" gravcomp="1">
                <inertial pos="-0.0120 0.0411 -0.0384" mass="1.23" diaginertia="0.0355 0.0295 0.0086" />
                <joint name="joint5" range="-2.8973 2.8973" />
                <geom name="link5" fromto="0 0 -0.26 0 0 -0.06" size="0.055" />
                <body name="link6" quat="0.7071067811865476 0.7071067811865476 0 0" gravcomp="1">
                  <inertial pos="0.0601 -0.0141 -0.0105" mass="1.67" diaginertia="0.0020 0.0044 0.0054" />
                  <joint name="joint6" range="-0.0175 3.7525" />
                  <geom name="link6" fromto="0 0 0 0.088 0 0" size="0.05" />
                  <body name="link7" pos="0.088 0 0" quat="0.7071067811865476 0.7071067811865476 0 0" gravcomp="1">
                    <inertial pos="0.0105 -0.0043 0.0616" mass="0.74" diaginertia="0.0125 0.0100 0.0048" />
                    <joint name="joint7" range="-2.8973 2.8973" />
                    <geom name="link7" fromto="0 0 0.0 0 0 0.06" size="0.045" />
                    <body name="hand" pos="0 0 0.107" quat="0.9238795325112867 0 0 -0.3826834323650898" gravcomp="1">
                      <inertial pos="-0.01 0 0.03" mass="0.73" diaginertia="0.0010 0.0025 0.0017" />
                      <geom name="hand" type="box" pos="0 0 0.03" size="0.025 0.1 0.028" />
                      <body name="ee" pos="0 0 0.1034">
                        <inertial pos="0 0 0" mass="0.001" diaginertia="1e-7 1e-7 1e-7" />
                        <site name="ee_site" size="0.005" rgba="1 0 0 1" />
                      </body>
                      <body name="finger1" pos="0 0 0.0584" gravcomp="1" childclass="finger">
                        <inertial pos="0 0.01 0.03" mass="0.015" diaginertia="2.4e-6 2.4e-6 7.5e-7" />
                        <joint name="finger_joint1" axis="0 1 0" />
                        <geom name="finger1" pos="0 0.006 0.0325" size="0.011 0.006 0.0325" />
                      </body>
                      <body name="finger2" pos="0 0 0.0584" gravcomp="1" childclass="finger">
                        <inertial pos="0 -0.01 0.03" mass="0.015" diaginertia="2.4e-6 2.4e-6 7.5e-7" />
                        <joint name="finger_joint2" axis="0 -1 0" />
                        <geom name="finger2" pos="0 -0.006 0.0325" size="0.011 0.006 0.0325" />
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
    <body name="desk" pos="-0.1 0.75 0">
      <body name="counters1" pos="0 0 0">
        <body name="counters" childclass="counters">
          <geom material="counter_blue" mesh="cabinetbase" name="counters_geom0" />
          <geom material="counter_marble" mesh="countertop" name="counters_geom1" />
          <geom material="counter_marble" pos="-0.855 -0.508 1.57" size="0.463 1.08 0.03" type="box" name="counters_geom2" />
          <geom mesh="faucet" pos="0.904 -0.172 1.511" name="counters_geom3" />
          <geom pos="0.9 0.085 1.83" size="0.035 0.05" type="cylinder" name="counters_geom4" />
          <geom pos="0.9 0.085 1.92" size="0.025 0.08" type="capsule" name="counters_geom5" />
          <geom euler="1.57 0 0" pos="0.9 0.2 2" size="0.025 0.11" type="capsule" name="counters_geom6" />
          <geom pos="0.9 0.317 1.8" size="0.025 0.2" type="capsule" name="counters_geom7" />
          <geom pos="0.9 0.317 1.67" size="0.032 0.07" type="cylinder" name="counters_geom8" />
          <geom pos="0.947 0.318 1.68" euler="0 1.57 0" size="0.029 0.03" type="cylinder" name="counters_geom9" />
          <geom pos="0.99 0.318 1.68" euler="0 1.57 0" size="0.035 0.013 " type="cylinder" name="counters_geom10" />
          <geom euler="1.57 0 0" pos="0.99 0.26 1.68" size="0.01 0.03" type="capsule" name="counters_geom11" />
          <geom euler="0 1.57 0" pos="0.909 -0.695 1.39" size="0.022 0.28" type="cylinder" name="counters_geom12" />
          <geom euler="1.57 0 0" pos="0.71 -0.665 1.39" size="0.018 0.03" type="cylinder" name="counters_geom13" />
          <geom euler="1.57 0 0" pos="1.108 -0.665 1.39" size="0.018 0.03" type="cylinder" name="counters_geom14" />
          <geom euler="0 1.57 0" pos="0.909 -0.695 1.14" size="0.022 0.28" type="cylinder" name="counters_geom15" />
          <geom euler="1.57 0 0" pos="0.71 -0.665 1.14" size="0.018 0.03" type="cylinder" name="counters_geom16" />
          <geom euler="1.57 0 0" pos="1.108 -0.665 1.14" size="0.018 0.03" type="cylinder" name="counters_geom17" />
          <geom class="counter_collision" euler="0 1.57 0" pos="0.909 -0.695 1.39" size="0.022 0.28" type="cylinder" mass=".1" name="counters_geom18" />
          <geom class="counter_collision" euler="1.57 0 0" pos="0.71 -0.665 1.39" size="0.018 0.03" type="cylinder" mass=".02" name="counters_geom19" />
          <geom class="counter_collision" euler="1.57 0 0" pos="1.108 -0.665 1.39" size="0.018 0.03" type="cylinder" mass=".02" name="counters_geom20" />
          <geom class="counter_collision" euler="0 1.57 0" pos="0.909 -0.695 1.14" size="0.022 0.28" type="cylinder" mass=".1" name="counters_geom21" />
          <geom class="counter_collision" euler="1.57 0 0" pos="0.71 -0.665 1.14" size="0.018 0.03" type="cylinder" mass=".02" name="counters_geom22" />
          <geom class="counter_collision" euler="1.57 0 0" pos="1.108 -0.665 1.14" size="0.018 0.03" type="cylinder" mass=".02" name="counters_geom23" />
          <geom class="counter_collision" pos="-0.86 -0.5 0.78" size="0.46 1.07 0.777" type="box" mass="5" name="counters_geom24" />
          <geom class="counter_collision" pos="0.907 -0.045 0.71" size="0.304 0.606 0.71" type="box" mass="3" name="counters_geom25" />
          <geom class="counter_collision" pos="-0.855 -0.508 1.57" size="0.463 1.08 0.03" type="box" mass=".5" name="counters_geom26" />
          <geom class="counter_collision" pos="1.159 -0.045 1.57" size="0.051 0.611 0.03" type="box" mass=".2" name="counters_geom27" />
          <geom class="counter_collision" pos="0.649 -0.045 1.57" size="0.051 0.611 0.03" type="box" mass=".2" name="counters_geom28" />
          <geom class="counter_collision" pos="0.904 0.4 1.57" size="0.204 0.165 0.03" type="box" mass=".2" name="counters_geom29" />
          <geom class="counter_collision" pos="0.904 -0.617 1.57" size="0.204 0.039 0.03" type="box" mass=".2" name="counters_geom30" />
          <geom class="counter_collision" pos="1.158 -0.04 1.47" size="0.05 0.61 0.076" type="box" mass=".2" name="counters_geom31" />
          <geom class="counter_collision" pos="0.652 -0.04 1.47" size="0.05 0.61 0.076" type="box" mass=".2" name="counters_geom32" />
          <geom class="counter_collision" pos="0.904 0.401 1.47" size="0.204 0.166 0.076" type="box" mass=".2" name="counters_geom33" />
          <geom class="counter_collision" pos="0.904 -0.611 1.47" size="0.206 0.034 0.076" type="box" mass=".2" name="counters_geom34" />
          <geom class="counter_collision" pos="0.9 0.085 1.83" size="0.035 0.05" type="cylinder" mass=".02" name="counters_geom35" />
          <geom class="counter_collision" pos="0.9 0.085 1.92" size="0.025 0.08" type="capsule" mass=".02" name="counters_geom36" />
          <geom class="counter_collision" euler="1.57 0 0" pos="0.9 0.2 2" size="0.025 0.11" type="capsule" mass=".02" name="counters_geom37" />
          <geom class="counter_collision" pos="0.9 0.317 1.8" size="0.025 0.2" type="capsule" mass=".02" name="counters_geom38" />
          <geom class="counter_collision" pos="0.9 0.317 1.67" size="0.032 0.07" type="cylinder" mass=".02" name="counters_geom39" />
          <geom class="counter_collision" pos="0.947 0.318 1.68" euler="0 1.57 0" size="0.029 0.03" type="cylinder" mass=".02" name="counters_geom40" />
          <geom class="counter_collision" pos="0.99 0.318 1.68" euler="0 1.57 0" size="0.035 0.013 " type="cylinder" mass=".02" name="counters_geom41" />
          <geom class="counter_collision" euler="1.57 0 0" pos="0.99 0.26 1.68" size="0.01 0.03" type="capsule" mass=".02" name="counters_geom42" />
        </body>
      </body>
      <body name="oven" pos="0 0 0">
        <light class="ovenlight" name="ovenlight" pos="0 .2 2.25" dir="0 -.02 -.1" attenuation="0.05 0.05 0.05" cutoff="75" diffuse=".7 .65 .65" specular=".3 .3 .3" />
        <body name="ovenroot" childclass="oven" pos="0.115 -0.2921 0.9834">
          <geom material="oven_black" mesh="burnerplate" pos="-0.24 -0.119 0.629" name="ovenroot_geom0" />
          <geom material="oven_black" mesh="burnerplate" pos="-0.237 0.322 0.629" name="ovenroot_geom1" />
          <geom material="oven_black" mesh="burnerplate" pos="0.204 0.322 0.629" name="ovenroot_geom2" />
          <geom material="oven_black" mesh="burnerplate" pos="0.206 -0.119 0.629" name="ovenroot_geom3" />
          <geom material="oven_black" euler="1.57 0 0" pos="-.215 -0.36 -0.682" size="0.018 0.03" type="cylinder" name="ovenroot_geom4" />
          <geom material="oven_black" euler="1.57 0 0" pos=".184 -0.36 -0.682" size="0.018 0.03" type="cylinder" name="ovenroot_geom5" />
          <geom material="oven_black" euler="0 1.57 0" pos="-0.015 -0.39 -0.682" size="0.022 0.28" type="cylinder" name="ovenroot_geom6" />
          <geom material="oven_black" euler="1.57 0 0" pos="-.215 -0.36 0.254" size="0.018 0.03" type="cylinder" name="ovenroot_geom7" />
          <geom material="oven_black" euler="1.57 0 0" pos=".184 -0.36 0.254" size="0.018 0.03" type="cylinder" name="ovenroot_geom8" />
          <geom material="oven_black" euler="0 1.57 0" pos="-0.015 -0.39 0.254" size="0.022 0.28" type="cylinder" name="ovenroot_geom9" />
          <geom material="oven_black" mesh="oventop" pos="-0.017 0.275 0.607" name="ovenroot_geom10" />
          <geom material="oven_black" mesh="ovenwindow" pos="0.9793 0.2921 -1.1877" name="ovenroot_geom11" />
          <geom material="oven_black" pos="-0.011 -.327 -.05" size="0.35 0.016 0.22" type="box" name="ovenroot_geom12" />
          <geom mesh="stoverim" pos="0.203 0.323 0.619" name="ovenroot_geom13" />
          <geom mesh="stoverim" pos="-0.24 -0.12 0.619" name="ovenroot_geom14" />
          <geom mesh="stoverim" pos="-0.237 0.323 0.619" name="ovenroot_geom15" />
          <geom mesh="stoverim" pos="0.207 -0.12 0.619" name="ovenroot_geom16" />
          <geom pos="-0.017 -.326 .455" size="0.5 0.016 0.12" type="box" name="ovenroot_geom17" />
          <geom pos="-0.017 -.326 -.795" size="0.5 0.016 0.185" type="box" name="ovenroot_geom18" />
          <geom pos="-0.017 -.326 -.14" size="0.5 0.016 0.465" type="box" name="ovenroot_geom19" />
          <geom pos="-0.017 0.295 -0.2" size="0.5 0.602 0.78" type="box" name="ovenroot_geom20" />
          <geom class="oven_collision" pos="-0.017 0.28 -0.175" size="0.5 0.625 0.81" type="box" mass="5" name="ovenroot_geom21" />
          <geom class="oven_collision" euler="1.57 0 0" pos="-.215 -0.36 -0.682" size="0.018 0.03" type="cylinder" mass=".2" name="ovenroot_geom22" />
          <geom class="oven_collision" euler="1.57 0 0" pos=".184 -0.36 -0.682" size="0.018 0.03" type="cylinder" mass=".2" name="ovenroot_geom23" />
          <geom class="oven_collision" euler="0 1.57 0" pos="-0.015 -0.39 -0.682" size="0.022 0.28" type="cylinder" mass=".2" name="ovenroot_geom24" />
          <geom class="oven_collision" euler="1.57 0 0" pos="-.215 -0.36 0.254" size="0.018 0.03" type="cylinder" mass=".2" name="ovenroot_geom25" />
          <geom class="oven_collision" euler="1.57 0 0" pos=".184 -0.36 0.254" size="0.018 0.03" type="cylinder" mass=".2" name="ovenroot_geom26" />
          <geom class="oven_collision" euler="0 1.57 0" pos="-0.015 -0.39 0.254" size="0.022 0.28" type="cylinder" mass=".2" name="ovenroot_geom27" />
          <body name="knob_1" euler="1.57 0 0" pos="-0.148 0.22 1.243">
            <joint name="knob_Joint_1" axis="0 0 1" type="hinge" limited="true" range="-1.57 0" />
            <geom type="box" pos="0 0 .038" size=".014 .048 .018" name="knob_1_geom0" />
            <geom type="cylinder" pos="0 0 .013" size=".05 .008" name="knob_1_geom1" />
            <geom type="cylinder" pos="0 0.048 .037" size=".014 .018" rgba="1 0 0 1" name="knob_1_geom2" />
            <geom class="oven_collision" type="box" pos="0 0 .038" size=".014 .048 .018" mass=".01" name="knob_1_geom3" />
            <geom class="oven_collision" type="cylinder" pos="0 0 .013" size=".05 .008" mass=".01" name="knob_1_geom4" />
            <site type="sphere" name="knob1_site" pos="0 0 .038" size=".01" group="3" rgba="1 1 0 1" />
          </body>
          <body name="Burner_1" pos="0.206 -0.119 0.61">
            <inertial pos="0 0 0" mass=".01" diaginertia="0.001 0.001 0.001" />
            <joint name="bottom_right_burner" axis="0 0 -1" type="slide" limited="true" range="-0.009 0" />
            <geom material="oven_burner" size="0.1 0.01" type="cylinder" name="Burner_1_geom0" />
          </body>
          <body name="knob_2" euler="1.57 0 0" pos="-0.271 0.22 1.243">
            <joint name="knob_Joint_2" axis="0 0 1" type="hinge" limited="true" range="-1.57 0" />
            <geom type="box" pos="0 0 .038" size=".014 .048 .018" name="knob_2_geom0" />
            <geom type="cylinder" pos="0 0 .013" size=".05 .008" name="knob_2_geom1" />
            <geom type="cylinder" pos="0 0.048 .037" size=".014 .018" rgba="1 0 0 1" name="knob_2_geom2" />
            <geom class="oven_collision" type="box" pos="0 0 .038" size=".014 .048 .018" mass=".01" name="knob_2_geom3" />
            <geom class="oven_collision" type="cylinder" pos="0 0 .013" size=".05 .008" mass=".01" name="knob_2_geom4" />
            <site type="sphere" name="knob2_site" pos="0 0 .038" size=".01" group="3" rgba="0 0 1 1" />
          </body>
          <body name="Burner_2" pos="-0.24 -0.119 0.61">
            <inertial pos="0 0 0" mass=".01" diaginertia="0.001 0.001 0.001" />
            <joint name="bottom_left_burner" axis="0 0 -1" type="slide" limited="true" stiffness="1" range="-0.009 0" />
            <geom material="oven_burner" size="0.1 0.01" type="cylinder" group="1" name="Burner_2_geom0" />
          </body>
          <body name="knob_3" euler="1.57 0 0" pos="-0.148 0.22 1.357">
            <joint name="knob_Joint_3" axis="0 0 1" type="hinge" limited="true" range="-1.57 0" />
            <geom type="box" pos="0 0 .038" size=".014 .048 .018" name="knob_3_geom0" />
            <geom type="cylinder" pos="0 0 .013" size=".05 .008" name="knob_3_geom1" />
            <geom type="cylinder" pos="0 0.048 .037" size=".014 .018" rgba="1 0 0 1" name="knob_3_geom2" />
            <geom class="oven_collision" type="box" pos="0 0 .038" size=".014 .048 .018" mass=".01" name="knob_3_geom3" />
            <geom class="oven_collision" type="cylinder" pos="0 0 .013" size=".05 .008" mass=".01" name="knob_3_geom4" />
            <site type="sphere" name="knob3_site" pos="0 0 .038" size=".01" group="3" rgba="0 1 0 1" />
          </body>
          <body name="Burner_3" pos="0.204 0.322 0.61">
            <inertial pos="0 0 0" mass=".01" diaginertia="0.001 0.001 0.001" />
            <joint name="top_right_burner" axis="0 0 -1" type="slide" limited="true" stiffness="1" range="-0.009 0" />
            <geom material="oven_burner" size="0.1 0.01" type="cylinder" group="1" name="Burner_3_geom0" />
          </body>
          <body name="knob_4" euler="1.57 0 0" pos="-0.271 0.22 1.357">
            <joint name="knob_Joint_4" axis="0 0 1" type="hinge" limited="true" range="-1.57 0" />
            <geom type="box" pos="0 0 .038" size=".014 .048 .018" name="knob_4_geom0" />
            <geom type="cylinder" pos="0 0 .013" size=".05 .008" name="knob_4_geom1" />
            <geom type="cylinder" pos="0 0.048 .037" size=".014 .018" rgba="1 0 0 1" name="knob_4_geom2" />
            <geom class="oven_collision" type="box" pos="0 0 .038" size=".014 .048 .018" mass=".01" name="knob_4_geom3" />
            <geom class="oven_collision" type="cylinder" pos="0 0 .013" size=".05 .008" mass=".01" name="knob_4_geom4" />
            <site type="sphere" name="knob4_site" pos="0 0 .038" size=".01" group="3" rgba="1 0 0 1" />
          </body>
          <body name="Burner_4" pos="-0.237 0.322 0.61">
            <inertial pos="0 0 0" mass=".01" diaginertia="0.001 0.001 0.001" />
            <joint name="top_left_burner" axis="0 0 -1" type="slide" limited="true" stiffness="1" range="-0.009 0" />
            <geom material="oven_burner" size="0.1 0.01" type="cylinder" group="1" name="Burner_4_geom0" />
          </body>
        </body>
        <body name="hoodroot" pos="0.1 0.188 2.33" childclass="oven">
          <geom material="oven_black" mesh="hood" pos="-0.1 -0.2896 -2.329" name="hoodroot_geom0" />
          <geom class="oven_collision" pos="0 0.073 -0.046" size="0.502 0.336 0.12" type="box" mass="2" name="hoodroot_geom1" />
          <body name="lightswitchbaseroot" pos="-0.4 -0.2473 -0.05">
            <geom mesh="lightswitchbase" pos="0 -0.0123 0" euler="-1.57 0 0" name="lightswitchbaseroot_geom0" />
            <body name="lightswitchroot">
              <inertial pos="-0.0046 0.35 0.0131" mass=".1" diaginertia="0.001 0.001 0.001" />
              <joint axis="0 0 1" limited="true" name="light_switch" frictionloss="1" range="-0.7 0" type="hinge" />
              <geom pos="0.0252 -0.06 0" euler="-1.57 -.4 0" size="0.02 0.035" type="capsule" name="lightswitchroot_geom0" />
              <geom class="oven_collision" euler="-1.57 -.4 0" pos="0.0263 -0.065 0" size="0.021 0.03" type="capsule" mass=".01" name="lightswitchroot_geom1" />
              <site type="sphere" name="light_site" pos="0.0315 -0.075 0" size=".01" group="3" rgba="1 0 0 1" />
            </body>
          </body>
          <body name="lightblock_hinge" pos="-0.0044 -0.3 -0.1361">
            <inertial pos="-0.0046 0.35 0.0131" mass=".01" diaginertia="0.001 0.001 0.001" />
            <joint axis="0 0 -1" type="slide" limited="true" name="light_joint" frictionloss="1" range="-0.05 0" />
            <geom material="oven_block" pos="-0.008 0.4 -0.01" size="0.4 0.3 0.015" type="box" name="lightblock_hinge_geom0" />
          </body>
        </body>
      </body>
      <body name="backwall" pos="0 0 0">
        <body name="wallroot" childclass="backwall" pos="0.059 0.584 1.587">
          <geom pos="-.11 0.06 .6" size="1.26 0.07 0.6" type="box" name="wallroot_geom0" />
          <geom material="wall_white" pos="-0.11 0.06 0.145" size="1.26 0.08 0.145" type="box" name="wallroot_geom1" />
          <geom class="wall_collision" pos="-.11 0.06 .6" size="1.26 0.07 0.6" type="box" mass=".2" name="wallroot_geom2" />
          <geom class="wall_collision" pos="-0.11 0.06 0.145" size="1.26 0.08 0.145" type="box" mass=".2" name="wallroot_geom3" />
        </body>
        <body euler="0 0 1.57" name="wall2" childclass="backwall" pos="-1.305 -0.546 1.587">
          <geom pos="0.044 .06 0.6" size="1.079 0.07 0.6" type="box" name="wall2_geom0" />
          <geom material="wall_white" pos="0.044 .06 0.145" size="1.079 0.08 0.145" type="box" name="wall2_geom1" />
          <geom class="wall_collision" pos="0.044 .06 0.6" size="1.079 0.07 0.6" type="box" mass=".2" name="wall2_geom2" />
          <geom class="wall_collision" pos="0.044 .06 0.145" size="1.079 0.08 0.145" type="box" mass=".2" name="wall2_geom3" />
        </body>
      </body>
      <body name="slidecabinet" pos="0.4 0.3 2.6">
        <body name="slide" childclass="slidecabinet">
          <geom pos="-0.225 0 -0.18" size="0.223 0.3 0.02" type="box" name="slide_geom0" />
          <geom pos="0.224 0 0" size="0.226 0.3 0.2" type="box" name="slide_geom1" />
          <geom pos="-0.225 0 0.18" size="0.223 0.3 0.02" type="box" name="slide_geom2" />
          <geom pos="-0.426 0 0" size="0.022 0.3 0.16" type="box" name="slide_geom3" />
          <geom pos="-0.2 0.276 0.0" size="0.21 0.024 0.16" type="box" name="slide_geom4" />
          <geom class="slide_collision" pos="-0.225 0 -0.18" size="0.223 0.3 0.02" type="box" mass=".2" name="slide_geom5" />
          <geom class="slide_collision" pos="0.224 0 0" size="0.226 0.3 0.2" type="box" mass="1" name="slide_geom6" />
          <geom class="slide_collision" pos="-0.225 0 0.18" size="0.223 0.3 0.02" type="box" mass=".2" name="slide_geom7" />
          <geom class="slide_collision" pos="-0.426 0 0" size="0.022 0.3 0.16" type="box" mass=".2" name="slide_geom8" />
          <geom class="slide_collision" pos="-0.2 0.276 0" size="0.2 0.024 0.16" type="box" mass=".2" name="slide_geom9" />
          <body name="slidelink" pos="-0.225 -0.32 0">
            <joint name="slide_cabinet" axis="1 0 0" type="slide" range="0 0.44" />
            <geom material="M_slide_metal" euler="1.57 0 0" pos="-0.183 -0.06 -0.114" size="0.019 0.053 0.019" type="cylinder" name="slidelink_geom0" />
            <geom material="M_slide_metal" euler="1.57 0 0" pos="-0.183 -0.06 0.114" size="0.019 0.053 0.019" type="cylinder" name="slidelink_geom1" />
            <geom material="M_slide_metal" pos="-0.183 -0.123 0" size="0.022 0.159" type="cylinder" name="slidelink_geom2" />
            <geom pos="0 -.02 0" size="0.225 0.03 0.195" type="box" name="slidelink_geom3" />
            <geom class="slide_collision" pos="0 -.02 0" size="0.225 0.03 0.195" type="box" mass=".2" name="slidelink_geom4" />
            <geom class="slide_collision" euler="1.57 0 0" pos="-0.183 -0.06 -0.114" size="0.019 0.053 0.019" type="cylinder" mass=".02" name="slidelink_geom5" />
            <geom class="slide_collision" euler="1.57 0 0" pos="-0.183 -0.06 0.114" size="0.019 0.053 0.019" type="cylinder" mass=".02" name="slidelink_geom6" />
            <geom class="slide_collision" pos="-0.183 -0.123 0" size="0.022 0.159" type="cylinder" mass=".1" name="slidelink_geom7" />
            <site type="sphere" name="slide_site" pos="-0.183 -0.123 0" size=".01" group="3" />
          </body>
        </body>
      </body>
      <body name="hingecabinet" pos="-0.504 0.28 2.6">
        <body name="hingecab" childclass="hingecabinet">
          <geom material="M_hinge_blue" size="0.04 0.3 0.2" type="box" name="hingecab_geom0" />
          <geom material="M_hinge_blue" pos="0.38 0 0" size="0.02 0.3 0.2" type="box" name="hingecab_geom1" />
          <geom material="M_hinge_blue" pos="-0.38 0 0" size="0.02 0.3 0.2" type="box" name="hingecab_geom2" />
          <geom material="M_hinge_blue" pos="-0.2 0 0.18" size="0.16 0.3 0.02" type="box" name="hingecab_geom3" />
          <geom material="M_hinge_blue" pos="-0.2 0 -0.18" size="0.16 0.3 0.02" type="box" name="hingecab_geom4" />
          <geom material="M_hinge_blue" pos="0.2 0 -0.18" size="0.16 0.3 0.02" type="box" name="hingecab_geom5" />
          <geom material="M_hinge_blue" pos="0.2 0 0.18" size="0.16 0.3 0.02" type="box" name="hingecab_geom6" />
          <geom material="M_hinge_blue" pos="-0.2 0.28 0" size="0.16 0.02 0.16" type="box" name="hingecab_geom7" />
          <geom material="M_hinge_blue" pos="0.2 0.28 0" size="0.16 0.02 0.16" type="box" name="hingecab_geom8" />
          <geom class="hinge_collision" size="0.04 0.3 0.2" type="box" mass=".3" name="hingecab_geom9" />
          <geom class="hinge_collision" pos="0.38 0 0" size="0.02 0.3 0.2" type="box" mass=".2" name="hingecab_geom10" />
          <geom class="hinge_collision" pos="-0.38 0 0" size="0.02 0.3 0.2" type="box" mass=".2" name="hingecab_geom11" />
          <geom class="hinge_collision" pos="-0.2 0 0.18" size="0.16 0.3 0.02" type="box" mass=".2" name="hingecab_geom12" />
          <geom class="hinge_collision" pos="-0.2 0 -0.18" size="0.16 0.3 0.02" type="box" mass=".2" name="hingecab_geom13" />
          <geom class="hinge_collision" pos="0.2 0 -0.18" size="0.16 0.3 0.02" type="box" mass=".2" name="hingecab_geom14" />
          <geom class="hinge_collision" pos="0.2 0 0.18" size="0.16 0.3 0.02" type="box" mass=".2" name="hingecab_geom15" />
          <geom class="hinge_collision" pos="-0.2 0.28 0" size="0.16 0.02 0.16" type="box" mass=".2" name="hingecab_geom16" />
          <geom class="hinge_collision" pos="0.2 0.28 0" size="0.16 0.02 0.16" type="box" mass=".2" name="hingecab_geom17" />
          <body name="hingeleftdoor" pos="-0.38 -0.32 0">
            <joint axis="0 0 1" name="left_hinge_cabinet" range="-1.57 0" type="hinge" />
            <geom material="M_hinge_metal" pos="0.302 -0.128 0" size="0.022 0.16" type="cylinder" name="hingeleftdoor_geom0" />
            <geom material="M_hinge_metal" pos="0.302 -0.061 0.114" euler="1.57 0 0" size="0.019 0.053 0.02" type="cylinder" name="hingeleftdoor_geom1" />
            <geom material="M_hinge_metal" pos="0.302 -0.061 -0.114" euler="1.57 0 0" size="0.019 0.053 0.02" type="cylinder" name="hingeleftdoor_geom2" />
            <geom material="M_hinge_blue" pos="0.184 -.015 0" size="0.193 0.03 0.2" type="box" name="hingeleftdoor_geom3" />
            <geom class="hinge_collision" pos="0.184 -.015 0" size="0.193 0.03 0.2" type="box" mass=".2" name="hingeleftdoor_geom4" />
            <geom class="hinge_collision" pos="0.302 -0.128 0" size="0.022 0.16" type="cylinder" mass=".1" name="hingeleftdoor_geom5" />
            <geom class="hinge_collision" pos="0.302 -0.061 0.114" euler="1.57 0 0" size="0.019 0.053 0.02" type="cylinder" mass=".02" name="hingeleftdoor_geom6" />
            <geom class="hinge_collision" pos="0.302 -0.061 -0.114" euler="1.57 0 0" size="0.019 0.053 0.02" type="cylinder" mass=".02" name="hingeleftdoor_geom7" />
            <site type="sphere" name="hinge_site1" pos="0.302 -0.128 0" size=".01" group="3" rgba="1 0 0 1" />
          </body>
          <body name="hingerightdoor" pos="0.38 -0.32 0">
            <joint axis="0 0 1" name="right_hinge_cabinet" range="0 1.57" type="hinge" />
            <geom material="M_hinge_blue" pos="-0.185 -.015 0" size="0.193 0.03 0.2" type="box" name="hingerightdoor_geom0" />
            <geom material="M_hinge_metal" pos="-0.302 -0.128 0" size="0.022 0.16" type="cylinder" name="hingerightdoor_geom1" />
            <geom material="M_hinge_metal" pos="-0.302 -0.061 -0.114" euler="1.57 0 0" size="0.019 0.053 0.02" type="cylinder" name="hingerightdoor_geom2" />
            <geom material="M_hinge_metal" pos="-0.302 -0.061 0.114" euler="1.57 0 0" size="0.019 0.053 0.02" type="cylinder" name="hingerightdoor_geom3" />
            <geom class="hinge_collision" pos="-0.302 -0.128 0" size="0.022 0.16" type="cylinder" mass=".1" name="hingerightdoor_geom4" />
            <geom class="hinge_collision" pos="-0.302 -0.061 -0.114" euler="1.57 0 0" size="0.019 0.053 0.02" type="cylinder" mass=".02" name="hingerightdoor_geom5" />
            <geom class="hinge_collision" pos="-0.302 -0.061 0.114" euler="1.57 0 0" size="0.019 0.053 0.02" type="cylinder" mass=".02" name="hingerightdoor_geom6" />
            <geom class="hinge_collision" pos="-0.185 -.015 0" size="0.193 0.03 0.2" type="box" mass=".2" name="hingerightdoor_geom7" />
            <site type="sphere" name="hinge_site2" pos="-0.302 -0.128 0" size=".01" group="3" rgba="0 1 0 1" />
          </body>
        </body>
      </body>
      <body name="microwave" pos="-0.750 -0.025 1.6" euler="0 0 0.3">
        <body name="microroot" childclass="microwave">
          <geom mesh="micro" name="microroot_geom0" />
          <geom material="micro_metal" mesh="microbutton" name="microroot_geom1" />
          <geom material="micro_metal" mesh="microfeet" name="microroot_geom2" />
          <geom class="micro_collision" pos="-0.316 0.023 0.187" size="0.029 0.199 0.187" type="box" mass=".5" name="microroot_geom3" />
          <geom class="micro_collision" pos="0.236 0.023 0.187" size="0.109 0.199 0.187" type="box" mass=".5" name="microroot_geom4" />
          <geom class="micro_collision" pos="-0.081 0.191 0.187" size="0.207 0.03 0.187" type="box" mass=".5" name="microroot_geom5" />
          <geom class="micro_collision" pos="-0.08 -0.007 0.355" size="0.207 0.169 0.019" type="box" mass=".5" name="microroot_geom6" />
          <geom class="micro_collision" pos="-0.08 -0.008 0.024" size="0.207 0.168 0.024" type="box" mass=".5" name="microroot_geom7" />
          <geom class="micro_collision" pos="0.26 -0.197 0.187" size="0.085 0.024 0.187" type="box" mass=".5" name="microroot_geom8" />
          <body name="microdoorroot" pos="-0.345 -0.176 0.192">
            <joint axis="0 0 1" limited="true" name="microwave" range="-2.094 0" type="hinge" />
            <geom mesh="microdoor" pos="0.345 0.176 -0.192" name="microdoorroot_geom0" />
            <geom material="micro_window" mesh="microwindow" pos="0.345 0.176 -0.192" name="microdoorroot_geom1" />
            <geom material="micro_metal" pos="0.475 -0.108 0" size="0.02 0.13" type="capsule" name="microdoorroot_geom2" />
            <geom material="micro_metal" euler="1.57 0 0" pos="0.475 -0.075 .13" size="0.02 0.03" type="capsule" name="microdoorroot_geom3" />
            <geom material="micro_metal" euler="1.57 0 0" pos="0.475 -0.075 -.13" size="0.02 0.03" type="capsule" name="microdoorroot_geom4" />
            <geom class="micro_collision" pos="0.475 -0.108 0" size="0.02 0.13" type="capsule" mass="0.020" name="microdoorroot_geom5" />
            <geom class="micro_collision" euler="1.57 0 0" pos="0.475 -0.075 .13" size="0.02 0.03" type="capsule" mass="0.020" name="microdoorroot_geom6" />
            <geom class="micro_collision" euler="1.57 0 0" pos="0.475 -0.075 -.13" size="0.02 0.03" type="capsule" mass="0.020" name="microdoorroot_geom7" />
            <geom class="micro_collision" pos="0.259 -0.026 0" size="0.259 0.024 0.185" type="box" mass="0.20" name="microdoorroot_geom8" />
            <site type="sphere" name="microhandle_site" pos="0.475 -0.108 0" size=".01" group="3" rgba="1 1 0 1" />
          </body>
        </body>
      </body>
    </body>
    <body name="kettle" pos="-0.269 0.35 1.626">
      <freejoint name="kettle" />
      <body name="kettleroot" childclass="kettle">
        <geom mesh="kettle" name="kettleroot_geom0" />
        <geom material="kettle_wood" euler="0 1.57 0" pos="0 0 0.259" size="0.032 0.1" type="capsule" name="kettleroot_geom1" />
        <geom material="kettle_wood" euler="0 1.57 0" pos="0 0 0.13" size="0.011" type="sphere" name="kettleroot_geom2" />
        <geom euler="0 1.57 0" pos="0 0 0.259" size="0.02 0.115" type="capsule" name="kettleroot_geom3" />
        <geom pos="0.092 0 0.186" size="0.02 0.07" type="capsule" name="kettleroot_geom4" />
        <geom pos="-0.092 0 0.185" size="0.02 0.07" type="capsule" name="kettleroot_geom5" />
        <geom material="kettle_wood" pos="-0.092 0 0.22" size="0.022 0.015" type="capsule" name="kettleroot_geom6" />
        <geom material="kettle_wood" pos="0.092 0 0.22" size="0.022 0.015" type="capsule" name="kettleroot_geom7" />
        <geom class="kettle_collision" euler="0 1.57 0" pos="0 0 0.259" size="0.032 0.1" type="capsule" mass=".02" name="kettleroot_geom8" />
        <geom class="kettle_collision" pos="0.092 0 0.18" size="0.023 0.06" type="capsule" mass=".02" name="kettleroot_geom9" />
        <geom class="kettle_collision" pos="-0.092 0 0.18" size="0.023 0.06" type="capsule" mass=".02" name="kettleroot_geom10" />
        <geom class="kettle_collision" euler="0 2.25 0" pos="-0.126 0 0.07" size="0.031 0.05" type="cylinder" mass=".02" name="kettleroot_geom11" />
        <geom class="kettle_collision" pos="0 0 0.058" size="0.122 0.122 0.058" type="box" mass=".8" name="kettleroot_geom12" />
        <site type="sphere" name="kettle_site" pos="0 0 0.259" size=".01" group="3" rgba="1 0 0 1" />
      </body>
    </body>
  </worldbody>
  <default>
    <default class="oven">
      <joint armature="0.001" damping="2" limited="true" />
      <geom conaffinity="0" contype="0" group="1" material="oven_metal" type="mesh" />
      <default class="ovenlight">
        <light directional="false" castshadow="true" attenuation="0.03 0.03 0.03" cutoff="100" exponent="25" diffuse=".7 .65 .65" specular=".3 .3 .3" />
      </default>
      <default class="oven_collision">
        <geom conaffinity="3" condim="3" contype="0" group="4" margin="0.001" material="oven_collision_blue" type="mesh" />
      </default>
    </default>
    <default class="counters">
      <joint damping="2" frictionloss="2" armature=".01" limited="true" />
      <geom conaffinity="0" contype="0" group="1" material="counter_metal" type="mesh" />
      <default class="counter_collision">
        <geom conaffinity="3" condim="3" contype="0" group="4" margin="0.001" material="counter_collision_blue" />
      </default>
    </default>
    <default class="backwall">
      <geom conaffinity="0" contype="0" group="1" material="wall_blue" />
      <default class="wall_collision">
        <geom conaffinity="3" condim="3" contype="0" group="4" margin="0.001" material="wall_collision_blue" />
      </default>
    </default>
    <default class="slidecabinet">
      <joint damping="2" frictionloss="2" armature=".01" limited="true" />
      <geom conaffinity="0" contype="0" group="1" material="M_slide_blue" type="mesh" />
      <default class="slide_collision">
        <geom conaffinity="3" condim="3" contype="0" group="4" margin="0.001" material="slide_collision_blue" />
      </default>
    </default>
    <default class="hingecabinet">
      <joint damping="2" frictionloss="2" armature=".01" limited="true" />
      <geom conaffinity="0" contype="0" group="1" material="M_hinge_wood" type="mesh" />
      <default class="hinge_collision">
        <geom conaffinity="3" condim="3" contype="0" group="4" margin="0.001" material="hinge_collision_blue" solimp=".8 .9 .01" solref=".02 1" />
      </default>
    </default>
    <default class="microwave">
      <joint damping="2" frictionloss="2" armature=".01" limited="true" />
      <geom conaffinity="0" contype="0" group="1" material="micro_black" type="mesh" />
      <default class="micro_collision">
        <geom conaffinity="3" condim="3" contype="0" group="4" margin="0.001" material="micro_collision_blue" solimp=".8 .9 .01" solref=".02 1" />
      </default>
    </default>
    <default class="kettle">
      <joint damping="2" frictionloss="2" armature=".01" limited="true" />
      <geom conaffinity="0" contype="0" group="1" material="kettle_white" type="mesh" />
      <default class="kettle_collision">
        <geom conaffinity="3" condim="4" contype="1" group="4" margin="0.001" material="kettle_collision_blue" solimp=".8 .9 .01" solref=".02 1" type="mesh" />
      </default>
    </default>
    <default class="arm">
      <joint damping="1" armature="0.1" />
      <geom type="capsule" contype="2" conaffinity="1" rgba="0.92 0.92 0.95 1" />
      <default class="finger">
        <joint type="slide" damping="10" armature="0.05" range="0 0.04" />
        <geom type="box" condim="4" friction="1.5 0.02 0.001" solref="0.01 1" solimp="0.95 0.99 0.001" rgba="0.25 0.25 0.28 1" />
      </default>
    </default>
  </default>
  <equality>
    <joint polycoef="0 174 0 0 0" joint1="knob_Joint_1" joint2="bottom_right_burner" />
    <joint polycoef="0 174 0 0 0" joint1="knob_Joint_2" joint2="bottom_left_burner" />
    <joint polycoef="0 174 0 0 0" joint1="knob_Joint_3" joint2="top_right_burner" />
    <joint polycoef="0 174 0 0 0" joint1="knob_Joint_4" joint2="top_left_burner" />
    <joint polycoef="0 14 0 0 0" joint1="light_switch" joint2="light_joint" />
    <joint joint1="finger_joint1" joint2="finger_joint2" solref="0.005 1" />
  </equality>
  <tendon>
    <fixed name="finger_split">
      <joint joint="finger_joint1" coef="0.5" />
      <joint joint="finger_joint2" coef="0.5" />
    </fixed>
  </tendon>
  <actuator>
    <position name="act_joint1" joint="joint1" kp="4500" kv="450" />
    <position name="act_joint2" joint="joint2" kp="4500" kv="450" />
    <position name="act_joint3" joint="joint3" kp="3500" kv="350" />
    <position name="act_joint4" joint="joint4" kp="3500" kv="350" />
    <position name="act_joint5" joint="joint5" kp="2000" kv="200" />
    <position name="act_joint6" joint="joint6" kp="2000" kv="200" />
    <position name="act_joint7" joint="joint7" kp="2000" kv="200" />
    <position name="gripper" tendon="finger_split" kp="800" kv="20" ctrlrange="0 0.04" forcerange="-40 40" />
  </actuator>
  <keyframe>
    <key name="home" qpos="-0.4154 -1.327 1.4848 -2.9754 0.6005 3.4726 1.6014 0.04 0.04 1.25561e-05 1.57437e-07 1.25561e-05 1.57437e-07 1.25561e-05 1.57437e-07 1.25561e-05 1.57437e-07 8.24417e-05 9.48283e-05 0 0 0 0 -0.269 0.35 1.61850858 0.999999999 1.34939e-19 -3.51612e-05 -7.50168e-19" ctrl="-0.4154 -1.327 1.4848 -2.9754 0.6005 3.4726 1.6014 0.04" />
  </keyframe>
</mujoco>
