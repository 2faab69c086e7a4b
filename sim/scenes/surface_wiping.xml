<!-- Bodies of the wiping scene: a sponge on the table, and a marked stroke across the region
     to wipe (drawn as a thin strip). The runner wraps them with the robot. -->
<body name="table" pos="0 0 0">
  <!-- Drawn as a 2 cm board; collides as the plane of its top, which costs a fraction of
       a box in every contact with it (nothing in reach gets past its edge). -->
  <geom type="box" size="0.8 0.8 0.01" pos="0.4 0 -0.01" rgba="0.55 0.4 0.3 1" contype="0" conaffinity="0"/>
  <geom type="plane" size="0.8 0.8 0.01" pos="0.4 0 0" friction="0.3 0.005 0.0001" priority="1" group="3"/>
  <geom type="box" size="0.035 0.16 0.0005" pos="0.5 0 0.0005" rgba="0.35 0.55 0.75 1" contype="0" conaffinity="0"/>
</body>
<body name="sponge" pos="0.38 -0.12 0.02">
  <freejoint name="sponge_free"/>
  <geom type="box" size="0.03 0.025 0.02" mass="0.05" rgba="0.95 0.8 0.2 1" friction="2.0 0.1 0.001" condim="4" solref="0.004 1" solimp="0.95 0.99 0.001"/>
</body>
