"""The bar insertion task end to end: the skills of the central executive in the bar scene.

This module composes sim and science: the executive core (:mod:`comotion.task`) knows no bar
and calls the skills below through the bar task's action table.

The scene (scene file ``bar``) has two LWR arms, a 1.0 m bar of 30 mm square section lying on
two stands in front of them, a post between the stands and the fixture (its top 5.5 cm above
the bar's resting height), and the fixture: a square socket along -y with 2.5 mm clearance on
each side of the bar and a 10 mm chamfer at its mouth, which takes the bar's right end. A
calibrated camera localises the bar's centre and the fixture's mouth with ``sighting_sigma``
per axis (a Gaussian sighting, not the kitchen's stereo head).

What an episode does (:class:`BarEpisodes`):

1. Before the first episode the robot's past work fills the object-location memory: the bar
   picked up and put down ``exploration_moves`` times on the stands and in the fixture
   (inserted), a tube and a rail (stock the common sense keeps on stands, not in the scene)
   picked up and put back on the stands. Its clusters ground ``stands`` and ``fixture``.
2. Each episode places the bar on the stands (its centre shifted within ``bar_range``) and the
   fixture (its mouth within ``fixture_range`` of its nominal place); the camera sights the
   bar and the executive is given the goal ``(at bar fixture)``.
3. ``pickup-bar bar stands pair``: the arms' tools are placed at the grasp points of the
   sighted bar (the plant's reset puts them there by IK and lets them settle; the approach
   itself is not simulated), the bar is put at its true place on the stands, and both grasps
   close (the plant refuses a grasp whose tool tip is beyond its tolerance from the grasp
   point: ``grasp_missed``).
4. ``carry-bar bar stands fixture pair``: the camera looks where the grounded fixture is and
   sights the fixture's mouth (nothing within ``look_radius``: ``skill_failed``); the bar is
   carried over the post to the pre-insertion pose, its end ``gap`` before the sighted mouth,
   by the carry of :mod:`._carry` (a via-point DMP for the lift, G's coupled DMPs along the
   bar with F_c learned by ILC across episodes). The bar touching the post or the fixture is a
   ``collision`` (MuJoCo's contacts judge).
5. ``insert-bar bar fixture pair``: a close look at the bar's end and the fixture's mouth
   together measures their offset (``look_sigma`` per axis: the bar sits in the tools with the
   grasp's error, so the tools' kinematics alone do not say where its end is); the compliant
   insertion of :mod:`._insert` then pushes the bar's end ``depth`` into the socket from there
   (``jammed`` when the axial force exceeds the jam limit or the bar stops advancing; it then
   backs off, and a re-planned insertion looks again). With ``fixture_shift`` the fixture is
   bumped by that much right after the episode's first look (the bumped-fixture series).
6. ``release-bar bar fixture pair``: both grasps open, the bar rests by physics for
   ``settle_s`` (its other end on the fixture's cradle); the bar's end less than
   ``min_depth`` in the socket or off its axis by more than the clearance (and 2 mm), or a
   bar not held when the release began, is ``dropped``.

Success: the executive's status ``success`` and the bar's TRUE end at least ``min_depth`` deep
in the socket after the release, within the clearance of the hole's axis.

Chosen, not given: every geometry number (the scene's stage), the grasp points 0.3 m either
side of the bar's centre, the sighting noise 4 mm per axis (2 mm for the close look), the
carry's end 25 mm before the sighted mouth (the chamfer reaches about 9 mm out of it, the sighting
errs by up to about 12 mm along the bar), the carry of 3 s with a via-point 12 cm above the
straight line start-goal, the taught paths' spread 15 mm, c = 0.02 m/N and c2 = 0.1 s
(G-fig8-9's c = 0.05 m/N and c2 = 0.3 s ring the bar: measured, 80-92 N RMS internal force in
the first carry), Q = 0.99, L = 1, the insertion's gains (:mod:`._insert`), the ranges of the
bar's and the fixture's placement, the grasp tolerance 15 mm (the scene file), and the memory's
6 exploration moves per object.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from ..._errors import ConvergenceError, InvalidInputError, SafetyError
from ...sim.mujoco import MujocoPlant
from ...spatial import ObjectLocationMemory
from ...task import EpisodeResult, Sighting, SkillCall, StepOutcome, episode_failure
from ...validation import check_array, check_int, check_number
from ._carry import BarCarry, internal_force
from ._domain import GOAL, bar_action_table, bar_common_sense, bar_executive, bar_ontology
from ._insert import InsertionGains, insert

__all__ = ["BAR_REST", "FRAME_PERIODS", "GRASPS", "MOUTH", "SCENE", "BarConfig", "BarEpisode",
           "BarEpisodes", "restore"]

SCENE = "bar"
"""The bar task's MuJoCo scene (``comotion sim inspect bar``)."""

GRASPS = np.array([[0.0, 0.3, 0.0], [0.0, -0.3, 0.0]])
"""The grasp points (left, right) in the bar's frame, m (the bar's axis is y)."""
HALF_LENGTH = 0.5  # the bar's end (its tip) from its centre along -y, m
CLEARANCE = 0.0025  # the socket's clearance on each side of the bar, m
BAR_REST = np.array([0.70, 0.0, 0.845])
"""The bar's centre resting on the stands at its nominal place, m."""
MOUTH = np.array([0.94, -0.515, 0.9])
"""The fixture's mouth (centre of the socket's opening) at its nominal place, m."""
_OBSTACLES = ("post", "fixture_", "chamfer_")  # geoms the carried bar must not touch
FRAME_PERIODS = 16
"""Control periods per recorded state: 12.5 frames per second of simulated time (software GL
draws each frame; the bar moves slowly)."""


@dataclass(frozen=True)
class BarConfig:
    """Parameters of the bar episodes (their meaning and source: the module docstring)."""

    carry_s: float = 3.0
    via_height: float = 0.12
    spread: float = 0.015
    couple: bool = True
    learn_coupling: bool = True
    c: float = 0.02
    c2: float = 0.1
    q: float = 0.99
    l: float = 1.0
    n_weights: int = 30
    n_basis: int = 30
    guided: bool = True
    gap: float = 0.025
    min_depth: float = 0.03
    insertion: InsertionGains = field(default_factory=InsertionGains)
    sighting_sigma: float = 0.004
    look_sigma: float = 0.002
    look_radius: float = 0.1
    bar_range: tuple[float, float] = (0.015, 0.02)
    fixture_range: tuple[float, float, float] = (0.02, 0.01, 0.02)
    fixture_shift: tuple[float, float, float] = (0.0, 0.0, 0.0)
    settle_s: float = 1.0
    exploration_moves: int = 6
    max_replans: int = 2

    def __post_init__(self) -> None:
        for name in ("carry_s", "c2", "gap", "min_depth", "sighting_sigma", "look_sigma",
                     "look_radius",
                     "settle_s", "l"):
            check_number(name, getattr(self, name), minimum=0.0,
                         exclusive_minimum=name not in ("c2", "l"))
        check_number("c", self.c, minimum=0.0)
        check_number("via_height", self.via_height, minimum=0.0, maximum=0.3)
        check_number("spread", self.spread, minimum=-0.05, maximum=0.05)
        check_int("exploration_moves", self.exploration_moves, minimum=1)
        check_int("max_replans", self.max_replans, minimum=0)
        if not isinstance(self.insertion, InsertionGains):
            raise InvalidInputError(
                f"insertion must be an InsertionGains, got {type(self.insertion).__name__}")
        for name, size in (("bar_range", 2), ("fixture_range", 3), ("fixture_shift", 3)):
            values = getattr(self, name)
            if len(values) != size:
                raise InvalidInputError(f"{name} must have {size} entries, got {len(values)}")
            for value in values:
                check_number(name, value, minimum=-0.1 if name == "fixture_shift" else 0.0,
                             maximum=0.1)


@dataclass(frozen=True, eq=False)
class BarEpisode:
    """What one episode measured.

    Attributes
    ----------
    result : EpisodeResult
        The executive's account (status, plan, re-plans, steps, log).
    success : bool
        Status ``success`` and the bar's true end at least ``min_depth`` in the socket, within
        the clearance of its axis, after the release.
    depth : float
        How deep the bar's true end is in the socket at the end, m (negative: outside; nan: the
        bar never reached the fixture).
    lateral_error : float
        Distance of the bar's true end from the socket's axis at the end, m (nan: as depth).
    internal_rms, internal_peak : float
        RMS and peak |internal force| through the bar during the last carry, N (nan: none).
    insertion_peak : float
        Peak axial force of the last insertion, N (nan: none).
    correction : tuple of float
        The admittance's lateral correction (x, z) at the end of the last insertion, m.
    fixture_error : float
        Error of the last insertion's aim: the close look's offset of the mouth from the bar's
        end against the true one, m (nan: no insertion).
    collided : bool
        Whether a carry touched the post or the fixture.
    internal : ndarray
        The internal force at each sample of the last carry, N (empty: none).
    commands : ndarray, shape (n, 2, 3) or None
        The tools' commanded positions from the pickup to the end, m.
    states : ndarray, shape (k, nq + 3)
        The scene's state every :data:`FRAME_PERIODS` control periods from the pickup on (the
        joint positions, then the fixture's position), for pictures (:func:`restore`; empty:
        the bar was never picked up).
    bar_start, mouth : ndarray, shape (3,)
        The bar's true centre on the stands and the fixture's true mouth, m.
    """

    result: EpisodeResult
    success: bool
    depth: float
    lateral_error: float
    internal_rms: float
    internal_peak: float
    insertion_peak: float
    correction: tuple[float, float]
    fixture_error: float
    collided: bool
    internal: NDArray[np.float64]
    commands: NDArray[np.float64] | None
    states: NDArray[np.float64]
    bar_start: NDArray[np.float64]
    mouth: NDArray[np.float64]

    @property
    def failure(self) -> str | None:
        """None on success, ``"misplaced"`` when the executive reached its goal but the bar's
        true end is not in the socket, else the executive's failure kind."""
        if self.success:
            return None
        return "misplaced" if self.result.status == "success" else episode_failure(self.result)


class BarEpisodes:
    """Runs seeded bar episodes with one memory, one executive and one carry learner.

    Parameters
    ----------
    config : BarConfig
    rng : numpy.random.Generator
        Source of every random draw (exploration, placements, sightings, targets).
    plant : MujocoPlant, optional
        A plant of the ``bar`` scene (default: a new one).
    """

    def __init__(self, config: BarConfig, rng: np.random.Generator, *,
                 plant: MujocoPlant | None = None) -> None:
        if not isinstance(config, BarConfig):
            raise InvalidInputError(f"config must be a BarConfig, got {type(config).__name__}")
        if not isinstance(rng, np.random.Generator):
            raise InvalidInputError(f"rng must be a numpy.random.Generator, got {type(rng)}")
        self.plant = MujocoPlant(SCENE) if plant is None else plant
        if not isinstance(self.plant, MujocoPlant) or self.plant.scene.name != SCENE:
            raise InvalidInputError(f"plant must be a MujocoPlant of scene {SCENE!r}")
        self.config, self.rng = config, rng
        model = self.plant.model
        self._bar = model.body("bar").id
        self._bar_geom = model.geom("bar_geom").id
        self._fixture = model.body("fixture").id
        self._obstacles = {g for g in range(model.ngeom)
                           if (model.geom(g).name or "").startswith(_OBSTACLES)}
        self._tip = model.site("bar_tip").id
        self._mouth_site = model.site("fixture_mouth").id
        goal = MOUTH + [0.0, HALF_LENGTH + config.gap, 0.0]
        self.carry = BarCarry(GRASPS, BAR_REST, goal, duration=config.carry_s,
                              dt=self.plant.dt, via_height=config.via_height,
                              spread=config.spread, c=config.c if config.couple else 0.0,
                              c2=config.c2, q=config.q, l=config.l, n_weights=config.n_weights,
                              n_basis=config.n_basis,
                              learning=config.learn_coupling and config.couple)
        self.gains = InsertionGains(**{**vars(config.insertion), "guided": config.guided,
                                       "gap": config.gap})
        self.memory = ObjectLocationMemory(ontology=bar_ontology())
        self._explore()
        self.executive = bar_executive(
            bar_action_table(self._pickup, self._carry, self._insert, self._release),
            self.memory, bar_common_sense(), max_replans=config.max_replans)
        self._episode: dict[str, Any] = {}
        self._measurement: Any = None

    # ------------------------------------------------------------------------ the world
    def _place(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Draw this episode's bar centre on the stands and fixture mouth, m."""
        c = self.config
        bar = BAR_REST + self.rng.uniform(-1.0, 1.0, 2) @ np.array(
            [[c.bar_range[0], 0.0, 0.0], [0.0, c.bar_range[1], 0.0]])
        mouth = MOUTH + self.rng.uniform(-1.0, 1.0, 3) * c.fixture_range
        return bar, mouth

    def _set_fixture(self, mouth: NDArray[np.float64]) -> None:
        """Put the fixture (a static body) with its mouth at ``mouth``, m."""
        self.plant.model.body_pos[self._fixture] = mouth
        mujoco.mj_forward(self.plant.model, self.plant.data)

    def sight(self, label: str, true: NDArray[np.float64]) -> Sighting:
        """The camera's sighting of ``label`` at its ``true`` position."""
        sigma = self.config.sighting_sigma
        return Sighting(label, true + self.rng.normal(0.0, sigma, 3), sigma**2 * np.eye(3))

    def _explore(self) -> None:
        c = self.config
        inserted = [0.0, HALF_LENGTH - c.insertion.depth, 0.0]
        for _ in range(c.exploration_moves):
            for place in ("stands", "fixture", "stands"):
                bar, mouth = self._place()
                spot = bar if place == "stands" else mouth + inserted
                for action in ("putdown", "pickup"):
                    seen = self.sight("bar", spot)
                    self.memory.observe("bar", action, seen.mean, seen.covariance)
            for label in ("tube", "rail"):
                for action in ("pickup", "putdown"):
                    seen = self.sight(label, self._place()[0])
                    self.memory.observe(label, action, seen.mean, seen.covariance)

    # ------------------------------------------------------------------------ measuring
    def _bar_end(self) -> tuple[float, float]:
        """The bar's true end: its depth in the socket and its distance from the axis, m."""
        data = self.plant.data
        tip, mouth = data.site_xpos[self._tip], data.site_xpos[self._mouth_site]
        return float(mouth[1] - tip[1]), float(np.linalg.norm((tip - mouth)[[0, 2]]))

    def _touching(self) -> list[str]:
        """Names of the obstacles the bar touches now."""
        data, model = self.plant.data, self.plant.model
        touched = set()
        for k in range(data.ncon):
            pair = {int(data.contact[k].geom1), int(data.contact[k].geom2)}
            if self._bar_geom in pair:
                touched |= {model.geom(g).name for g in pair & self._obstacles}
        return sorted(touched)

    def _step(self, command: NDArray[np.float64]) -> Any:
        self._measurement = self.plant.step(command)
        self._episode["commands"].append(command)
        self._record()
        return self._measurement

    def _record(self) -> None:
        """Keep the scene's state every :data:`FRAME_PERIODS` control periods."""
        if (len(self._episode["commands"]) - 1) % FRAME_PERIODS == 0:
            self._episode["states"].append(np.r_[self.plant.data.qpos,
                                                 self.plant.model.body_pos[self._fixture]])

    # ------------------------------------------------------------------------ skills
    def _pickup(self, call: SkillCall) -> StepOutcome:
        bar = call.parameter("item")
        tools = bar.position + GRASPS
        try:
            self.plant.reset(tools)
        except (InvalidInputError, ConvergenceError) as error:
            return StepOutcome("command_refused", (), f"pickup refused: {error}")
        self.plant.place_object("bar", self._episode["bar_start"])
        self._measurement = self.plant.measure()
        self._episode["commands"] = [tools]
        self._episode["states"] = []
        self._record()
        try:
            distances = [self.plant.grasp(name) for name in self.plant.grasp_names]
        except InvalidInputError as error:
            for name in self.plant.grasp_names:
                if self.plant.grasp_closed(name):
                    self.plant.release(name)
            return StepOutcome("grasp_missed", (self.sight("bar", self._true_bar()),),
                               str(error))
        return StepOutcome(None, (), "grasped "
                           f"{np.round(1e3 * np.array(distances), 1).tolist()} mm from the"
                           " grasp points")

    def _carry(self, call: SkillCall) -> StepOutcome:
        fixture = call.parameter("location", 1)
        mouth = self.plant.data.site_xpos[self._mouth_site].copy()
        looked = fixture.position - [0.0, HALF_LENGTH - self.config.insertion.depth, 0.0]
        if np.linalg.norm(looked - mouth) > self.config.look_radius:
            return StepOutcome("skill_failed", (), "no fixture within"
                               f" {self.config.look_radius:g} m of where {fixture.name!r} is")
        seen = self.sight("fixture", mouth).mean
        start = self._measurement.position.mean(axis=0)
        goal = seen + [0.0, HALF_LENGTH + self.config.gap, 0.0]
        self.carry.start(start, goal)
        forces, touched = [self._measurement.force.copy()], []
        try:
            while not self.carry.done:
                measurement = self._step(self.carry.step(self._measurement))
                forces.append(measurement.force.copy())
                touched = touched or self._touching()
        except (InvalidInputError, SafetyError, ConvergenceError) as error:
            return StepOutcome("command_refused", (), f"carry stopped: {error}")
        self.carry.finish(self._measurement)
        internal = internal_force(np.array(forces))
        self._episode["internal"] = internal
        text = (f"internal force RMS {math.sqrt(np.mean(internal**2)):.1f} N,"
                f" peak {np.max(np.abs(internal)):.1f} N")
        if touched:
            self._episode["collided"] = True
            return StepOutcome("collision", (), f"the bar touched {', '.join(touched)}; {text}")
        return StepOutcome(None, (), text)

    def _insert(self, call: SkillCall) -> StepOutcome:
        if self._measurement is None or not any(self._measurement.extra["grasps_closed"]):
            return StepOutcome("skill_failed", (), "the bar is not held")
        data = self.plant.data
        true = data.site_xpos[self._mouth_site] - data.site_xpos[self._tip]
        seen = true + self.rng.normal(0.0, self.config.look_sigma, 3)  # the close look
        shift = np.asarray(self.config.fixture_shift)
        if np.any(shift) and not self._episode["bumped"]:  # once, after the robot looked
            self._set_fixture(self.plant.model.body_pos[self._fixture] + shift)
            self._episode["bumped"] = True
        self._episode["fixture_error"] = float(np.linalg.norm(
            seen - (data.site_xpos[self._mouth_site] - data.site_xpos[self._tip])))
        target = self._measurement.position + seen
        try:
            log = insert(_Recorder(self), self._measurement, self.gains, target)
        except (InvalidInputError, SafetyError, ConvergenceError) as error:
            return StepOutcome("command_refused", (), f"insertion stopped: {error}")
        self._episode["insertion"] = log
        text = f"{log.message}; peak axial force {log.peak_axial:.1f} N"
        return StepOutcome(None if log.outcome == "inserted" else "jammed", (), text)

    def _release(self, call: SkillCall) -> StepOutcome:
        held = [name for name in self.plant.grasp_names if self.plant.grasp_closed(name)]
        if len(held) < len(self.plant.grasp_names):
            return StepOutcome("dropped", (self.sight("bar", self._true_bar()),),
                               f"the bar is held by {len(held)} of the"
                               f" {len(self.plant.grasp_names)} grasps")
        for name in held:
            self.plant.release(name)
        hold = self._measurement.extra["target_3d"].copy()
        for _ in range(int(round(self.config.settle_s / self.plant.dt))):
            self._step(hold)
        depth, lateral = self._bar_end()
        seen = self.sight("bar", self._true_bar())
        if depth < self.config.min_depth or lateral > CLEARANCE + 0.002:
            return StepOutcome("dropped", (seen,), f"the bar's end is {1e3 * depth:.1f} mm in"
                               f" the socket, {1e3 * lateral:.1f} mm off its axis")
        return StepOutcome(None, (seen,), f"the bar rests {1e3 * depth:.1f} mm in the socket")

    def _true_bar(self) -> NDArray[np.float64]:
        return self.plant.data.xpos[self._bar].copy()

    # ------------------------------------------------------------------------ episodes
    def run_episode(self, goal: str | None = None) -> BarEpisode:
        """One episode towards ``goal`` (default :data:`GOAL`)."""
        bar, mouth = self._place()
        self._set_fixture(mouth)
        self._episode = {"commands": None, "states": [], "internal": np.empty(0),
                         "collided": False,
                         "insertion": None, "fixture_error": math.nan, "bumped": False,
                         "bar_start": bar}
        self._measurement = None
        result = self.executive.run(GOAL if goal is None else goal,
                                    [self.sight("bar", bar)], self.rng)
        e = self._episode
        depth, lateral = self._bar_end() if e["commands"] is not None else (math.nan, math.nan)
        success = (result.status == "success" and depth >= self.config.min_depth
                   and lateral <= CLEARANCE + 0.002)
        internal, log = e["internal"], e["insertion"]
        return BarEpisode(
            result, bool(success), depth, lateral,
            float(np.sqrt(np.mean(internal**2))) if internal.size else math.nan,
            float(np.max(np.abs(internal))) if internal.size else math.nan,
            log.peak_axial if log is not None else math.nan,
            tuple(float(v) for v in log.correction) if log is not None else (0.0, 0.0),
            e["fixture_error"], e["collided"], internal,
            None if e["commands"] is None else np.array(e["commands"]),
            np.array(e["states"]).reshape(len(e["states"]), -1), bar, mouth)


def restore(plant: MujocoPlant, state: NDArray[np.float64]) -> None:
    """Put ``plant`` (of the ``bar`` scene) in a state of :attr:`BarEpisode.states`
    (kinematics only), e.g. to draw it."""
    model = plant.model
    state = check_array("state", state, shape=(model.nq + 3,))
    plant.data.qpos[:] = state[:model.nq]
    model.body_pos[model.body("fixture").id] = state[model.nq:model.nq + 3]
    mujoco.mj_forward(model, plant.data)


class _Recorder:
    """The plant as the insertion sees it, every command recorded for the replay."""

    def __init__(self, episodes: BarEpisodes) -> None:
        self._episodes = episodes
        self.dt = episodes.plant.dt

    def step(self, command: NDArray[np.float64]) -> Any:
        return self._episodes._step(command)

