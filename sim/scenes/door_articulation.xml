<!-- Bodies of the door scene: a cabinet whose door turns about a vertical hinge and opens
     toward the robot. The cabinet frame's origin is on the hinge axis at handle height. The
     runner wraps them with the robot.
     The vertical bar handle stands 12 cm off the door's front. The hand rolls freely about the
     bar and keeps roughly its own orientation while the door turns 75° under it; its collision
     box reaches 10 cm to each side of the bar and starts 2.3 cm behind it, so with the earlier
     9 cm standoff it touched the panel at about 66° of roll (seeds 10 and 15 stalled there, and
     one in 60 lost its grasp to the push). From 10.2 cm it clears the panel at any roll.
     The bar's contact uses its own friction (priority over the finger pads): torsional 0.02 m,
     μ·a/2 for a line contact 2a = 5 cm long (the pads' height) with μ = 1.5. The pads' 0.05
     suits the flat faces of blocks; on the bar it locked the tilt the pull gives the grip, and
     the last millimetres of the swing crept while it drained (4 stalls in 200 seeds). -->
<body name="table" pos="0 0 0">
  <!-- Drawn as a 2 cm board; collides as the plane of its top, which costs a fraction of
       a box in every contact with it (nothing in reach gets past its edge). -->
  <geom type="box" size="0.8 0.8 0.01" pos="0.4 0 -0.01" rgba="0.55 0.4 0.3 1" contype="0" conaffinity="0"/>
  <geom type="plane" size="0.8 0.8 0.01" pos="0.4 0 0" friction="1 0.005 0.0001" group="3"/>
</body>
<body name="cabinet" pos="0.38 -0.5 0.35">
  <geom type="box" size="0.145 0.12 0.01" pos="0.145 -0.13 -0.34" rgba="0.45 0.35 0.3 1"/>
  <geom type="box" size="0.145 0.12 0.01" pos="0.145 -0.13 0.11" rgba="0.45 0.35 0.3 1"/>
  <geom type="box" size="0.145 0.01 0.225" pos="0.145 -0.25 -0.115" rgba="0.45 0.35 0.3 1"/>
  <geom type="box" size="0.01 0.12 0.225" pos="-0.01 -0.13 -0.115" rgba="0.45 0.35 0.3 1"/>
  <geom type="box" size="0.01 0.12 0.225" pos="0.3 -0.13 -0.115" rgba="0.45 0.35 0.3 1"/>
  <body name="cabinet_door">
    <joint name="door_hinge" type="hinge" axis="0 0 1" range="0 1.8" damping="0.3" armature="0.01"/>
    <geom type="box" size="0.145 0.008 0.225" pos="0.145 0 -0.115" mass="0.8" rgba="0.7 0.6 0.45 1"/>
    <geom type="box" size="0.006 0.06 0.006" pos="0.25 0.06 0.06" mass="0.02" rgba="0.3 0.3 0.3 1"/>
    <geom type="box" size="0.006 0.06 0.006" pos="0.25 0.06 -0.06" mass="0.02" rgba="0.3 0.3 0.3 1"/>
    <geom type="capsule" fromto="0.25 0.12 -0.066 0.25 0.12 0.066" size="0.008" mass="0.03" rgba="0.3 0.3 0.3 1" friction="1.5 0.02 0.001" condim="4" priority="1"/>
  </body>
</body>
<body name="camera_target" pos="0.4 -0.3 0.25"/>
<camera name="overview" pos="1.3 0.55 0.85" mode="targetbody" target="camera_target"/>
