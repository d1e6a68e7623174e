"""Scenes as TOML files: arms (MJCF or URDF), their base poses, a table, objects, obstacles, grasps.

A scene file is read with :mod:`tomllib` into a frozen :class:`Scene`; :func:`build_model`
composes it with :class:`mujoco.MjSpec` (each arm model attached into one spec with the prefix
``<arm name>/``; MuJoCo compiles URDF natively) into one ``MjModel``. The four built-in scenes are
scene files in ``scenes/``. The format, with units (every angle in radians, every length in m)::

    description = "one line"               # optional
    stage = "stage.xml"                    # optional MJCF world (floor, stand, fixtures); the
                                           #   default is a floor under 2 kHz physics
    timestep = 0.0005                      # optional physics step, s
    package_paths = ["ros_ws/src"]         # optional folders for package:// URIs
    tool_rotation = [[1, 0, 0], [0, -1, 0], [0, 0, -1]]  # tool orientation held (rows), the
                                       #   default of every arm

    [workspace]                            # box that commanded tool positions stay in, m
    low = [0.4, -0.3, 0.55]
    high = [0.8, 0.3, 1.2]

    [[arms]]
    name = "left"                          # prefix of the arm's elements: "left/"
    model = "panda.urdf"                   # MJCF or URDF, relative to the scene file
    position = [0.0, 0.4, 0.7]             # base position, m (world frame)
    quaternion = [1, 0, 0, 0]              # base orientation, w x y z; or rpy = [r, p, y],
                                           #   rad, about the fixed x, y, z axes as in URDF
    end_effector = "panda_grasptarget"     # a site, or a link (body) whose origin is the tip
    ft_sensor = "ft"                       # optional site of a wrist F/T sensor; default: a
                                           #   sensor at the origin of the end effector's link
    home = [0.5, 0.4, 1.0]                 # default tool position, m
    ik_seed = [0, 0.5, 0, -1.5, 0, 1.8, 0] # optional joint angles IK starts from first, rad
    tool_rotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]  # optional: this arm's own (rows)
    gains = { stiffness = 1500.0 }         # optional ImpedanceGains fields

    [table]                                # optional: a box on the floor
    position = [0.6, 0.0, 0.35]            # centre, m
    size = [0.3, 0.4, 0.35]                # half extents, m

    [[objects]]                            # bodies: shape box, sphere, capsule or cylinder
    name = "stick"                         #   with MuJoCo's size convention (half sizes, m)
    shape = "capsule"
    size = [0.015, 0.42]
    position = [0.6, 0.0, 1.0]
    quaternion = [0.7071068, 0.7071068, 0, 0]  # optional, or rpy
    mass = 0.4                             # kg
    free = true                            # a free body (false: fixed in the world)
    collide = false                        # optional, default true
    sites = { stick_left = [0, 0, 0.4] }   # optional named points, m (object frame)

    [[obstacles]]                          # markers the avoidance term sees, no collision
    name = "ball"
    shape = "sphere"
    size = [0.04]
    position = [0.7, 0.45, 1.0]

    [[grasps]]                             # a weld of an arm's tool to an object site
    arm = "left"
    object = "stick"
    site = "stick_left"
    name = "left_grip"                     # optional, default "<arm>_grip"
    closed = true                          # optional: false starts open (MujocoPlant.grasp)
    tolerance = 0.02                       # optional: tool tip to site at grasp, m

    [person]                               # optional simulated person (PersonImpedance)
    site = "lid_person"
    times = [0.0, 2.0]
    path = [[1.1, 0.0, 1.0], [1.0, 0.0, 0.9]]

Joint limits and motor torque limits come from the arm model: a joint motor's ``ctrlrange``
where the model has one, else the joint's ``actuatorfrcrange`` (a URDF's ``effort``), for which a
motor is added. The arm's joints are the hinges from its base to the end effector.

Every number is range-checked against a physical bound (:data:`BOUNDS`: positions within 100 m
of the origin, a physics step of 10 us to 50 ms, ...), every file is checked before it is read
(a regular file within its size limit, see :mod:`._files`), and any problem is one
:class:`FileFormatError` or :class:`InvalidInputError` line naming the file and the key.
"""

from __future__ import annotations

import math
import numbers
import tomllib
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from ..._errors import FileFormatError, InvalidInputError, UnknownNameError
from ...validation import check_array, check_int
from ._compose import SHAPE_SIZES, compose
from ._control import ImpedanceGains
from ._files import MAX_MODEL_BYTES, MAX_SCENE_BYTES, checked_file, read_text, resolved
from ._person import PersonImpedance
from ._scene import GRASP_TOLERANCE_M, ArmConfig, Grasp, Scene, SceneObject

__all__ = ["BOUNDS", "SCENES", "list_scenes", "load_scene"]

SCENES = Path(__file__).resolve().parent / "scenes"
_PERSON_KEYS = ("site", "times", "path", "stiffness", "damping", "variability", "timing_jitter")
_TWO_PI = 2.0 * math.pi
#: The range of every number of a scene file: (low, high, unit, low exclusive), by kind.
BOUNDS: dict[str, tuple[float, float, str, bool]] = {
    "position": (-100.0, 100.0, "m", False),  # a room or a hall, not a city
    "timestep": (1e-5, 0.05, "s", False),  # 100 kHz to 20 Hz physics
    "size": (0.0, 10.0, "m", True),  # half extents of a body
    "mass": (0.0, 1000.0, "kg", True),
    "friction": (0.0, 10.0, "", False),  # MuJoCo's sliding, torsional, rolling coefficients
    "angle": (-_TWO_PI, _TWO_PI, "rad", False),  # rpy angles and IK seeds
    "quaternion": (-1.01, 1.01, "", False),  # components of a unit quaternion
    "stiffness": (0.0, 1e5, "N/m", True),  # the LWR allows 5000 N/m
    "damping": (0.0, 1e4, "N s/m", True),
    "rot_stiffness": (0.0, 1e4, "N m/rad", True),  # the LWR allows 300 N m/rad
    "rot_damping": (0.0, 1e3, "N m s/rad", True),
    "null_stiffness": (0.0, 1e3, "N m/rad", True),
    "null_damping": (0.0, 1e2, "N m s/rad", True),
    "time": (0.0, 3600.0, "s", False),  # a person's path: at most an hour
    "person_stiffness": (0.0, 1e4, "N/m", True),
    "person_damping": (0.0, 1e3, "N s/m", False),
    "variability": (0.0, 1.0, "m", False),
    "timing_jitter": (0.0, 10.0, "s", False),
    "tolerance": (0.0, 0.5, "m", True),  # a grasp's reach from the tool tip to its site
}
_MAX_ENTRIES = 10_000  # samples of a person's path, joints of an IK seed
_MAX_NAME = 200  # characters of a name


def list_scenes() -> list[str]:
    """Names of the built-in scenes, sorted."""
    return sorted(p.stem for p in SCENES.glob("*.toml"))


def load_scene(scene: str | Path, package_paths: tuple[str | Path, ...] | list[str | Path] = (),
               *, n_arms: int | None = None) -> Scene:
    """Read and validate a scene: a built-in name (see :func:`list_scenes`) or a TOML file path.

    Parameters
    ----------
    scene : str or path
        Built-in scene name, or path of a scene file.
    package_paths : sequence of str or path
        Folders that ``package://`` URIs are resolved against, before the file's own.
    n_arms : int, optional
        Number of arms the caller needs; a scene with another number is refused.

    Raises
    ------
    UnknownNameError
        For an unknown built-in name, or an end effector, sensor site, object or arm that the
        scene or its models do not have.
    FileFormatError
        For a missing or malformed file, or a model that does not compile.
    InvalidInputError
        For a value of the wrong type, shape or range.
    """
    if n_arms is not None:
        n_arms = check_int("n_arms", n_arms, minimum=1)
    path = _scene_path(scene)
    text = read_text(path, "scene file", MAX_SCENE_BYTES)
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise FileFormatError(f"scene file {str(path)!r} is not valid TOML: {error}") from None
    except RecursionError:
        raise FileFormatError(f"scene file {str(path)!r} is nested too deeply") from None
    extra_paths = tuple(str(resolved(Path(p), "package path")) for p in package_paths)
    try:
        parsed = _parse_scene(path, table, extra_paths)
    except (InvalidInputError, UnknownNameError) as error:
        raise type(error)(f"scene file {str(path)!r}: {error}") from None
    if n_arms is not None and parsed.n_arms != n_arms:
        raise InvalidInputError(
            f"scene {parsed.name!r} has {parsed.n_arms} arm(s), but {n_arms} are needed")
    compose(parsed)  # every model compiles, every named element exists
    return parsed

def _scene_path(scene: str | Path) -> Path:
    if not isinstance(scene, (str, Path)) or not str(scene):
        raise InvalidInputError(f"scene must be a scene name or a file path, got {scene!r}")
    text = str(scene)
    if isinstance(scene, str) and text in list_scenes():
        return SCENES / f"{text}.toml"
    path = Path(text).expanduser()
    if path.suffix.lower() in (".toml", ".xml", ".urdf") or path.parent != Path("."):
        if path.suffix.lower() != ".toml":
            raise InvalidInputError(
                f"scene {text!r} must be a .toml scene file (an arm model goes into a scene "
                "file's [[arms]] table)")
        if not path.exists() and not path.is_symlink():
            raise FileFormatError(f"scene file {text!r} does not exist")
        return checked_file(resolved(path, "scene file"), "scene file", MAX_SCENE_BYTES)
    raise UnknownNameError(
        f"unknown scene {text!r}; known scenes: {', '.join(list_scenes())}")


def _parse_scene(path: Path, table: dict[str, Any], extra_paths: tuple[str, ...]) -> Scene:
    where = path.parent
    _known_keys("scene file", table, ("description", "stage", "timestep", "package_paths",
                                       "tool_rotation", "workspace", "arms", "table",
                                       "objects", "obstacles", "grasps", "person"))
    own_paths = tuple(str(resolved(where / p, "package_paths entry"))
                      for p in _strings("package_paths", table.get("package_paths", [])))
    workspace = _table("workspace", table.get("workspace"))
    _known_keys("workspace", workspace, ("low", "high"))
    low = _vector("workspace.low", workspace.get("low"), 3, "position")
    high = _vector("workspace.high", workspace.get("high"), 3, "position")
    if any(lo >= hi for lo, hi in zip(low, high, strict=True)):
        raise InvalidInputError(f"workspace.low must be below workspace.high, got {low} and {high}")
    arms_data = table.get("arms")
    if not isinstance(arms_data, list) or not arms_data:
        raise InvalidInputError("scene file needs at least one [[arms]] table")
    arms = tuple(_parse_arm(i, a, where) for i, a in enumerate(arms_data))
    names = [a.name for a in arms]
    if len(set(names)) != len(names):
        raise InvalidInputError(f"arms must have distinct names, got {names}")
    objects = tuple(_parse_body(f"objects[{i}]", o) for i, o in
                    enumerate(_list("objects", table.get("objects", []))))
    grasps = tuple(_parse_grasp(i, g, names, {o.name for o in objects})
                   for i, g in enumerate(_list("grasps", table.get("grasps", []))))
    _check_grasps(grasps)
    timestep = table.get("timestep")
    return Scene(
        name=path.stem,
        file=str(path),
        arms=arms,
        tool_rotation=_rotation("tool_rotation", table.get("tool_rotation")),
        workspace_low=low,
        workspace_high=high,
        stage=None if "stage" not in table else _existing(where, "stage", table["stage"]),
        timestep=None if timestep is None else _number("timestep", timestep, "timestep"),
        package_paths=extra_paths + own_paths,
        table=None if "table" not in table else _parse_body("table", {
            "name": "table", "shape": "box", **_table("table", table["table"])}),
        objects=objects,
        obstacles=tuple(_parse_body(f"obstacles[{i}]", o) for i, o in
                        enumerate(_list("obstacles", table.get("obstacles", [])))),
        grasps=grasps,
        person=None if "person" not in table else _parse_person(table["person"]),
        description=_string("description", table.get("description", "")),
    )


def _parse_arm(index: int, arm: Any, where: Path) -> ArmConfig:
    label = f"arms[{index}]"
    arm = _table(label, arm)
    _known_keys(label, arm, ("name", "model", "position", "quaternion", "rpy", "end_effector",
                             "ft_sensor", "home", "ik_seed", "gains", "tool_rotation"))
    name = _name(f"{label}.name", arm.get("name"))
    label = f"arm {name!r}"
    gains = _table(f"{label} gains", arm.get("gains", {}))
    fields = tuple(ImpedanceGains.__dataclass_fields__)
    if set(gains) - set(fields):
        raise InvalidInputError(
            f"{label} gains may only set {', '.join(fields)}, got {sorted(gains)}")
    impedance = ImpedanceGains(**{k: _number(f"{label} gains.{k}", v, k)
                                  for k, v in gains.items()})
    seed = arm.get("ik_seed")
    return ArmConfig(
        name=name,
        model=_existing(where, f"{label} model", arm.get("model")),
        position=_vector(f"{label} position", arm.get("position", [0.0, 0.0, 0.0]), 3,
                         "position"),
        quaternion=_orientation(label, arm),
        end_effector=_name(f"{label} end_effector", arm.get("end_effector")),
        ft_sensor=None if "ft_sensor" not in arm else _name(f"{label} ft_sensor",
                                                            arm["ft_sensor"]),
        home=_vector(f"{label} home", arm.get("home"), 3, "position"),
        ik_seed=None if seed is None else _vector(f"{label} ik_seed", seed, None, "angle"),
        gains=impedance,
        tool_rotation=(None if "tool_rotation" not in arm
                       else _rotation(f"{label} tool_rotation", arm["tool_rotation"])),
    )


def _parse_body(label: str, body: Any) -> SceneObject:
    body = _table(label, body)
    _known_keys(label, body, ("name", "shape", "size", "position", "quaternion", "rpy", "mass",
                              "free", "collide", "friction", "sites"))
    shape = body.get("shape")
    if shape not in SHAPE_SIZES:
        raise InvalidInputError(
            f"{label} shape must be one of {', '.join(SHAPE_SIZES)}, got {shape!r}")
    size = _vector(f"{label} size", body.get("size"), SHAPE_SIZES[shape], "size")
    sites = _table(f"{label} sites", body.get("sites", {}))
    mass = body.get("mass")
    friction = body.get("friction")
    return SceneObject(
        name=_name(f"{label} name", body.get("name")),
        shape=shape,
        size=size,
        position=_vector(f"{label} position", body.get("position"), 3, "position"),
        quaternion=_orientation(label, body),
        mass=None if mass is None else _number(f"{label} mass", mass, "mass"),
        free=_bool(f"{label} free", body.get("free", False)),
        collide=_bool(f"{label} collide", body.get("collide", True)),
        friction=None if friction is None else _vector(f"{label} friction", friction, 3,
                                                       "friction"),
        sites=tuple((_name(f"{label} site", k), _vector(f"{label} site {k}", v, 3, "position"))
                    for k, v in sites.items()),
    )


def _parse_grasp(index: int, grasp: Any, arms: list[str], objects: set[str]) -> Grasp:
    label = f"grasps[{index}]"
    grasp = _table(label, grasp)
    _known_keys(label, grasp, ("arm", "object", "site", "name", "closed", "tolerance"))
    arm = _name(f"{label} arm", grasp.get("arm"))
    if arm not in arms:
        raise UnknownNameError(
            f"{label} names arm {arm!r}, but the scene has only the arm(s) {', '.join(arms)}")
    return Grasp(arm, _name(f"{label} object", grasp.get("object")),
                 _name(f"{label} site", grasp.get("site")),
                 name=_name(f"{label} name", grasp["name"]) if "name" in grasp else "",
                 closed=_bool(f"{label} closed", grasp.get("closed", True)),
                 tolerance=_number(f"{label} tolerance",
                                   grasp.get("tolerance", GRASP_TOLERANCE_M), "tolerance"))


def _check_grasps(grasps: tuple[Grasp, ...]) -> None:
    """Grasp names are distinct, and no arm holds two objects from the reset on."""
    names = [g.weld for g in grasps]
    if len(set(names)) != len(names):
        raise InvalidInputError(
            f"grasps must have distinct names (give two grasps of one arm a name), got {names}")
    holders = [g.arm for g in grasps if g.closed]
    for arm in dict.fromkeys(holders):
        if holders.count(arm) > 1:
            raise InvalidInputError(
                f"arm {arm!r} has {holders.count(arm)} closed grasps; at most one may hold from "
                "the reset on (set closed = false on the others)")


def _parse_person(person: Any) -> tuple[tuple[str, Any], ...]:
    person = _table("person", person)
    _known_keys("person", person, _PERSON_KEYS)
    if "times" not in person or "path" not in person:
        raise InvalidInputError("person needs times (s) and path (m)")
    checked: dict[str, Any] = {"site": _name("person.site", person.get("site"))}
    checked["times"] = np.array(_vector("person.times", person["times"], None, "time"))
    checked["path"] = np.array([_vector(f"person.path[{i}]", point, 3, "position")
                                for i, point in enumerate(_list("person.path", person["path"],
                                                                "an array of points"))])
    for key, kind in (("stiffness", "person_stiffness"), ("damping", "person_damping"),
                      ("variability", "variability"), ("timing_jitter", "timing_jitter")):
        if key in person:
            checked[key] = _number(f"person.{key}", person[key], kind)
    try:
        PersonImpedance(**checked)  # times increasing, one point per time
    except InvalidInputError as error:
        raise InvalidInputError(f"person {error}") from None
    return tuple(sorted((k, _frozen(v)) for k, v in person.items()))


def _orientation(label: str, table: dict[str, Any]) -> tuple[float, float, float, float]:
    if "quaternion" in table and "rpy" in table:
        raise InvalidInputError(f"{label} may give quaternion or rpy, not both")
    if "rpy" in table:
        quat = np.empty(4)
        rpy = _vector(f"{label} rpy", table["rpy"], 3, "angle")
        mujoco.mju_euler2Quat(quat, np.array(rpy), "XYZ")
        return tuple(float(q) for q in quat)  # type: ignore[return-value]
    quat = _vector(f"{label} quaternion", table.get("quaternion", [1.0, 0.0, 0.0, 0.0]), 4,
                   "quaternion")
    norm = math.sqrt(sum(q * q for q in quat))
    if abs(norm - 1.0) > 1e-3:
        raise InvalidInputError(
            f"{label} quaternion must have unit norm (w, x, y, z), got {list(quat)}")
    return tuple(q / norm for q in quat) if norm != 1.0 else quat  # type: ignore[return-value]


def _rotation(name: str, value: Any) -> tuple[tuple[float, float, float], ...]:
    if value is None:
        return ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    matrix = check_array(name, value, shape=(3, 3))
    if not np.allclose(matrix @ matrix.T, np.eye(3), atol=1e-9) or np.linalg.det(matrix) < 0:
        raise InvalidInputError(f"{name} must be a 3x3 rotation matrix (rows), got "
                                f"{matrix.tolist()}")
    return tuple(tuple(float(v) for v in row) for row in matrix)  # type: ignore[return-value]


def _existing(where: Path, name: str, value: Any) -> str:
    if not isinstance(value, str) or not value or "\0" in value:
        raise InvalidInputError(f"{name} must be a file path, got {value!r}")
    path = resolved(where / value, f"{name} file")
    return str(checked_file(path, name, MAX_MODEL_BYTES))


def _known_keys(label: str, table: dict[str, Any], known: tuple[str, ...]) -> None:
    unknown = sorted(set(table) - set(known))
    if unknown:
        raise InvalidInputError(
            f"{label} has unknown key(s) {', '.join(unknown)}; known: {', '.join(known)}")


def _table(name: str, value: Any) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise InvalidInputError(f"{name} must be a table, got {value!r}")
    return value


def _list(name: str, value: Any, what: str = "an array of tables") -> list[Any]:
    if not isinstance(value, list):
        raise InvalidInputError(f"{name} must be {what}, got {_short(value)}")
    if len(value) > _MAX_ENTRIES:
        raise InvalidInputError(f"{name} has {len(value)} entries, more than {_MAX_ENTRIES}")
    return value


def _strings(name: str, value: Any) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v and "\0" not in v
                                              for v in value):
        raise InvalidInputError(f"{name} must be an array of paths, got {_short(value)}")
    return value


def _string(name: str, value: Any) -> str:
    if not isinstance(value, str) or not value.isprintable():
        raise InvalidInputError(f"{name} must be a line of printable text, got {_short(value)}")
    return value


def _name(name: str, value: Any) -> str:
    if (not isinstance(value, str) or not value or "/" in value or not value.isprintable()
            or len(value) > _MAX_NAME):
        raise InvalidInputError(f"{name} must be a non-empty name of printable characters "
                                f"without '/', got {_short(value)}")
    return value


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _number(name: str, value: Any, kind: str) -> float:
    """A number of the scene file within :data:`BOUNDS` ``[kind]``."""
    low, high, unit, exclusive = BOUNDS[kind]
    if (isinstance(value, bool) or not isinstance(value, numbers.Real)
            or not math.isfinite(value) or not (low < value if exclusive else low <= value)
            or value > high):
        interval = f"{'(' if exclusive else '['}{low:g}, {high:g}]"
        raise InvalidInputError(f"{name} must be a number in {interval}{' ' + unit if unit else ''}"
                                f", got {_short(value)}")
    return float(value)


def _bool(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise InvalidInputError(f"{name} must be true or false, got {value!r}")
    return value


def _vector(name: str, value: Any, length: int | None, kind: str) -> tuple[float, ...]:
    if value is None:
        raise InvalidInputError(f"{name} is missing")
    if not isinstance(value, list) or (length is not None and len(value) != length):
        expected = "" if length is None else f"{length} "
        raise InvalidInputError(f"{name} must be an array of {expected}numbers, got "
                                f"{_short(value)}")
    if len(value) > _MAX_ENTRIES:
        raise InvalidInputError(f"{name} has {len(value)} entries, more than {_MAX_ENTRIES}")
    return tuple(_number(f"{name}[{i}]", v, kind) for i, v in enumerate(value))

def _frozen(value: Any) -> Any:
    return tuple(_frozen(v) for v in value) if isinstance(value, list) else value
