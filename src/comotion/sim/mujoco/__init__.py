"""MuJoCo physics: arms from MJCF or URDF files in scenes described by TOML files.

A scene file (see :func:`load_scene`) names each arm's model, base pose, end effector and
wrist F/T sensor, and the table, objects, obstacles, grasps and simulated person around them;
:func:`build_model` composes it with ``mujoco.MjSpec``. The built-in scenes (:func:`list_scenes`)
are scene files in ``scenes/`` whose arms are the LWR4-class model in ``assets/`` (written for
comotion from published LWR4 kinematics and masses). :class:`MujocoPlant` runs a scene as a
:class:`comotion.sim.Plant` with 2 kHz physics under 200 Hz task-space commands.
"""

from ._compose import ASSETS, build_model, describe_scene
from ._control import ImpedanceGains, cartesian_impedance, stabilising_armature
from ._ik import IKSolution, ik_solution, solve_ik
from ._inspect import check_scene
from ._person import PersonImpedance
from ._plant import MujocoPlant
from ._scene import ArmConfig, Grasp, Scene, SceneObject
from ._scene_file import SCENES, list_scenes, load_scene

__all__ = [
    "ASSETS",
    "SCENES",
    "ArmConfig",
    "Grasp",
    "IKSolution",
    "ImpedanceGains",
    "MujocoPlant",
    "PersonImpedance",
    "Scene",
    "SceneObject",
    "build_model",
    "cartesian_impedance",
    "check_scene",
    "describe_scene",
    "ik_solution",
    "list_scenes",
    "load_scene",
    "solve_ik",
    "stabilising_armature",
]
