<!-- Bodies of the stacking scene; the runner wraps them with the robot its description names. -->
<body name="table" pos="0 0 0">
  <!-- Drawn as a 2 cm board; collides as the plane of its top, which costs a fraction of
       a box in every contact with it (nothing in reach gets past its edge). -->
  <geom type="box" size="0.8 0.8 0.01" pos="0.4 0 -0.01" rgba="0.55 0.4 0.3 1" contype="0" conaffinity="0"/>
  <geom type="plane" size="0.8 0.8 0.01" pos="0.4 0 0" friction="1 0.005 0.0001" group="3"/>
</body>
<body name="red_block" pos="0.5 0 0.025">
  <freejoint name="red_block_free"/>
  <geom type="box" size="0.025 0.025 0.025" mass="0.1" rgba="0.85 0.1 0.1 1" friction="1.2 0.005 0.0001"/>
</body>
<body name="yellow_block" pos="0.5 0.15 0.025">
  <freejoint name="yellow_block_free"/>
  <geom type="box" size="0.025 0.025 0.025" mass="0.1" rgba="0.95 0.85 0.1 1" friction="1.2 0.005 0.0001"/>
</body>
