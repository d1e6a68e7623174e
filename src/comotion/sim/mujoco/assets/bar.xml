<!-- Stage of scenes/bar.toml (arms, mounts and grasps are in the scene file): the bar insertion
     task (comotion.tasks.bar, X-bar). A 1.0 m bar of 30 mm square section rests on two stands in
     front of the arms; a post between the stands and the fixture stands in the way (the bar,
     which spans both arms, must be lifted over it); the fixture is a square socket along -y whose
     hole (35 mm wide: 2.5 mm clearance on each side of the bar) takes the bar's right end, with a
     45 degree chamfer of 10 mm at its mouth. The fixture body's origin is the centre of the mouth
     (the task moves it per episode). The bar's sites bar_left / bar_right are the grasp points,
     bar_tip its inserted end. -->
<mujoco model="bar">
  <include file="_world.xml"/>
  <default>
    <default class="fixture">
      <geom type="box" friction="0.3 0.005 0.0001" rgba="0.35 0.45 0.6 1"/>
    </default>
  </default>
  <worldbody>
    <geom name="stand" type="box" pos="0.1 0 0.34" size="0.1 0.55 0.34" rgba="0.3 0.3 0.35 1"/>
    <!-- stands: tops at z = 0.83 m, the bar's centre resting at 0.845 m -->
    <geom name="stand_left" type="box" pos="0.70 0.15 0.415" size="0.03 0.03 0.415"
          friction="0.5 0.005 0.0001" rgba="0.45 0.4 0.35 1"/>
    <geom name="stand_right" type="box" pos="0.70 -0.15 0.415" size="0.03 0.03 0.415"
          friction="0.5 0.005 0.0001" rgba="0.45 0.4 0.35 1"/>
    <!-- the obstacle: a post with its top at z = 0.90 m between the stands and the fixture -->
    <geom name="post" type="box" pos="0.82 0 0.45" size="0.025 0.05 0.45" rgba="0.7 0.3 0.2 1"/>
    <!-- the fixture on its pedestal: mouth centre at the body origin, hole along -y -->
    <body name="fixture" pos="0.94 -0.515 0.9">
      <geom name="fixture_top" class="fixture" pos="0 -0.045 0.0425" size="0.0675 0.045 0.025"/>
      <geom name="fixture_bottom" class="fixture" pos="0 -0.045 -0.0425" size="0.0675 0.045 0.025"/>
      <geom name="fixture_front" class="fixture" pos="0.0425 -0.045 0" size="0.025 0.045 0.0175"/>
      <geom name="fixture_back" class="fixture" pos="-0.0425 -0.045 0" size="0.025 0.045 0.0175"/>
      <geom name="fixture_stop" class="fixture" pos="0 -0.096 0" size="0.0675 0.006 0.0675"/>
      <geom name="chamfer_top" class="fixture" pos="0 0.0035 0.0225" euler="45 0 0"
            size="0.0275 0.0071 0.0015"/>
      <geom name="chamfer_bottom" class="fixture" pos="0 0.0035 -0.0225" euler="-45 0 0"
            size="0.0275 0.0071 0.0015"/>
      <geom name="chamfer_front" class="fixture" pos="0.0225 0.0035 0" euler="0 0 -45"
            size="0.0015 0.0071 0.0275"/>
      <geom name="chamfer_back" class="fixture" pos="-0.0225 0.0035 0" euler="0 0 45"
            size="0.0015 0.0071 0.0275"/>
      <geom name="fixture_pedestal" class="fixture" pos="0 -0.05 -0.4775" size="0.04 0.04 0.41"/>
      <!-- the cradle: a fork of the fixture under the bar's other end, 6 mm below the inserted
           bar, on which the released bar comes to rest -->
      <geom name="cradle" class="fixture" pos="0 0.915 -0.026" size="0.02 0.02 0.005"/>
      <geom name="cradle_post" class="fixture" pos="0 0.915 -0.456" size="0.012 0.012 0.425"/>
      <site name="fixture_mouth" pos="0 0 0" size="0.005"/>
    </body>
    <body name="bar" pos="0.70 0 0.845">
      <freejoint name="bar_free"/>
      <geom name="bar_geom" type="box" size="0.015 0.5 0.015" mass="1.0"
            friction="0.3 0.005 0.0001" rgba="0.8 0.75 0.2 1"/>
      <site name="bar_left" pos="0 0.3 0"/>
      <site name="bar_right" pos="0 -0.3 0"/>
      <site name="bar_tip" pos="0 -0.5 0" size="0.006"/>
    </body>
  </worldbody>
</mujoco>
