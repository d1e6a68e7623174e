<!-- Stage of scenes/kitchen-hand.toml: the robot's right arm on its stand and the kitchen's
     furniture (_kitchen_furniture.xml, the same table and fridge as kitchen.xml) in the mocap
     body "kitchen", which the milk's skills move to model the robot's platform driving (the
     furniture moved by -d is the robot moved by +d), and the milk, a free 0.5 kg carton
     (7 x 7 x 10 cm) with its grasp site at its centre. Collision classes: the furniture, the
     floor and the stand collide with the milk only (contype 2), not with the arm's links
     (contype 1): the arm reaches into the fridge without its own contacts being modelled; the
     milk (contype 3) collides with both. -->
<mujoco model="kitchen-hand">
  <include file="_world.xml"/>
  <default>
    <geom contype="2" conaffinity="2"/>
  </default>
  <worldbody>
    <geom name="stand" type="box" pos="0.1 -0.4 0.34" size="0.1 0.15 0.34" rgba="0.3 0.3 0.35 1"/>
    <body name="kitchen" mocap="true">
      <include file="_kitchen_furniture.xml"/>
    </body>
    <!-- out of the way until a skill places it -->
    <body name="milk" pos="-0.6 -1.2 0.05">
      <freejoint name="milk_free"/>
      <geom name="milk_geom" type="box" size="0.035 0.035 0.05" mass="0.5" contype="3"
            conaffinity="3" rgba="0.95 0.95 0.97 1"/>
      <site name="milk_grasp" size="0.01"/>
    </body>
  </worldbody>
</mujoco>
