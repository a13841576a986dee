<!-- A sphere agent: radius 0.22 m, mass 75 kg, sliding on the ground along x and y.
     Joint damping is the agent's linear drag xi_A, the two motors its drive force (eqs. 4-11).
     soccer/sim/scene.py writes the game's coefficients and the agent's start position over these
     defaults: the body stands there and the slides' ref is that position, so qpos is the global
     position and the model's initial state is the start of the game. -->
<mujoco model="soccer3d player">
  <compiler angle="radian" autolimits="true"/>
  <worldbody>
    <body name="player" pos="0 0 0.22">
      <joint name="x" type="slide" axis="1 0 0" damping="190.65"/>
      <joint name="y" type="slide" axis="0 1 0" damping="190.65"/>
      <geom name="body" type="sphere" size="0.22" mass="75" contype="2" conaffinity="14" condim="1"
            rgba="0.2 0.3 0.9 1"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="drive_x" joint="x" ctrlrange="-308.0904 308.0904"/>
    <motor name="drive_y" joint="y" ctrlrange="-308.0904 308.0904"/>
  </actuator>
</mujoco>
