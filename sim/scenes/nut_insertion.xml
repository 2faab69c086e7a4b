<!-- Bodies of the nut-insertion scene: a square nut with a square (keyed) bore lying on the
     table, and a square peg standing on a low base, turned 10° about the vertical so the key
     must be aligned. The bore leaves 2 mm of play on each side of the peg, and turns up to 17°
     on it before a corner of the 16 mm peg meets a wall of the 20 mm bore (asin(10 / (8√2)) − 45°).
     The runner wraps
     them with the robot. -->
<body name="table" pos="0 0 0">
  <!-- Drawn as a 2 cm board; collides as the plane of its top, which costs a fraction of
       a box in every contact with it (nothing in reach gets past its edge). -->
  <geom type="box" size="0.8 0.8 0.01" pos="0.4 0 -0.01" rgba="0.55 0.4 0.3 1" contype="0" conaffinity="0"/>
  <geom type="plane" size="0.8 0.8 0.01" pos="0.4 0 0" friction="1 0.005 0.0001" group="3"/>
</body>
<body name="nut" pos="0.45 -0.12 0.008">
  <freejoint name="nut_free"/>
  <geom type="box" size="0.005 0.02 0.008" pos="0.015 0 0" mass="0.0125" rgba="0.75 0.72 0.3 1" friction="2.0 0.1 0.001" condim="4" solref="0.004 1" solimp="0.95 0.99 0.001"/>
  <geom type="box" size="0.005 0.02 0.008" pos="-0.015 0 0" mass="0.0125" rgba="0.75 0.72 0.3 1" friction="2.0 0.1 0.001" condim="4" solref="0.004 1" solimp="0.95 0.99 0.001"/>
  <geom type="box" size="0.01 0.005 0.008" pos="0 0.015 0" mass="0.0125" rgba="0.75 0.72 0.3 1" friction="2.0 0.1 0.001" condim="4" solref="0.004 1" solimp="0.95 0.99 0.001"/>
  <geom type="box" size="0.01 0.005 0.008" pos="0 -0.015 0" mass="0.0125" rgba="0.75 0.72 0.3 1" friction="2.0 0.1 0.001" condim="4" solref="0.004 1" solimp="0.95 0.99 0.001"/>
</body>
<body name="peg_base" pos="0.5 0.12 0.01" quat="0.9961947 0 0 0.0871557">
  <geom type="box" size="0.05 0.05 0.005" pos="0 0 -0.005" rgba="0.35 0.35 0.4 1" friction="0.6 0.005 0.0001"/>
  <geom type="box" size="0.008 0.008 0.015" pos="0 0 0.015" rgba="0.6 0.6 0.65 1" friction="0.3 0.005 0.0001"/>
</body>
