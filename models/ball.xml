<!-- The ball: radius 0.111 m, mass drawn per game in [0.41, 0.45] kg.
     Its contacts are frictionless (priority 1, condim 1) so it slides instead of rolling: a rolling
     sphere would act as mass 1.4 m and break the fitted model (shared PHYSICS.md). Its linear drag
     xi_B goes on the free joint's three translational dofs only; soccer/scene.py sets it after
     compiling, with the bounce solref. -->
<mujoco model="soccer3d ball">
  <compiler angle="radian" autolimits="true"/>
  <worldbody>
    <body name="ball" pos="0 0 0.111">
      <freejoint name="free"/>
      <geom name="ball" type="sphere" size="0.111" mass="0.43" contype="4" conaffinity="11"
            condim="1" priority="1" solref="-100000 -44.81" rgba="1 1 1 1"/>
    </body>
  </worldbody>
</mujoco>
