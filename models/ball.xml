<!-- The ball: radius 0.111 m, mass drawn per game in [0.41, 0.45] kg.
     Its contacts are frictionless (priority 1, condim 1) so it slides instead of rolling: a rolling
     sphere would act as mass 1.4 m and break the fitted model (docs/physics.md). It moves on three
     slide joints along the global axes, whose damping is the linear drag xi_B, and turns on a ball
     joint without damping (a free joint's damping would also stop its spin). The slides' ref is the
     body's position, so qpos is the global position. soccer/sim/scene.py writes the game's values. -->
<mujoco model="soccer3d ball">
  <compiler angle="radian" autolimits="true"/>
  <worldbody>
    <body name="ball" pos="0 0 0.111">
      <joint name="x" type="slide" axis="1 0 0" damping="0.214785"/>
      <joint name="y" type="slide" axis="0 1 0" damping="0.214785"/>
      <joint name="z" type="slide" axis="0 0 1" damping="0.214785" ref="0.111"/>
      <joint name="spin" type="ball"/>
      <geom name="ball" type="sphere" size="0.111" mass="0.43" contype="4" conaffinity="11"
            condim="1" priority="1" solref="-100000 -44.81" rgba="1 1 1 1"/>
    </body>
  </worldbody>
</mujoco>
