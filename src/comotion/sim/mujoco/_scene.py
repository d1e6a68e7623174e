"""The parsed form of a scene file: frozen dataclasses of its arms, bodies and grasps."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._control import ImpedanceGains
from ._person import PersonImpedance

__all__ = ["GRASP_TOLERANCE_M", "ArmConfig", "Grasp", "Scene", "SceneObject"]


@dataclass(frozen=True)
class ArmConfig:
    """One arm of a scene, as parsed.

    Attributes
    ----------
    name : str
        Arm name; its elements are prefixed ``<name>/`` in the composed model.
    model : str
        Absolute path of the arm's MJCF or URDF file.
    position : tuple of float
        Base position, m (world frame).
    quaternion : tuple of float
        Base orientation (w, x, y, z).
    end_effector : str
        Site, or link (body) whose origin is the tool tip, in the arm model.
    ft_sensor : str or None
        Site of the wrist force/torque sensor; None puts one at the end effector's link origin.
    home : tuple of float
        Default tool position, m (world frame).
    ik_seed : tuple of float or None
        Joint angles, rad, that inverse kinematics starts from first (None: no seed, the
        multi-start of :func:`solve_ik` places the arm).
    gains : ImpedanceGains
        Gains of the arm's Cartesian impedance controller.
    tool_rotation : tuple or None
        Rotation matrix (rows) of this arm's tool frame in the world, held by its controller
        (None: the scene's ``tool_rotation``).
    """

    name: str
    model: str
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]
    end_effector: str
    ft_sensor: str | None
    home: tuple[float, float, float]
    ik_seed: tuple[float, ...] | None = None
    gains: ImpedanceGains = field(default_factory=ImpedanceGains)
    tool_rotation: tuple[tuple[float, float, float], ...] | None = None

    @property
    def prefix(self) -> str:
        """Prefix of the arm's elements in the composed model."""
        return f"{self.name}/"


@dataclass(frozen=True)
class SceneObject:
    """A primitive body of a scene (an object, the table or an obstacle).

    Attributes
    ----------
    name : str
        Body name (its geom is ``<name>_geom``).
    shape : str
        ``"box"``, ``"sphere"``, ``"capsule"`` or ``"cylinder"``.
    size : tuple of float
        MuJoCo geom size (half extents / radius, half length), m.
    position : tuple of float
        Position, m (world frame).
    quaternion : tuple of float
        Orientation (w, x, y, z).
    mass : float or None
        Mass, kg (None: from the default density).
    free : bool
        Whether the body moves freely (else it is fixed in the world).
    collide : bool
        Whether the geom collides.
    friction : tuple of float or None
        Sliding, torsional and rolling friction (None: MuJoCo's default).
    sites : tuple of (str, tuple)
        Named points in the body frame, m.
    """

    name: str
    shape: str
    size: tuple[float, ...]
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    mass: float | None = None
    free: bool = False
    collide: bool = True
    friction: tuple[float, float, float] | None = None
    sites: tuple[tuple[str, tuple[float, float, float]], ...] = ()


GRASP_TOLERANCE_M = 0.02
"""Default largest distance, m, of the tool tip from the grasp site at which a grasp closes."""


@dataclass(frozen=True)
class Grasp:
    """A weld of arm ``arm``'s tool to ``object``, with the tool tip at the object's ``site``.

    Attributes
    ----------
    arm, object, site : str
        The holding arm, the held free body and the site on it the tool tip holds.
    name : str
        Name of the grasp and of its weld constraint ("": ``<arm>_grip``).
    closed : bool
        Whether the grasp holds from every reset on (seated in the tool); an open grasp is
        closed at run time by :meth:`MujocoPlant.grasp`.
    tolerance : float
        Largest distance, m, of the tool tip from ``site`` at which :meth:`MujocoPlant.grasp`
        closes the grasp.
    """

    arm: str
    object: str
    site: str
    name: str = ""
    closed: bool = True
    tolerance: float = GRASP_TOLERANCE_M

    @property
    def weld(self) -> str:
        """Name of the grasp and of its weld constraint in the composed model."""
        return self.name or f"{self.arm}_grip"


@dataclass(frozen=True)
class Scene:
    """What a scene file holds, validated.

    Attributes
    ----------
    name : str
        Scene name (the built-in name, or the file's stem).
    file : str
        Absolute path of the scene file.
    arms : tuple of ArmConfig
        The arms, in the order of their agents.
    tool_rotation : tuple
        Rotation matrix (rows) of the tool frame in the world that the controllers hold, for
        every arm that does not give its own (:meth:`rotations`).
    workspace_low, workspace_high : tuple of float
        Corners of the box, m, that commanded tool positions must stay in.
    stage : str or None
        Absolute path of the MJCF stage, or None for the default floor.
    timestep : float or None
        Physics step, s (None: the stage's).
    package_paths : tuple of str
        Folders that ``package://`` URIs are resolved against.
    table : SceneObject or None
        The table.
    objects, obstacles : tuple of SceneObject
        Bodies of the scene; obstacles are markers that do not collide.
    grasps : tuple of Grasp
        Tool-to-object welds; the closed ones are re-seated on every reset, the open ones
        close and open at run time.
    person : tuple of (str, value) or None
        Keyword arguments of the :class:`PersonImpedance` acting on the scene (arrays as
        nested tuples); see :meth:`make_person`.
    description : str
        One line on what the scene is for.
    """

    name: str
    file: str
    arms: tuple[ArmConfig, ...]
    tool_rotation: tuple[tuple[float, float, float], ...]
    workspace_low: tuple[float, float, float]
    workspace_high: tuple[float, float, float]
    stage: str | None = None
    timestep: float | None = None
    package_paths: tuple[str, ...] = ()
    table: SceneObject | None = None
    objects: tuple[SceneObject, ...] = ()
    obstacles: tuple[SceneObject, ...] = ()
    grasps: tuple[Grasp, ...] = ()
    person: tuple[tuple[str, Any], ...] | None = None
    description: str = ""

    @property
    def n_arms(self) -> int:
        return len(self.arms)

    @property
    def home(self) -> tuple[tuple[float, float, float], ...]:
        """Default tool position of each arm, m."""
        return tuple(arm.home for arm in self.arms)

    @property
    def grips(self) -> tuple[str, ...]:
        """Names of the grasp welds (the grasps' names)."""
        return tuple(grasp.weld for grasp in self.grasps)

    @property
    def closed_grasps(self) -> tuple[Grasp, ...]:
        """The grasps that hold from every reset on."""
        return tuple(grasp for grasp in self.grasps if grasp.closed)

    def rotation(self) -> NDArray[np.float64]:
        """The scene-wide tool orientation as a 3x3 rotation matrix (the arms' default)."""
        return np.array(self.tool_rotation, dtype=np.float64)

    def rotations(self) -> NDArray[np.float64]:
        """The tool orientation each arm holds (n_arms, 3, 3): its own, else the scene's."""
        return np.array([self.tool_rotation if arm.tool_rotation is None else arm.tool_rotation
                         for arm in self.arms], dtype=np.float64)

    def make_person(self) -> PersonImpedance | None:
        """The scene's simulated person, or None."""
        if self.person is None:
            return None
        return PersonImpedance(**{k: (np.array(v, dtype=np.float64) if isinstance(v, tuple)
                                      else v) for k, v in self.person})
