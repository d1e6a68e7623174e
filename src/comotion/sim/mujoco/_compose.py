"""Composing a :class:`Scene` into one MuJoCo model with ``mujoco.MjSpec``.

The stage MJCF (or the default floor) gets the scene's table, objects and obstacles; each arm
model (MJCF, or URDF that MuJoCo compiles natively, its ``package://`` meshes resolved) is
loaded into its own spec, given motors, an end-effector site and F/T sensors where it has none,
and attached at its base pose with the prefix ``<arm name>/``; grasps become weld constraints
(active from the start where the grasp is closed).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

import mujoco
import numpy as np

from ..._errors import FileFormatError, InvalidInputError, UnknownNameError
from ._control import ArmLayout
from ._files import MAX_MESH_BYTES, MAX_MODEL_BYTES, checked_file, inside_package
from ._scene import ArmConfig, Scene, SceneObject

__all__ = ["ASSETS", "SHAPE_SIZES", "build_model", "compose", "describe_scene"]

ASSETS = Path(__file__).resolve().parent / "assets"
SHAPE_SIZES = {"box": 3, "sphere": 1, "capsule": 2, "cylinder": 2}  # numbers in a geom size
_WORLD = ASSETS / "_world.xml"
_SHAPES = {"box": mujoco.mjtGeom.mjGEOM_BOX, "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
           "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE, "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER}
_GRIP_SOLREF = (0.002, 1.0)  # a stiff weld: the tool holds the object rigidly

_MAX_INCLUDE_DEPTH = 16  # MJCF files that include each other in a cycle stop here



def build_model(scene: Scene) -> mujoco.MjModel:
    """Compile the scene into one MuJoCo model, each arm attached with its prefix."""
    return compose(scene)[0]


def compose(scene: Scene) -> tuple[mujoco.MjModel, list[ArmLayout]]:
    """Compile the scene; also return where each arm's joints, motors and sensors are."""
    spec = _load_spec(scene.stage or str(_WORLD), "stage")
    if scene.timestep is not None:
        spec.option.timestep = scene.timestep
    for body in (scene.table, *scene.objects):
        if body is not None:
            _add_body(spec, body, collide=body.collide)
    for obstacle in scene.obstacles:
        _add_body(spec, obstacle, collide=False)
    layouts = []
    for arm in scene.arms:
        arm_spec, layout = _arm_spec(arm, scene.package_paths)
        frame = spec.worldbody.add_frame(pos=arm.position, quat=arm.quaternion)
        spec.attach(arm_spec, prefix=arm.prefix, frame=frame)
        layouts.append(layout)
    arm_tools = {layout.prefix: layout for layout in layouts}
    for grasp in scene.grasps:
        layout = arm_tools[f"{grasp.arm}/"]
        spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name=grasp.weld,
                          objtype=mujoco.mjtObj.mjOBJ_BODY, name1=layout.tool_body,
                          name2=grasp.object, solref=_GRIP_SOLREF, active=grasp.closed)
        if spec.body(grasp.object) is not None:  # else refused below, after compiling
            for body in layout.wrist_bodies:  # a held object never collides with its holder
                spec.add_exclude(bodyname1=grasp.object, bodyname2=body)
    model = _compile(spec, f"scene {scene.name!r}")
    for grasp in scene.grasps:
        _require(model, mujoco.mjtObj.mjOBJ_SITE, grasp.site, f"grasp of arm {grasp.arm!r}",
                 "site")
        if int(model.site_bodyid[model.site(grasp.site).id]) != model.body(grasp.object).id:
            raise InvalidInputError(
                f"grasp of arm {grasp.arm!r}: site {grasp.site!r} is not on object "
                f"{grasp.object!r}")
        if model.body_jntnum[model.body(grasp.object).id] != 1 or model.jnt_type[
                model.body_jntadr[model.body(grasp.object).id]] != mujoco.mjtJoint.mjJNT_FREE:
            raise InvalidInputError(
                f"grasp of arm {grasp.arm!r}: object {grasp.object!r} must be a free body")
    if scene.person is not None:
        _require(model, mujoco.mjtObj.mjOBJ_SITE, dict(scene.person)["site"], "person", "site")
    return model, layouts


def describe_scene(scene: Scene) -> dict[str, Any]:
    """What was loaded, as plain data: arms (model, dof, tool pose at the model's zero
    posture, joint limits in rad (None: unlimited), motor torque limits in N m, F/T sensor),
    objects, obstacles, grasps and the physics step."""
    model, layouts = compose(scene)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    arms = []
    for arm, layout, rotation in zip(scene.arms, layouts, scene.rotations(), strict=True):
        site = model.site(layout.site).id
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, data.site_xmat[site])
        arms.append({
            "name": arm.name,
            "model": arm.model,
            "dof": len(layout.joints),
            "joints": list(layout.joints),
            "end_effector": layout.site,
            "ee_position": _rounded(data.site_xpos[site]),
            "ee_quaternion": _rounded(quat),
            "joint_limits": [_rounded(model.joint(j).range) if model.jnt_limited[model.joint(j).id]
                             else None for j in layout.joints],
            "torque_limits": [float(model.actuator(a).ctrlrange[1]) for a in layout.actuators],
            "ft_sensor": layout.ft_site,
            "home": list(arm.home),
            "tool_rotation": rotation.tolist(),
        })
    bodies = [*([scene.table] if scene.table else []), *scene.objects]
    return {
        "name": scene.name,
        "file": scene.file,
        "arms": arms,
        "objects": [_describe_body(model, data, b.name) for b in bodies]
        + _stage_bodies(model, data, scene, layouts, {b.name for b in bodies}),
        "obstacles": [{"name": o.name, "position": list(o.position), "size": list(o.size)}
                      for o in scene.obstacles],
        "grasps": [{"name": g.weld, "arm": g.arm, "object": g.object, "site": g.site,
                    "closed": g.closed, "tolerance": g.tolerance} for g in scene.grasps],
        "timestep": float(model.opt.timestep),
    }

def _load_spec(path: str, label: str) -> mujoco.MjSpec:
    if not path.lower().endswith(".urdf"):
        _check_includes(Path(path), Path(path).parent, label, depth=0)
    try:
        spec = (_urdf_spec(Path(path)) if path.lower().endswith(".urdf")
                else mujoco.MjSpec.from_file(path))
    except ValueError as error:
        raise FileFormatError(f"{label} {path!r} does not load: {_first_line(error)}") from None
    if not path.lower().endswith(".urdf"):  # a URDF's meshes: _resolve_meshes
        _check_assets(spec, Path(path).parent, label)
    return spec


_KEEP_MESH_FOLDERS = '<mujoco><compiler strippath="false"/></mujoco>'


def _urdf_spec(path: Path) -> mujoco.MjSpec:
    """A URDF's spec with its meshes' folders kept (MuJoCo strips them from URDF mesh names
    by default, and releases before 3.8 keep only the last part), so that
    :func:`_resolve_meshes` sees each mesh as the URDF names it."""
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ValueError("the file is not UTF-8 text") from None
    if "<mujoco" not in text:
        start = text.find("<robot")
        end = text.find(">", start)
        if start >= 0 and end > start:
            text = text[:end + 1] + _KEEP_MESH_FOLDERS + text[end + 1:]
    return mujoco.MjSpec.from_string(text)


def _check_includes(path: Path, folder: Path, label: str, *, depth: int) -> None:
    """Every file an MJCF model ``<include>``s (MuJoCo resolves them against the top model's
    folder) is a regular file within the size limit, checked before MuJoCo reads any."""
    if depth > _MAX_INCLUDE_DEPTH:
        raise FileFormatError(f"{label} {str(path)!r}: <include> nested deeper than "
                              f"{_MAX_INCLUDE_DEPTH} files")
    checked_file(path, label, MAX_MODEL_BYTES)
    try:
        root = ElementTree.parse(path).getroot()
    except (ElementTree.ParseError, UnicodeDecodeError, OSError):
        return  # MuJoCo's own loader reports what is wrong with the file
    for include in root.iter("include"):
        name = include.get("file")
        if name:
            _check_includes(folder / name, folder, label, depth=depth + 1)


def _check_assets(spec: mujoco.MjSpec, folder: Path, label: str) -> None:
    """Every mesh, height field and texture file of an MJCF model is a regular file within
    the size limit, before MuJoCo's compiler reads it."""
    for assets, directory in ((spec.meshes, spec.meshdir), (spec.hfields, spec.meshdir),
                              (spec.textures, spec.texturedir)):
        for asset in assets:
            if asset.file:
                checked_file(folder / directory / asset.file, f"{label}: asset",
                             MAX_MESH_BYTES)


def _compile(spec: mujoco.MjSpec, label: str) -> mujoco.MjModel:
    try:
        return spec.compile()
    except ValueError as error:
        raise FileFormatError(f"{label} does not compile: {_first_line(error)}") from None


def _first_line(error: Exception) -> str:
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    return "; ".join(lines[:2]) if lines else type(error).__name__


def _add_body(spec: mujoco.MjSpec, item: SceneObject, *, collide: bool) -> None:
    body = spec.worldbody.add_body(name=item.name, pos=item.position, quat=item.quaternion)
    if item.free:
        body.add_freejoint(name=f"{item.name}_free")
    size = np.zeros(3)
    size[:len(item.size)] = item.size
    geom = body.add_geom(name=f"{item.name}_geom", type=_SHAPES[item.shape], size=size)
    if item.mass is not None:
        geom.mass = item.mass
    if item.friction is not None:
        geom.friction = item.friction
    if not collide:
        geom.contype = 0
        geom.conaffinity = 0
    for name, pos in item.sites:
        body.add_site(name=name, pos=pos)


def _arm_spec(arm: ArmConfig, package_paths: tuple[str, ...]
              ) -> tuple[mujoco.MjSpec, ArmLayout]:
    """Load one arm model; add motors, an end-effector site and F/T sensors where it has none."""
    label = f"arm {arm.name!r}"
    spec = _load_spec(arm.model, f"{label} model")
    if arm.model.lower().endswith(".urdf"):
        spec.compiler.fusestatic = False  # keep fixed links: they may be the end effector
        _resolve_meshes(spec, label, Path(arm.model).parent, package_paths)
    model = _compile(spec, f"{label} model {arm.model!r}")
    for body in range(1, model.nbody):  # MuJoCo filters parent-child contacts unless the
        parent = int(model.body_parentid[body])  # parent is welded to the world: a base
        if parent > 0:  # link and the first link it carries would then grind at the joint
            spec.add_exclude(bodyname1=model.body(parent).name, bodyname2=model.body(body).name)
    ee_body, ee_site = _end_effector(spec, model, arm, label)
    joints = _chain_joints(model, ee_body, label)
    actuators = [_motor(spec, model, joint, label) for joint in joints]
    ft_site = arm.ft_sensor
    if ft_site is None:
        ft_site = f"{model.body(ee_body).name}_ft"
        spec.body(model.body(ee_body).name).add_site(name=ft_site)
    elif mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, ft_site) < 0:
        raise UnknownNameError(f"{label}: no site {ft_site!r} for the F/T sensor in "
                               f"{arm.model!r}; sites: {_names(model, mujoco.mjtObj.mjOBJ_SITE)}")
    force = _sensor(spec, model, ft_site, mujoco.mjtSensor.mjSENS_FORCE, "force")
    torque = _sensor(spec, model, ft_site, mujoco.mjtSensor.mjSENS_TORQUE, "torque")
    tool_body = model.body(ee_body).name
    p = arm.prefix
    layout = ArmLayout(prefix=p, joints=tuple(p + j for j in joints),
                       actuators=tuple(p + a for a in actuators), site=p + ee_site,
                       ft_site=p + ft_site, force_sensor=p + force, torque_sensor=p + torque,
                       tool_body=p + tool_body, keyframes=_keyframes(model, joints),
                       wrist_bodies=tuple(p + b for b in _wrist_bodies(model, joints)))
    return spec, layout


def _wrist_bodies(model: mujoco.MjModel, joints: list[str]) -> list[str]:
    """Names of the bodies in the subtree of the body of the third-last chain joint."""
    root = int(model.jnt_bodyid[model.joint(joints[max(0, len(joints) - 3)]).id])
    inside = {root}
    for body in range(root + 1, model.nbody):  # bodies are numbered parents first
        if int(model.body_parentid[body]) in inside:
            inside.add(body)
    return [model.body(b).name for b in sorted(inside)]


def _keyframes(model: mujoco.MjModel, joints: list[str]) -> tuple[tuple[float, ...], ...]:
    """The chain's joint angles in each keyframe of the arm model, rad."""
    adr = [int(model.joint(j).qposadr[0]) for j in joints]
    return tuple(tuple(float(v) for v in model.key_qpos[k, adr]) for k in range(model.nkey))


def _resolve_meshes(spec: mujoco.MjSpec, label: str, folder: Path,
                    package_paths: tuple[str, ...]) -> None:
    for mesh in spec.meshes:
        uri = mesh.file
        path = (_resolve_package(uri, label, package_paths) if uri.startswith("package://")
                else folder / uri)
        mesh.file = str(checked_file(path, f"{label}: mesh", MAX_MESH_BYTES))


def _resolve_package(uri: str, label: str, package_paths: tuple[str, ...]) -> Path:
    """``package://PKG/REST`` inside a folder that holds PKG, or inside PKG itself; REST must
    stay inside the package's folder."""
    package, _, rest = uri[len("package://"):].partition("/")
    if package in ("", ".", ".."):
        raise FileFormatError(f"{label}: {uri!r} names no package")
    for root in map(Path, package_paths):
        for folder in (root / package, root if root.name == package else None):
            if folder is not None:
                candidate = inside_package(folder, rest, uri, label)
                if os.path.lexists(candidate):
                    return candidate
    searched = ", ".join(package_paths) or "none given (use package_paths or --package-path)"
    raise FileFormatError(f"{label}: cannot resolve {uri!r} in the package paths: {searched}")


def _end_effector(spec: mujoco.MjSpec, model: mujoco.MjModel, arm: ArmConfig,
                  label: str) -> tuple[int, str]:
    name = arm.end_effector
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)
    if site >= 0:
        return int(model.site_bodyid[site]), name
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if body <= 0:
        raise UnknownNameError(
            f"{label}: no site or link named {name!r} in {arm.model!r}; links: "
            f"{_names(model, mujoco.mjtObj.mjOBJ_BODY)}")
    spec.body(name).add_site(name=f"{name}_tip")
    return body, f"{name}_tip"


def _chain_joints(model: mujoco.MjModel, body: int, label: str) -> list[str]:
    """Names of the joints from the root to ``body``, root first; all must be hinges."""
    joints: list[int] = []
    while body > 0:
        start = int(model.body_jntadr[body])
        joints[:0] = range(start, start + int(model.body_jntnum[body]))
        body = int(model.body_parentid[body])
    if not joints:
        raise InvalidInputError(f"{label}: the end effector is on no joint")
    for j in joints:
        if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
            raise InvalidInputError(
                f"{label}: joint {model.joint(j).name!r} between the base and the end effector "
                "is not a hinge (the controller drives revolute joints)")
    return [model.joint(j).name for j in joints]


def _motor(spec: mujoco.MjSpec, model: mujoco.MjModel, joint: str, label: str) -> str:
    """The motor of ``joint``: the model's own, or one added with the joint's force limit."""
    jid = model.joint(joint).id
    for a in range(model.nu):
        if (model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
                and model.actuator_trnid[a, 0] == jid):
            if not model.actuator_ctrllimited[a] or model.actuator_gear[a, 0] != 1.0:
                raise InvalidInputError(
                    f"{label}: motor {model.actuator(a).name!r} of joint {joint!r} needs a "
                    "ctrlrange (N m) and gear 1")
            return model.actuator(a).name
    if not model.jnt_actfrclimited[jid]:
        raise InvalidInputError(
            f"{label}: joint {joint!r} has no torque limit (a motor ctrlrange, an "
            "actuatorfrcrange or a URDF effort)")
    limit = float(np.min(np.abs(model.jnt_actfrcrange[jid])))
    name = f"{joint}_motor"
    spec.add_actuator(name=name, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT,
                      ctrlrange=[-limit, limit], ctrllimited=True)
    return name


def _sensor(spec: mujoco.MjSpec, model: mujoco.MjModel, site: str,
            kind: mujoco.mjtSensor, word: str) -> str:
    """The model's force or torque sensor at ``site``, or one added there."""
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)  # -1: a site just added
    for s in range(model.nsensor):
        if sid >= 0 and model.sensor_type[s] == kind and model.sensor_objid[s] == sid:
            return model.sensor(s).name
    name = f"{site}_{word}"
    spec.add_sensor(name=name, type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE, objname=site)
    return name


def _require(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str, label: str,
             word: str) -> None:
    if mujoco.mj_name2id(model, kind, name) < 0:
        raise UnknownNameError(f"{label}: the scene has no {word} {name!r}")


def _names(model: mujoco.MjModel, kind: mujoco.mjtObj, limit: int = 12) -> str:
    count = {mujoco.mjtObj.mjOBJ_SITE: model.nsite, mujoco.mjtObj.mjOBJ_BODY: model.nbody}[kind]
    names = [mujoco.mj_id2name(model, kind, i) for i in range(count)]
    names = [n for n in names if n and n != "world"]
    more = f", ... ({len(names) - limit} more)" if len(names) > limit else ""
    return (", ".join(names[:limit]) + more) or "none"

def _rounded(values: Any) -> list[float]:
    return [round(float(v), 6) for v in np.asarray(values).ravel()]


def _describe_body(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> dict[str, Any]:
    body = model.body(name).id
    return {"name": name, "position": _rounded(data.xpos[body]),
            "mass": round(float(model.body_subtreemass[body]), 6),
            "free": bool(model.body_jntnum[body] and model.jnt_type[model.body_jntadr[body]]
                         == mujoco.mjtJoint.mjJNT_FREE)}


def _stage_bodies(model: mujoco.MjModel, data: mujoco.MjData, scene: Scene,
                  layouts: list[ArmLayout], listed: set[str]) -> list[dict[str, Any]]:
    """The stage's own bodies (children of the world that are no arm and not listed yet)."""
    prefixes = tuple(layout.prefix for layout in layouts)
    names = [model.body(b).name for b in range(1, model.nbody)
             if model.body_parentid[b] == 0]
    return [_describe_body(model, data, n) for n in names
            if n and not n.startswith(prefixes) and n not in listed
            and n not in {o.name for o in scene.obstacles}]
