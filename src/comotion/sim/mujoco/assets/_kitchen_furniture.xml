<!-- The kitchen's furniture, included by the stages kitchen.xml (in its world body) and
     kitchen-hand.xml (in its movable "kitchen" body): the table and the fridge, in the kitchen
     frame. -->
<mujoco>
  <!-- table top at 0.70 m, x 0.55-1.25 m, y -0.6-0.6 m -->
  <geom name="table_top" type="box" pos="0.9 0 0.35" size="0.35 0.6 0.35"
        rgba="0.55 0.4 0.25 1"/>
  <!-- fridge: x 1.30-1.80 m, y -1.15-(-0.65) m; shelves at 0.48, 0.83, 1.18 m -->
  <body name="fridge" pos="1.55 -0.9 0.0">
    <geom name="fridge_back" type="box" pos="0.24 0 0.75" size="0.01 0.25 0.75" rgba="0.9 0.9 0.92 1"/>
    <geom name="fridge_left" type="box" pos="0 0.24 0.75" size="0.25 0.01 0.75" rgba="0.9 0.9 0.92 1"/>
    <geom name="fridge_right" type="box" pos="0 -0.24 0.75" size="0.25 0.01 0.75" rgba="0.9 0.9 0.92 1"/>
    <geom name="fridge_top" type="box" pos="0 0 1.49" size="0.25 0.25 0.01" rgba="0.9 0.9 0.92 1"/>
    <geom name="shelf_low" type="box" pos="0 0 0.47" size="0.24 0.24 0.01" rgba="0.8 0.85 0.9 1"/>
    <geom name="shelf_mid" type="box" pos="0 0 0.82" size="0.24 0.24 0.01" rgba="0.8 0.85 0.9 1"/>
    <geom name="shelf_high" type="box" pos="0 0 1.17" size="0.24 0.24 0.01" rgba="0.8 0.85 0.9 1"/>
  </body>
</mujoco>
