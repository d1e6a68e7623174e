<!-- Stage of scenes/kitchen.toml (arms, mounts, grasps and the person are in the scene file).
     X-kitchen: a table in front of the two LWR arms, a fridge with three shelves to the front
     right, objects of the grounding paper's Table I (milk, juice, cup) and a tray with two
     handles on the near side (held by the arms) and one on the far side (held by the simulated
     person). The robot's active stereo head is kinematic (comotion.gaze.HeadEye, neck joints at
     (0.1, 0, 1.35) m); the marker "head" only shows where it is. Table I objects are visual only:
     the skills move them kinematically; the milk's pickup and putdown run in the scene
     kitchen-hand, whose stage includes the same furniture (_kitchen_furniture.xml). -->
<mujoco model="kitchen">
  <include file="_world.xml"/>
  <worldbody>
    <geom name="stand" type="box" pos="0.1 0 0.34" size="0.1 0.55 0.34" rgba="0.3 0.3 0.35 1"/>
    <geom name="head" type="sphere" pos="0.1 0 1.35" size="0.09" contype="0" conaffinity="0"
          rgba="0.25 0.25 0.3 1"/>
    <include file="_kitchen_furniture.xml"/>
    <!-- tray: plate 0.30 x 0.80 x 0.012 m; the arms hold the near corners, the person the far
         edge (sites in the tray frame) -->
    <body name="tray" pos="0.85 0 0.80">
      <freejoint name="tray_free"/>
      <geom name="tray_plate" type="box" size="0.15 0.40 0.006" mass="0.8" rgba="0.75 0.6 0.4 1"/>
      <geom name="tray_handle_left" type="box" pos="-0.15 0.4 0.012" size="0.02 0.02 0.006"
            mass="0.05" rgba="0.4 0.3 0.2 1"/>
      <geom name="tray_handle_right" type="box" pos="-0.15 -0.4 0.012" size="0.02 0.02 0.006"
            mass="0.05" rgba="0.4 0.3 0.2 1"/>
      <site name="tray_left" pos="-0.15 0.4 0.0" size="0.01"/>
      <site name="tray_right" pos="-0.15 -0.4 0.0" size="0.01"/>
      <site name="tray_person" pos="0.15 0 0.0" size="0.01"/>
    </body>
  </worldbody>
  <contact>
    <exclude body1="tray" body2="left/tool"/>
    <exclude body1="tray" body2="right/tool"/>
    <exclude body1="tray" body2="left/link7"/>
    <exclude body1="tray" body2="right/link7"/>
  </contact>
</mujoco>
