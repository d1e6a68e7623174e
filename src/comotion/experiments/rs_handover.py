"""RS-two-arm-handover: one arm picks robosuite's hammer up and hands it to the other.

The TwoArmHandover skill of :mod:`comotion.tasks.robosuite` (a phase sequence: arm 0 reaches
the handle by the head and grasps it, lifts the hammer, turns its free end towards arm 1 in
place and carries it to the meeting point, arm 1 comes in end on and grasps (each grasp from
the arm's measured gripper, the pads' midpoint on the handle's axis), both hold it coupled
through the horizontal wrist forces, arm 0 lets go and backs off; a grasp robosuite's grasp
check finds failed is let go of and tried again, up to three times per arm, and each failed
episode's row names the phase it stopped in) runs for seeded episodes of robosuite's
randomisation (hammer placement and yaw, handle 10-25 cm long), three variants side by side
on the same seeds: uncoupled (``none``), coupled without learning (``coupled``), coupled with
the coupling term learned by G's ILC (``ilc``). A fourth series runs the ILC variant with a
second kind of arm beside a Panda.

Targets (chosen for this task): with ILC, robosuite's own success (arm 1 alone holds the
handle, the hammer above 10 cm) in >= 90 % of the episodes, with both pairs of arms; the ILC's
mean internal-force RMS during the double hold at most the uncoupled one's.

robosuite lives in ``.venv-robosuite`` (docs/robosuite.md): see
:mod:`comotion.experiments._rs_series` for where the series run.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from . import ExperimentResult, RunContext, register
from ._params import param
from ._rs_series import not_run, reason_not_runnable, run_variants
from .rs_peg_in_hole import SUCCESS_TARGET

__all__ = ["RSHandoverParams", "run"]

TASK = "TwoArmHandover"


@dataclass(frozen=True)
class RSHandoverParams:
    """Parameters of RS-two-arm-handover."""

    episodes: int = param(50, ge=3, le=10000, unit="episodes")
    other_arm_episodes: int = param(50, ge=1, le=10000, unit="episodes")
    robot: str = "Panda"
    other_robot: str = "IIWA"
    configuration: str = "opposed"
    video: bool = True
    workers: int = param(4, ge=1, le=64, unit="processes")


@register(
    "RS-two-arm-handover",
    title="robosuite TwoArmHandover: reach, grasp, lift, meet, grasp, release; the squeeze "
          "through the hammer coupled and learned by ILC",
    source="robosuite TwoArmHandover; G coupling ILC",
    params=RSHandoverParams(),
    quick=replace(RSHandoverParams(), episodes=3, other_arm_episodes=2, video=False,
                  workers=1),
    reported={"success_rate": f">= {SUCCESS_TARGET:.0%} (robosuite's _check_success, ILC)",
              "internal_force": "ILC <= uncoupled + 0.05 N (mean RMS over the episodes)"},
)
def run(params: RSHandoverParams, ctx: RunContext) -> ExperimentResult:
    reason = reason_not_runnable()
    if reason is not None:
        return not_run(reason)
    return run_variants(params, ctx, TASK, SUCCESS_TARGET,
                        "Squeeze through the hammer while both arms hold it")
