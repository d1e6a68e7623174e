"""Cooperative skills on robosuite's two-arm tasks, their scores and the dispatch by task.

:data:`SKILLS` maps each robosuite task name to its skill factory (TwoArmLift:
:class:`LiftSkill`, TwoArmPegInHole: :class:`PegInHoleSkill`, TwoArmHandover:
:class:`HandoverSkill`); :func:`run_episodes` runs a skill for a number of seeded episodes on a
:class:`comotion.sim.robosuite.RobosuitePlant` and scores them (:func:`score_episode`: success,
reward, internal force, tilt, relative-pose error; :func:`learning_curve` per run). The
peg-in-hole skill checks its depth and searches for the hole when the peg lands on the plate
(:class:`HoleSearch`, :func:`spiral_offsets`, :func:`line_of_action`). The shared
parts (:class:`DemonstratedMove`, :class:`PhaseSequencer`, :class:`ObjectFrame`) build further
skills; :func:`measure_gripper` measures a gripper's pads in the live model and
:func:`choose_grasp` picks the part of an object it can hold; :func:`clearance_height` how
high its open fingers must pass over an object, :class:`TrackingCorrection` cancels a
controller's steady tracking error in free motion. Nothing here imports
robosuite: the plant does, when it is made.
"""

from ._contact import HeldObjectWrenches, contact_wrench, line_of_action
from ._dispatch import LEARNERS, SKILLS, EpisodeSkill, SkillConfig, make_skill
from ._grippers import (
    GraspChoice,
    GraspGeometryError,
    GraspPart,
    GripperGeometry,
    choose_grasp,
    clearance_height,
    hammer_handle_part,
    measure_gripper,
    object_boxes,
    pad_gap,
    pot_handle_parts,
)
from ._handover import HandoverParameters, HandoverSkill, handover_skill
from ._hole_search import HoleSearch, spiral_offsets
from ._lift import LiftParameters, LiftSkill, PlacementFit, lift_skill
from ._media import EpisodeFilm, write_run
from ._peg_in_hole import (
    PegInHoleParameters,
    PegInHoleSkill,
    UnreachableGoalError,
    check_reachable,
    peg_in_hole_skill,
)
from ._run import RunResult, run_episodes
from ._scoring import (
    EpisodeScore,
    EpisodeTrace,
    LearningCurve,
    internal_force,
    learning_curve,
    relative_pose_error,
    score_episode,
    tilt_deg,
)
from ._skills import (
    DemonstratedMove,
    ObjectFrame,
    Phase,
    PhaseSequencer,
    minimum_jerk,
    pose_measurement,
)
from ._tracking import TrackingCorrection

__all__ = [
    "LEARNERS",
    "SKILLS",
    "DemonstratedMove",
    "EpisodeFilm",
    "EpisodeScore",
    "EpisodeSkill",
    "EpisodeTrace",
    "GraspChoice",
    "GraspGeometryError",
    "GraspPart",
    "GripperGeometry",
    "HandoverParameters",
    "HandoverSkill",
    "HeldObjectWrenches",
    "HoleSearch",
    "LearningCurve",
    "LiftParameters",
    "LiftSkill",
    "ObjectFrame",
    "PegInHoleParameters",
    "PegInHoleSkill",
    "Phase",
    "PhaseSequencer",
    "PlacementFit",
    "RunResult",
    "SkillConfig",
    "TrackingCorrection",
    "UnreachableGoalError",
    "check_reachable",
    "choose_grasp",
    "clearance_height",
    "contact_wrench",
    "hammer_handle_part",
    "handover_skill",
    "internal_force",
    "learning_curve",
    "lift_skill",
    "line_of_action",
    "make_skill",
    "measure_gripper",
    "minimum_jerk",
    "object_boxes",
    "pad_gap",
    "peg_in_hole_skill",
    "pose_measurement",
    "pot_handle_parts",
    "relative_pose_error",
    "run_episodes",
    "score_episode",
    "spiral_offsets",
    "tilt_deg",
    "write_run",
]
