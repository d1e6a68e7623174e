"""Shared pieces of the scene tests: a one-joint URDF arm whose mesh is given."""

from __future__ import annotations

#: A one-link URDF arm with a revolute joint j1 (10 N m); ``{mesh}`` is its collision mesh.
TINY_URDF = """<robot name="tiny">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0"
      iyz="0"/></inertial>
    <collision><geometry><mesh filename="{mesh}"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>
"""
