<mujoco model="with_asset">
  <!-- a comment that holds <worldbody> -->
  <option timestep="0.001"/>
  <asset>
    <material name="grey" rgba="0.5 0.5 0.5 1"/>
  </asset>
  <worldbody>
    <light pos="0 0 3"/>
    <body name="trunk" pos="0 0 0.6">
      <joint name="slide" type="slide" axis="0 0 1"/>
      <geom name="LF_foot" type="sphere" size="0.02" material="grey"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="m" joint="slide"/>
  </actuator>
</mujoco>
