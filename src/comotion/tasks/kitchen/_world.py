"""The cooperative kitchen task end to end: the skills of the central executive in the kitchen.

This module composes sim, gaze and science: the executive core (:mod:`comotion.task`) knows no
kitchen and calls the skills below through the kitchen's action table.

The kitchen (scene file ``kitchen``) has a table in front of two LWR arms, a fridge with three
shelves to the front right, Table I objects (milk, juice, cup) and a tray with two handles. The
robot's active stereo head is the kinematic head-eye model of V (:class:`comotion.gaze.HeadEye`,
neck at :data:`NECK`, axes of the world frame); every sighting goes through the stereo localiser
(the head fixates the true point, joint and pixel noise, triangulation with its covariance), so
the memory holds what the head saw, never the true poses.

What an episode does (:class:`KitchenEpisodes`):

1. Before the first episode, exploration episodes move each object between random poses in the
   fridge and on the table, and lift the tray and put it back at its place on the table (it
   lives there: the carry starts from its handles); each pickup and putdown is a stereo sighting
   stored in the object-location memory, which grounds ``fridge`` and ``table``. The tray is
   kitchenware in the kitchen's ontology (:func:`kitchen_ontology`) but has no row in Table I:
   its observations shape the table cluster (its plate stands 5 cm above the other objects'
   centres) without an opinion on what the cluster is. Without them the table cluster's height
   spread was the stereo noise of objects all centred at 0.75 m, and a tray sighting at 0.80 m
   fell outside it often enough to refuse an episode in 20.
2. Each episode starts with the person taking the milk out of the fridge onto the table; the
   head glances over the scene (one stereo sighting per object) and the executive is given the
   goal ``(at milk fridge) (has partner tray)``. With probability ``move_probability`` (or when
   forced) the person moves the milk again after that glance, so the pickup finds nothing at the
   commanded position: the skill re-localises the milk (``object_not_found`` with the new
   sighting) and the executive re-plans.
3. ``pickup milk``: the head fixates the object (a fused stereo sighting) and the robot's right
   arm sends its tool onto that estimate in the MuJoCo scene ``kitchen-hand``
   (:class:`~comotion.tasks.kitchen.KitchenHand`: the platform drives up to the table, the milk
   stands at its TRUE pose, the tool approaches horizontally); the grasp closes
   (:meth:`~comotion.sim.mujoco.MujocoPlant.grasp`) only if the TRUE distance of the tool tip
   from the milk's centre is within ``grasp_tolerance``, else the step fails with
   ``grasp_missed``. ``putdown milk fridge``: the target is drawn from the grounded cluster by
   the executive; the platform drives up to it, the arm carries the milk in above the target,
   lowers it until the support takes its weight, releases it, and the milk's TRUE resting pose
   is where physics leaves it (a target over no shelf lets it fall, and the episode fails as
   misplaced); the head sees it there.
4. ``pickup tray``: both hands approach the two handles under gaze selection with task acuity
   (V4's kinematic simulation, :func:`comotion.sim.gaze_scene.run_pouring_trial`, its 3-DOF
   arms placed at the LWR shoulders and the handles as its two targets); it succeeds only if
   both TRUE grasp errors are within its grasp tolerance. Then the tray is attached by the
   scene's grasp welds: the approach is kinematic, and the MuJoCo carry starts from the grasp
   (the plant's reset seats the tray in the tools and the welds hold it from then on).
5. ``handover tray partner``: robot and person carry the tray together in MuJoCo. Each arm runs
   a cooperative DMP coupled to its wrist force in x, y, with the coupling term F_c learned by
   G's ILC across episodes (one ILC epoch per episode); with ``carry_learner = "hebbian"`` the
   robot is instead K's interactive agent on the net x-y wrist force, learning its interaction
   weights by the Hebbian rule (the kitchen's carry module, where its gains ``hebbian_mass``
   and ``hebbian_rate`` are chosen). The person follows their own path (a lift and a shift
   towards them) with a random offset and timing per episode. The step fails with
   ``force_limit`` when the peak wrist force exceeds ``force_limit``, with
   ``command_refused`` when the plant refuses a command (out of reach, safety limit) and with
   ``learner_diverged`` when K's weights diverge.

Chosen, not given: every geometry number (the scene file), the demonstrated carry (handles
from z = 0.80 m up to 0.95 m and 10 cm towards the person in ``carry_s``), the person's
wanted extra shift (10 cm in x, 8 cm in y), c = 0.1 m/N, c2 = 0.3 s, Q = 0.99, L = 1, the
stereo head's pixel noise (0.5 px) and joint noise (0.1 deg), the fused sighting (up to 16
localisations until the largest standard deviation is <= 20 mm), the grasp tolerance 25 mm
(the hand's own numbers: :class:`~comotion.tasks.kitchen.KitchenHand`), the task acuity 5 mm, up to
5 re-plans, the reach 8 cm (a sighting further than that from the object finds nothing), the
force limit 60 N, and 6 exploration moves per object (pickup and putdown pairs): the smallest
number at which the grounded ``table`` covers at least 99 % of random table placements (over the
explorations of seeds 100-119, 60 stereo sightings each: 3 moves 95.3 %, 4 98.2 %, 5 98.8 %,
6 99.7 %, 8 99.5 %; with fewer, a table cluster of about a dozen members misses the table's
corners and an object seen there is ungrounded). The interaction force is the horizontal (x-y)
wrist force: the tray's weight acts along z and is no interaction.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..._errors import ConvergenceError, InvalidInputError, SafetyError
from ...dmp import minimum_jerk, sample_times
from ...gaze import HeadEye, PinholeCamera, StereoLocaliser
from ...sim.gaze_scene import PouringConfig, run_pouring_trial
from ...sim.mujoco import MujocoPlant, PersonImpedance
from ...spatial import CommonSense, ObjectLocationMemory, Region
from ...task import EpisodeResult, Sighting, SkillCall, StepOutcome
from ...validation import check_choice, check_int, check_number, check_probability
from ._carry import CarryLearner, CarryPath, HebbianCarry, ILCCarry, run_carry
from ._domain import GOAL, kitchen_action_table, kitchen_executive, kitchen_ontology
from ._hand import KitchenHand

__all__ = ["CARRY_LEARNERS", "HANDLES", "KITCHEN_REGIONS", "NECK", "SCENE", "KitchenConfig",
           "KitchenEpisode", "KitchenEpisodes", "uniform_common_sense"]

SCENE = "kitchen"
"""The kitchen's MuJoCo scene (``comotion sim inspect kitchen``)."""

NECK = np.array([0.1, 0.0, 1.35])
"""World position of the head's neck joints (origin of the head-eye model's torso frame), m."""

KITCHEN_REGIONS: Mapping[str, Region] = MappingProxyType({
    "fridge": Region((1.37, 1.73), (-1.08, -0.72), (0.53, 0.88, 1.23)),
    "table": Region((0.65, 1.2), (-0.5, 0.5), (0.75,)),
})
"""Support surfaces of the kitchen scene (object centres), m."""

EXPLORED = MappingProxyType({"beer": 0.8, "juice": 0.8, "milk": 0.7, "bread": 0.1, "cup": 0.1})
"""Table I objects of the scene and the probability that exploration puts each in the fridge."""
HANDLES = np.array([[0.7, 0.4, 0.8], [0.7, -0.4, 0.8]])  # tool positions holding the tray, m
TRAY_ORIGIN = np.array([0.85, 0.0, 0.8])
PERSON_SITE = np.array([0.15, 0.0, 0.0])  # tray frame, m
STRATEGIES = ("acuity", "entropy")
CARRY_LEARNERS = ("ilc", "hebbian")  # G's ILC of F_c, K's Hebbian interaction learning
CONTROL_DT = 0.005  # the MujocoPlant's control period (10 physics steps of 0.5 ms), s
MILK = "milk"  # the object the hand picks and places by physics (scene kitchen-hand)


@dataclass(frozen=True)
class KitchenConfig:
    """Parameters of the kitchen episodes (their meaning and source: the module docstring)."""

    acuity: float = 0.005
    gaze_strategy: str = "acuity"
    learn_coupling: bool = True
    uniform_common_sense: bool = False
    exploration_moves: int = 6
    move_probability: float = 0.25
    carry_s: float = 3.0
    hold_s: float = 0.5
    lift: float = 0.15
    carry_forward: float = 0.10
    person_shift: tuple[float, float] = (0.10, 0.08)
    person_stiffness: float = 150.0
    person_damping: float = 30.0
    person_variability: float = 0.005
    person_timing_jitter: float = 0.1
    c: float = 0.1
    c2: float = 0.3
    q: float = 0.99
    l: float = 1.0
    n_basis: int = 30
    n_weights: int = 30
    pixel_sigma: float = 0.5
    head_joint_sigma: float = math.radians(0.1)
    grasp_tolerance: float = 0.025
    reach: float = 0.08
    force_limit: float = 60.0
    max_replans: int = 5
    sighting_sigma: float = 0.02
    max_looks: int = 16
    carry_learner: str = "ilc"
    hebbian_mass: float = 30.0
    hebbian_rate: float = 1e-5

    def __post_init__(self) -> None:
        check_choice("gaze_strategy", self.gaze_strategy, STRATEGIES)
        check_choice("carry_learner", self.carry_learner, CARRY_LEARNERS)
        check_number("hebbian_rate", self.hebbian_rate, minimum=0.0)
        check_int("exploration_moves", self.exploration_moves, minimum=1)
        check_int("max_looks", self.max_looks, minimum=1)
        check_int("max_replans", self.max_replans, minimum=0)
        check_probability("move_probability", self.move_probability)
        for name in ("acuity", "carry_s", "hold_s", "c", "c2", "l", "pixel_sigma",
                     "grasp_tolerance", "reach", "force_limit", "person_stiffness",
                     "sighting_sigma", "hebbian_mass"):
            check_number(name, getattr(self, name), minimum=0.0, exclusive_minimum=True)


@dataclass(frozen=True, eq=False)
class KitchenEpisode:
    """What one episode measured.

    Attributes
    ----------
    result : EpisodeResult
        The executive's account (status, plan, re-plans, steps, log).
    success : bool
        Status ``success`` and the milk truly inside the fridge region (the true poses judge).
    person_moved : bool
        Whether the person moved the milk after the robot's first glance.
    head_movements : int
        Gaze shifts of the tray approach plus fixations of the milk grasps.
    grasp_errors : tuple of float
        TRUE hand-object error of every grasp attempted, m.
    wrench_rms, wrench_peak : float
        RMS and peak of the horizontal (x-y) wrist force of each arm (RMS over samples and
        both arms) during the carry, N: the
        interaction force the coupling acts on (the tray's weight is along z) (nan when
        no carry ran).
    tray_error : float
        Distance of the tray's far edge from the person's wanted end point, m (nan: no carry).
    milk_position : ndarray, shape (3,)
        True final milk position, m (nan: handed over).
    carry_commands : ndarray, shape (n, 2, 3) or None
        The tools' commanded positions of the last carry, m (row 0: the start), for a replay.
    handle_errors : tuple of float
        TRUE hand-handle errors of the tray grasps (two per attempt), m.
    hand_states : ndarray or None
        States of the scene ``kitchen-hand`` during the episode's milk skills (rows of
        :attr:`KitchenHand.states`, 25 per second of simulated time), for pictures (None: no
        milk skill ran).
    acuity_silenced : tuple of float
        Fraction of the tray approaches' time steps at which the task acuity silenced the hands
        and the handles (saliency 0: uncertainty radius within the acuity), mean over the two
        of each; the only moments at which gaze with task acuity rates gazes differently
        from plain entropy (nan: no tray approach).
    """

    result: EpisodeResult
    success: bool
    person_moved: bool
    head_movements: int
    grasp_errors: tuple[float, ...]
    wrench_rms: float
    wrench_peak: float
    tray_error: float
    milk_position: NDArray[np.float64]
    carry_commands: NDArray[np.float64] | None = None
    handle_errors: tuple[float, ...] = ()
    acuity_silenced: tuple[float, float] = (math.nan, math.nan)
    hand_states: NDArray[np.float64] | None = None


def uniform_common_sense(common_sense: CommonSense) -> CommonSense:
    """``common_sense`` with every object's P_L uniform over the locations (the ablation)."""
    n = len(common_sense.locations)
    table = np.full((len(common_sense.objects), n), 1.0 / n)
    return replace(common_sense, p_l=table, source="uniform P_L (ablation)")


class KitchenEpisodes:
    """Runs seeded kitchen episodes with one memory, one executive and one carry learner.

    Parameters
    ----------
    config : KitchenConfig
    rng : numpy.random.Generator
        Source of every random draw (exploration, sensing, person, targets).
    plant : Plant, optional
        Drives the kitchen scene (a :class:`MujocoPlant` of ``"kitchen"`` with its person, or
        a UDP client of a server running one); by default an in-process MujocoPlant.
    person : PersonImpedance, optional
        The person the plant simulates (needed to draw their per-episode deviation); required
        with ``plant``.
    """

    def __init__(self, config: KitchenConfig, rng: np.random.Generator, *,
                 plant: Any = None, person: PersonImpedance | None = None) -> None:
        if not isinstance(config, KitchenConfig):
            raise InvalidInputError(f"config must be a KitchenConfig, got {type(config).__name__}")
        if not isinstance(rng, np.random.Generator):
            raise InvalidInputError(f"rng must be a numpy.random.Generator, got {type(rng)}")
        if (plant is None) != (person is None):
            raise InvalidInputError("plant and person must be given together")
        self.config, self.rng = config, rng
        self.head = HeadEye()
        self.camera = PinholeCamera()
        self.localiser = StereoLocaliser(self.head, self.camera, config.pixel_sigma,
                                         config.head_joint_sigma)
        self.posture = self.head.neutral.copy()
        self.carry = self._carry_setup()
        if plant is None:
            person = self.make_person(config, rng)
            plant = MujocoPlant(SCENE, person=person)
        if not math.isclose(float(getattr(plant, "dt", CONTROL_DT)), CONTROL_DT):
            raise InvalidInputError(f"plant must run at dt = {CONTROL_DT} s, got {plant.dt}")
        self.plant, self.person = plant, person
        self.hand = KitchenHand()
        self.world = {label: KITCHEN_REGIONS["fridge" if p > 0.5 else "table"].sample(rng)
                      for label, p in EXPLORED.items()}
        self.world["tray"] = TRAY_ORIGIN.copy()
        self.memory = ObjectLocationMemory(ontology=kitchen_ontology())
        self._explore()
        common = CommonSense.table_i()
        if config.uniform_common_sense:
            common = uniform_common_sense(common)
        self.executive = kitchen_executive(
            kitchen_action_table(self._pickup, self._putdown, self._handover), self.memory,
            common, ("fridge", "table"), hands=("arms",), max_replans=config.max_replans)
        self.held: dict[str, str] = {}
        self._episode: dict[str, Any] = {}

    # ------------------------------------------------------------------------ set-up
    @staticmethod
    def make_person(config: KitchenConfig, rng: np.random.Generator) -> PersonImpedance:
        """The person holding the tray's far edge, wanting it shifted towards them."""
        T = sample_times(config.carry_s + config.hold_s, CONTROL_DT)
        far = TRAY_ORIGIN + PERSON_SITE
        s = np.clip(T / config.carry_s, 0.0, 1.0)
        ramp = 10 * s**3 - 15 * s**4 + 6 * s**5
        shift = np.array([config.carry_forward + config.person_shift[0], config.person_shift[1],
                          config.lift])
        return PersonImpedance("tray_person", T, far + np.outer(ramp, shift),
                               stiffness=config.person_stiffness, damping=config.person_damping,
                               variability=config.person_variability,
                               timing_jitter=config.person_timing_jitter, rng=rng)

    def _carry_setup(self) -> CarryLearner:
        """The carry's learner (persistent across episodes) on the demonstrated carry: the
        handles lifted by ``lift`` and moved ``carry_forward`` towards the person."""
        c = self.config
        T = sample_times(c.carry_s + c.hold_s, CONTROL_DT)
        x = minimum_jerk(T, HANDLES[0, 0], HANDLES[0, 0] + c.carry_forward, c.carry_s)
        z = minimum_jerk(T, HANDLES[0, 2], HANDLES[0, 2] + c.lift, c.carry_s)
        positions = np.stack([np.c_[x, np.full_like(T, y), z] for y in HANDLES[:, 1]], axis=1)
        path = CarryPath(T, positions)
        if c.carry_learner == "hebbian":
            return HebbianCarry(path, mass=c.hebbian_mass, learning_rate=c.hebbian_rate,
                                n_weights=c.n_weights, learning=c.learn_coupling,
                                force_limit=c.force_limit)
        return ILCCarry(path, c, n_weights=c.n_weights, n_basis=c.n_basis,
                        learning=c.learn_coupling)

    def _wanted_end(self) -> NDArray[np.float64]:
        """Where the person wants the tray's far edge at the end of the carry, m."""
        c = self.config
        return TRAY_ORIGIN + PERSON_SITE + [c.carry_forward + c.person_shift[0],
                                            c.person_shift[1], c.lift]

    # ------------------------------------------------------------------------ sensing
    def sight(self, label: str) -> Sighting:
        """The head fixates ``label``'s true position and localises it by stereo."""
        return Sighting(label, *self.localise(self.world[label]))

    def localise(self, point: NDArray[np.float64]) -> tuple[NDArray[np.float64],
                                                            NDArray[np.float64]]:
        """Stereo estimate (world frame, m) and covariance (m^2) of a true ``point``.

        The head fixates the point and localises it repeatedly, fusing the estimates in
        information form, until the largest standard deviation (the depth, for stereo) is at
        most ``sighting_sigma`` or ``max_looks`` localisations were made.
        """
        c = self.config
        torso = np.asarray(point, dtype=float) - NECK
        self.posture = self.head.fixate(torso, self.posture)
        information, weighted = np.zeros((3, 3)), np.zeros(3)
        for _ in range(c.max_looks):
            actual = self.posture + self.rng.normal(0.0, c.head_joint_sigma, 6)
            pixels, _, _ = self.localiser.observe(actual, torso)
            noisy = pixels + self.rng.normal(0.0, c.pixel_sigma, (2, 2))
            mean, cov = self.localiser.localise(self.posture, noisy)
            inverse = np.linalg.inv(cov)
            information += inverse
            weighted += inverse @ mean
            fused = np.linalg.inv(information)
            if np.sqrt(np.linalg.eigvalsh(fused)[-1]) <= c.sighting_sigma:
                break
        fused = 0.5 * (fused + fused.T)
        return fused @ weighted + NECK, fused

    def glance(self) -> list[Sighting]:
        """One stereo sighting of every object not held."""
        held = set(self.held.values())
        return [self.sight(label) for label in sorted(self.world) if label not in held]

    def _explore(self) -> None:
        for label, p_fridge in EXPLORED.items():
            for _ in range(self.config.exploration_moves):
                for action in ("pickup", "putdown"):
                    if action == "putdown":
                        place = "fridge" if self.rng.random() < p_fridge else "table"
                        self.world[label] = KITCHEN_REGIONS[place].sample(self.rng)
                    seen = self.sight(label)
                    self.memory.observe(label, action, seen.mean, seen.covariance)
        for action in ("pickup", "putdown"):  # lift the tray once and put it back: one place
            seen = self.sight("tray")
            self.memory.observe("tray", action, seen.mean, seen.covariance)

    # ------------------------------------------------------------------------ skills
    def _pickup(self, call: SkillCall) -> StepOutcome:
        item, hand = call.parameter("item"), call.parameter("hand")
        true = self.world[item.name]
        if np.linalg.norm(item.position - true) > self.config.reach:
            self._episode["head"] += 1
            return StepOutcome("object_not_found", (self.sight(item.name),),
                               "nothing at the commanded position; looked again")
        if item.name == "tray":
            return self._pickup_tray(hand.name)
        if item.name != MILK:
            raise InvalidInputError(f"the kitchen's hand picks up only the {MILK}, not "
                                    f"{item.name!r}")
        # fixate the object, send the tool to the estimate: physics grasps or refuses
        estimate, _ = self.localise(true)
        self._episode["head"] += 2
        picked = self.hand.pick(true, estimate, self.config.grasp_tolerance)
        self._episode["grasps"].append(picked.error)
        text = f"true grasp error {1e3 * picked.error:.1f} mm"
        if not picked.grasped:
            return StepOutcome("grasp_missed", (self.sight(item.name),), text)
        self.held[hand.name] = item.name
        return StepOutcome(None, (), text)

    def _pickup_tray(self, hand: str) -> StepOutcome:
        c = self.config
        torso = HANDLES - NECK
        config = PouringConfig(grasp_tolerance=c.grasp_tolerance,
                               object_x=(torso[0, 0], torso[0, 0]),
                               object_y=(torso[0, 1], torso[0, 1]), table_height=torso[0, 2],
                               shoulder=(0.1, 0.4, -0.25), hand_rest=(0.38, 0.4, -0.4))
        trial = run_pouring_trial(c.acuity, self.rng, config, strategy=c.gaze_strategy)
        self._episode["head"] += trial.head_movements
        errors = [float(e) for e in trial.grasp_errors]
        self._episode["grasps"].extend(errors)
        self._episode["handles"].extend(errors)
        self._episode["silenced"].append(trial.saliency <= 0.0)
        text = f"true grasp errors {np.round(1e3 * np.array(errors), 1).tolist()} mm"
        if not trial.success:
            return StepOutcome("grasp_missed", (self.sight("tray"),), text)
        self.held[hand] = "tray"
        return StepOutcome(None, (), text + "; tray welded to both tools")

    def _putdown(self, call: SkillCall) -> StepOutcome:
        item, place, hand = (call.parameter(k) for k in ("item", "location", "hand"))
        if place.position is None:
            raise InvalidInputError(f"putdown of {item.name!r} needs a target position")
        if not self.hand.holding:
            raise InvalidInputError(f"putdown of {item.name!r}: the hand holds nothing")
        self.held.pop(hand.name, None)
        self.world[item.name] = self.hand.place(place.position)
        self._episode["head"] += 1
        return StepOutcome(None, (self.sight(item.name),))

    def _handover(self, call: SkillCall) -> StepOutcome:
        item, hand = call.parameter("item"), call.parameter("hand")
        if item.name != "tray":
            self.held.pop(hand.name, None)
            del self.world[item.name]
            return StepOutcome(None, (), "handed over")
        try:
            log = run_carry(self.carry, self.plant)
        except (SafetyError, InvalidInputError) as error:  # the plant refused a command
            return StepOutcome("command_refused", (), f"carry stopped: {error}")
        except ConvergenceError as error:  # K's weights diverged (restored, learning stopped)
            return StepOutcome("learner_diverged", (), f"carry stopped: {error}")
        self.held.pop(hand.name, None)
        self._episode["commands"] = log["command"]
        forces = np.linalg.norm(log["force"][:, :, :2], axis=2)
        self._episode["wrench_rms"] = float(np.sqrt(np.mean(forces**2)))
        self._episode["wrench_peak"] = float(np.max(forces))
        far = log["tray"][-1] + PERSON_SITE
        self._episode["tray_error"] = float(np.linalg.norm(far - self._wanted_end()))
        self.world["tray"] = TRAY_ORIGIN.copy()  # the person brings the tray back for the next
        text = (f"RMS wrist force {self._episode['wrench_rms']:.1f} N,"
                f" peak {self._episode['wrench_peak']:.1f} N")
        if self._episode["wrench_peak"] > self.config.force_limit:
            return StepOutcome("force_limit", (), text)
        return StepOutcome(None, (), text)

    # ------------------------------------------------------------------------ episodes
    def run_episode(self, *, move_milk: bool | None = None,
                    goal: str | None = None) -> KitchenEpisode:
        """One episode: the person puts the milk on the table, the robot glances, the executive
        runs ``goal`` (default :data:`GOAL`); ``move_milk`` forces (True) or forbids (False) the
        person's later move. Success: status ``success`` and every ``at`` atom of the goal true
        of the TRUE poses (the object inside that location's region); other atoms (``has``)
        hold by the steps' success."""
        self.world["milk"] = KITCHEN_REGIONS["table"].sample(self.rng)
        seen = self.glance()
        moved = (self.rng.random() < self.config.move_probability if move_milk is None
                 else bool(move_milk))
        if moved:
            self.world["milk"] = self._moved(self.world["milk"])
        self.hand.start_recording()
        self._episode = {"head": len(seen), "grasps": [], "handles": [], "silenced": [],
                         "wrench_rms": math.nan,
                         "wrench_peak": math.nan, "tray_error": math.nan,
                         "commands": None}
        result = self.executive.run(GOAL if goal is None else goal, seen, self.rng)
        truly = all(self._truly_at(fact) for fact in result.goal if fact[0] == "at")
        e = self._episode
        silenced = (math.nan, math.nan)
        if e["silenced"]:
            per_entity = np.concatenate(e["silenced"]).mean(axis=0)  # hands, then handles
            silenced = (float(per_entity[:2].mean()), float(per_entity[2:].mean()))
        return KitchenEpisode(result, result.status == "success" and truly, moved,
                              e["head"], tuple(e["grasps"]), e["wrench_rms"], e["wrench_peak"],
                              e["tray_error"], self.world.get("milk", np.full(3, math.nan)).copy(),
                              e["commands"],
                              tuple(e["handles"]), silenced,
                              np.array(self.hand.states) if self.hand.states else None)

    def grounding_report(self) -> dict[str, Any]:
        """How the executive's grounding relates to the true kitchen (for the ablations), with
        the grasp tolerance (m) and task acuity (m) the experiment's notes compare with.

        ``ambiguous``: the symbols whose cluster common sense does not determine (a tie of the
        assignment, see :func:`comotion.spatial.ground`); ``correct``: every symbol is grounded
        and the mean of each of its clusters lies within 0.3 m of that symbol's true region.
        """
        grounding = self.executive.grounding()
        config = {"grasp_tolerance": self.config.grasp_tolerance, "acuity": self.config.acuity}
        if grounding is None:
            return {"ambiguous": [], "correct": False, **config}
        correct = set(grounding.constants) == set(self.executive.symbols) and all(
            KITCHEN_REGIONS[symbol].contains(grounding.clusters.means[k], 0.3)
            for symbol in grounding.constants for k in grounding.clusters_of(symbol))
        return {"ambiguous": list(grounding.ambiguous), "correct": bool(correct), **config}

    def _truly_at(self, fact: tuple[str, ...]) -> bool:
        """Whether ``(at object location)`` holds of the true world."""
        _, label, location = fact
        return label in self.world and KITCHEN_REGIONS[location].contains(self.world[label])

    def _moved(self, position: NDArray[np.float64]) -> NDArray[np.float64]:
        """A new table pose at least 2 reaches away from ``position``."""
        while True:
            candidate = KITCHEN_REGIONS["table"].sample(self.rng)
            if np.linalg.norm(candidate - position) > 2 * self.config.reach:
                return candidate

