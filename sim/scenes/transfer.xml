<!-- Bodies of the transfer scene: a cup to carry from its start to the mat, past an upright
     pole set a little off the straight path. The runner wraps them with the robot. -->
<body name="table" pos="0 0 0">
  <!-- Drawn as a 2 cm board; collides as the plane of its top, which costs a fraction of
       a box in every contact with it (nothing in reach gets past its edge). -->
  <geom type="box" size="0.8 0.8 0.01" pos="0.4 0 -0.01" rgba="0.55 0.4 0.3 1" contype="0" conaffinity="0"/>
  <geom type="plane" size="0.8 0.8 0.01" pos="0.4 0 0" friction="1 0.005 0.0001" group="3"/>
</body>
<body name="cup" pos="0.45 -0.18 0.035">
  <freejoint name="cup_free"/>
  <geom type="box" size="0.026 0.026 0.035" mass="0.08" rgba="0.2 0.45 0.85 1" friction="2.0 0.1 0.001" condim="4" solref="0.004 1" solimp="0.95 0.99 0.001"/>
</body>
<body name="mat" pos="0.45 0.18 0.004">
  <geom type="box" size="0.07 0.07 0.002" pos="0 0 -0.002" rgba="0.25 0.6 0.3 1" friction="1 0.005 0.0001"/>
</body>
<body name="pole" pos="0.49 0.0 0">
  <geom type="cylinder" size="0.015 0.125" pos="0 0 0.125" rgba="0.6 0.6 0.65 1"/>
</body>
