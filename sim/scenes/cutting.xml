<!-- Bodies of the cutting scene: a knife resting upright on its handle and edge, and a
     cutting board, whose origin is the centre of its top surface. The runner wraps them with
     the robot. -->
<body name="table" pos="0 0 0">
  <!-- Drawn as a 2 cm board; collides as the plane of its top, which costs a fraction of
       a box in every contact with it (nothing in reach gets past its edge). -->
  <geom type="box" size="0.8 0.8 0.01" pos="0.4 0 -0.01" rgba="0.55 0.4 0.3 1" contype="0" conaffinity="0"/>
  <geom type="plane" size="0.8 0.8 0.01" pos="0.4 0 0" friction="1 0.005 0.0001" group="3"/>
</body>
<body name="knife" pos="0.45 -0.18 0.015">
  <freejoint name="knife_free"/>
  <geom type="box" size="0.05 0.012 0.015" mass="0.08" rgba="0.15 0.15 0.15 1" friction="2.0 0.1 0.001" condim="4" solref="0.004 1" solimp="0.95 0.99 0.001"/>
  <geom type="box" size="0.075 0.001 0.0125" pos="0.125 0 -0.0025" mass="0.04" rgba="0.8 0.8 0.85 1" friction="0.1 0.005 0.0001"/>
</body>
<body name="board" pos="0.62 0.1 0.02">
  <geom type="box" size="0.16 0.1 0.01" pos="0 0 -0.01" rgba="0.8 0.65 0.4 1" friction="0.1 0.005 0.0001"/>
</body>
