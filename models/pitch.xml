<!-- The pitch: options, materials, collision classes, the ground and lights.
     soccer/sim/scene.py sizes the field for a game and fills the named bodies below: field lines
     (in the exported scene only: they never collide), the two goals (posts, crossbar, side, back and
     roof nets) and the landmark sites (4 corner flags, 4 goal posts); it adds the walls 5 m beyond
     every line, each its own static body.
     Collision bits: 1 ground, 2 player, 4 ball, 8 static (goals, walls). Players never touch the
     ground: they slide on it (two slide joints), so their drive and drag act exactly. -->
<mujoco model="soccer3d pitch">
  <compiler angle="radian" autolimits="true"/>
  <!-- The server step is 0.01 s; MuJoCo takes 5 Euler substeps of 2 ms inside each (soccer.config
       Physics). At dt = 0.01 a contact soft enough to be stable lets a 13 m/s ball pass through a
       post; at 2 ms the contacts are stiff (1-5 cm at 3-13 m/s) and the first-order error of the
       drag is 1.9 mm mean over a 10 s roll (RK4 at 0.01 s: exact flight, but tunnelling). -->
  <option timestep="0.002" integrator="Euler" gravity="0 0 -9.81"/>
  <size memory="8M"/>
  <visual>
    <global offwidth="1280" offheight="720"/>
    <map znear="0.01"/>
  </visual>
  <asset>
    <texture name="grass" type="2d" builtin="checker" rgb1="0.20 0.52 0.20" rgb2="0.18 0.48 0.18"
             width="512" height="512"/>
    <material name="grass" texture="grass" texrepeat="20 20"/>
    <material name="line" rgba="1 1 1 1"/>
    <material name="post" rgba="0.95 0.95 0.95 1"/>
    <material name="net" rgba="0.9 0.9 0.9 0.25"/>
    <material name="wall" rgba="0.5 0.5 0.55 0.08"/>
  </asset>
  <default>
    <default class="line">
      <geom type="box" contype="0" conaffinity="0" group="1" material="line"/>
    </default>
    <default class="post">
      <geom type="box" contype="8" conaffinity="6" condim="1" material="post"/>
    </default>
    <default class="net">
      <geom type="box" contype="8" conaffinity="6" condim="3" priority="2" material="net"/>
    </default>
    <default class="wall">
      <geom type="box" contype="8" conaffinity="6" condim="1" group="2" material="wall"/>
    </default>
    <default class="landmark">
      <site type="sphere" size="0.15" rgba="1 0.8 0 1"/>
    </default>
  </default>
  <worldbody>
    <light name="sun" pos="0 0 60" dir="0 0 -1" directional="true"/>
    <!-- the ground touches only the ball; its contact wins by priority (soccer.config.Contact.ground) -->
    <geom name="ground" type="plane" size="70 50 0.1" material="grass" contype="1" conaffinity="4"
          priority="2" condim="1"/>
    <body name="lines"/>
    <body name="goal_left"/>
    <body name="goal_right"/>
    <body name="landmarks"/>
  </worldbody>
</mujoco>
