"""Central-executive benchmarks: the planner call for the kitchen goal, and whole episodes.

- Planner: the executive's call, :meth:`TaskDomain.solve` (a unified-planning problem built
  in code from the domain parsed once, pyperplan engine, weighted A* with h_add, up-pyperplan's
  default), on the problem of "put the food in the fridge" (four food items, two on the table,
  two hands, a person), beside ``comotion.spatial.plan`` (unified-planning parsing the PDDL
  text of domain and problem on every call) and pyperplan called directly on the same domain
  and problem files with the same search, which shows what unified-planning adds.
- Episode: one :meth:`Executive.run` on fake skills (kinematic, no physics) for the same goal,
  without and with one failed grasp (a re-plan), and the grounding alone (mixture reduction
  and symbol assignment), which every episode starts with.
- Kitchen: one whole X-kitchen episode in-process (stereo sightings, the milk's pickup and
  putdown in MuJoCo, gaze-guided tray approach, MuJoCo carry with the person and the ILC
  update), beside the real time of the carried motion
  (the episode is faster than real time when the ratio is above 1).
- Hebbian carry: one carry of K's learner beside one of G's ILC (same plant, person, path).
- Bar: one whole X-bar episode in-process (grasps, the carry over the post with the ILC update,
  the compliant insertion, the release and rest), beside the real time of its simulated motion.
"""

from __future__ import annotations

import logging
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from _timing import median_seconds, row
from comotion.spatial import CommonSense, ObjectLocationMemory, plan
from comotion.task import ActionTable, Sighting, SkillCall, StepOutcome
from comotion.tasks.kitchen import kitchen_action_table, kitchen_domain, kitchen_executive

COV = 1e-4 * np.eye(3)
FRIDGE = np.array([2.45, 0.0, 0.85])
TABLE = np.array([0.0, 0.0, 0.75])
GOAL = "put the food in the fridge"


def explored_memory(seed: int = 0) -> ObjectLocationMemory:
    """Three observations of each of eight objects around its home (fridge or table)."""
    rng = np.random.default_rng(seed)
    memory = ObjectLocationMemory()
    homes = {"beer": FRIDGE, "dough": FRIDGE, "juice": FRIDGE, "milk": FRIDGE,
             "bread": TABLE, "coffee": TABLE, "cup": TABLE, "pot": TABLE}
    for label, home in homes.items():
        for action in ("pickup", "putdown", "putdown"):
            memory.observe(label, action, home + rng.uniform([-0.2, -0.2, 0], [0.2, 0.2, 0]), COV)
    return memory


class FakeSkills:
    """Kinematic skills on a dict of true positions; ``misses`` grasps fail first."""

    def __init__(self, misses: int = 0) -> None:
        self.world = {"milk": TABLE + [0.1, 0.1, 0], "bread": TABLE + [-0.2, 0, 0],
                      "beer": FRIDGE + [0, 0.1, 0], "juice": FRIDGE + [0.1, -0.1, 0],
                      "cup": TABLE + [0.2, -0.1, 0]}
        self.misses = misses

    def pickup(self, call: SkillCall) -> StepOutcome:
        item = call.parameter("item")
        if self.misses:
            self.misses -= 1
            return StepOutcome("grasp_missed", (Sighting(item.name, self.world[item.name], COV),))
        return StepOutcome(sightings=(Sighting(item.name, self.world.pop(item.name), COV),))

    def putdown(self, call: SkillCall) -> StepOutcome:
        item, place = call.parameter("item"), call.parameter("location")
        self.world[item.name] = place.position
        return StepOutcome(sightings=(Sighting(item.name, place.position, COV),))

    def handover(self, call: SkillCall) -> StepOutcome:
        return StepOutcome()

    def table(self) -> ActionTable:
        return kitchen_action_table(self.pickup, self.putdown, self.handover)


def episode_seconds(misses: int, repeat: int) -> float:
    """Median wall time of :meth:`Executive.run` alone, each on a fresh memory and scene."""
    setups = []
    for _ in range(repeat + 1):  # one warm-up
        skills = FakeSkills(misses)
        seen = [Sighting(label, p, COV) for label, p in skills.world.items()]
        executive = kitchen_executive(skills.table(), explored_memory(), CommonSense.table_i())
        setups.append((executive, seen))

    def once() -> None:
        executive, seen = setups.pop()
        result = executive.run(GOAL, seen, np.random.default_rng(0))
        if result.status != "success" or result.replans != misses:
            raise RuntimeError(f"benchmark episode ended {result.status} after {result.replans}")

    return median_seconds(once, repeat=repeat)


KITCHEN_OBJECTS = {"item": ["beer", "bread", "cup", "juice", "milk"],
                   "location": ["fridge", "table"], "hand": ["left", "right"],
                   "person": ["partner"]}
KITCHEN_INIT = {("at", "milk", "table"), ("at", "bread", "table"), ("at", "cup", "table"),
                ("at", "beer", "fridge"), ("at", "juice", "fridge"), ("free", "left"),
                ("free", "right")}
KITCHEN_GOAL = [("at", o, "fridge") for o in ("beer", "bread", "juice", "milk")]


def bench_planner(quick: bool) -> list[dict[str, Any]]:
    from pyperplan.planner import HEURISTICS, SEARCHES, search_plan

    domain = kitchen_domain()
    problem = domain.problem(KITCHEN_OBJECTS, KITCHEN_INIT, KITCHEN_GOAL)
    repeat = 3 if quick else 9

    def ours() -> Any:
        return domain.solve(KITCHEN_OBJECTS, KITCHEN_INIT, KITCHEN_GOAL)

    built = median_seconds(ours, repeat=repeat)
    parsed = median_seconds(lambda: plan(problem, domain.pddl), repeat=repeat)
    steps = len(ours())
    logging.getLogger().setLevel(logging.WARNING)  # pyperplan logs every search at INFO
    with tempfile.TemporaryDirectory() as folder:
        domain_file, problem_file = Path(folder, "domain.pddl"), Path(folder, "problem.pddl")
        domain_file.write_text(domain.pddl)
        problem_file.write_text(problem)

        def direct() -> Any:
            return search_plan(str(domain_file), str(problem_file), SEARCHES["wastar"],
                               HEURISTICS["hadd"])

        peer = median_seconds(direct, repeat=repeat)
        peer_steps = len(direct())
    name = f"plan '{GOAL}' (5 items, 2 hands; {steps} steps)"
    return [
        row(f"{name}, TaskDomain.solve: problem built in code + pyperplan engine", built,
            peer=f"pyperplan direct (files, wastar h_add; {peer_steps} steps)",
            peer_seconds=peer, notes="the executive's planner call"),
        row(f"{name}, spatial.plan: unified-planning parses the PDDL text each call", parsed,
            peer=f"pyperplan direct (files, wastar h_add; {peer_steps} steps)",
            peer_seconds=peer, notes="the text seam; parsing is most of it"),
    ]


def bench_episode(quick: bool) -> list[dict[str, Any]]:
    repeat = 3 if quick else 7
    executive = kitchen_executive(FakeSkills().table(), explored_memory(), CommonSense.table_i())
    grounding = median_seconds(executive.grounding, repeat=repeat)
    clean = episode_seconds(0, repeat)
    replanned = episode_seconds(1, repeat)
    note = ("Executive.run on fake kinematic skills: grounding, goal expansion, planning,"
            " binding, monitoring, memory updates")
    return [
        row(f"executive episode '{GOAL}' on fakes, no failure (1 plan)", clean, notes=note),
        row(f"executive episode '{GOAL}' on fakes, one missed grasp (2 plans)", replanned,
            notes=note),
        row("grounding fridge/table from 48 support observations (part of every episode)",
            grounding,
            notes="runnalls reduction, 0.4 m deviation, opinion pool, assignment + tie check"),
    ]


def bench_kitchen(quick: bool) -> list[dict[str, Any]]:
    from comotion.tasks.kitchen import KitchenConfig, KitchenEpisodes

    config = KitchenConfig(move_probability=0.0)
    runner = KitchenEpisodes(config, np.random.default_rng(0))

    def once() -> None:
        episode = runner.run_episode(move_milk=False)
        if episode.result.status != "success":
            raise RuntimeError(f"benchmark kitchen episode ended {episode.result.status}")

    seconds = median_seconds(once, repeat=2 if quick else 5)
    motion = config.carry_s + config.hold_s
    return [row(f"X-kitchen episode in-process ({GOAL_KITCHEN}; {motion:.1f} s MuJoCo carry)",
                seconds, peer="real time of the carry", peer_seconds=motion,
                notes="stereo sightings, executive, gaze-guided approach, 2 kHz physics, ILC")]


GOAL_KITCHEN = "milk to the fridge, tray to the person"


def bench_hebbian_carry(quick: bool) -> list[dict[str, Any]]:
    """One X-kitchen carry with K's Hebbian learner (the robot one InteractiveAgent), beside
    one with G's ILC on the same plant, person and path (the carry alone: no executive)."""
    from comotion.tasks.kitchen import KitchenConfig, KitchenEpisodes, run_carry

    seconds = {}
    for learner in ("hebbian", "ilc"):
        runner = KitchenEpisodes(KitchenConfig(carry_learner=learner, move_probability=0.0),
                                 np.random.default_rng(0))
        run_carry(runner.carry, runner.plant)  # warm-up: numba kernels, MuJoCo
        seconds[learner] = median_seconds(lambda r=runner: run_carry(r.carry, r.plant),
                                          repeat=3 if quick else 7)
    motion = runner.config.carry_s + runner.config.hold_s
    return [row(f"X-kitchen carry, K's Hebbian learner ({motion:.1f} s MuJoCo carry, in-process)",
                seconds["hebbian"], peer="the same carry with G's ILC (epoch update included)",
                peer_seconds=seconds["ilc"],
                notes="InteractiveAgent.step per sample on the net wrist force, 2 kHz physics")]


def bench_bar(quick: bool) -> list[dict[str, Any]]:
    from comotion.tasks.bar import BarConfig, BarEpisodes

    runner = BarEpisodes(BarConfig(), np.random.default_rng(0))
    motions = []

    def once() -> None:
        episode = runner.run_episode()
        if not episode.success:
            raise RuntimeError(f"benchmark bar episode ended {episode.result.status}")
        motions.append(len(episode.commands) * runner.plant.dt)

    seconds = median_seconds(once, repeat=2 if quick else 5)
    motion = float(np.median(motions))
    return [row(f"X-bar episode in-process ({motion:.1f} s of simulated motion)", seconds,
                peer="real time of its motion", peer_seconds=motion,
                notes="grasps, via-point carry with ILC, compliant insertion, release, 2 kHz")]


def run(quick: bool) -> list[dict[str, Any]]:
    return (bench_planner(quick) + bench_episode(quick) + bench_kitchen(quick) + bench_bar(quick)
            + bench_hebbian_carry(quick))
