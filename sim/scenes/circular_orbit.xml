<!-- Bodies of the circular-orbit scene: a vase on the table, to be inspected from a circle
     around it. The runner wraps them with the robot. -->
<body name="table" pos="0 0 0">
  <!-- Drawn as a 2 cm board; collides as the plane of its top, which costs a fraction of
       a box in every contact with it (nothing in reach gets past its edge). -->
  <geom type="box" size="0.8 0.8 0.01" pos="0.4 0 -0.01" rgba="0.55 0.4 0.3 1" contype="0" conaffinity="0"/>
  <geom type="plane" size="0.8 0.8 0.01" pos="0.4 0 0" friction="1 0.005 0.0001" group="3"/>
</body>
<body name="vase" pos="0.43 0 0">
  <freejoint name="vase_free"/>
  <geom type="cylinder" size="0.045 0.09" pos="0 0 0.09" mass="0.4" rgba="0.75 0.3 0.55 1"/>
  <geom type="sphere" size="0.035" pos="0 0 0.19" mass="0.05" rgba="0.75 0.3 0.55 1"/>
</body>
