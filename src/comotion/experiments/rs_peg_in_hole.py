"""RS-two-arm-peg-in-hole: two arms put robosuite's peg through the plate's hole together.

The TwoArmPegInHole skill of :mod:`comotion.tasks.robosuite` (each episode: the peg's and the
hole's poses read, the hole's with a drawn perception error of 1.5 cm and 0.03 rad per axis;
the motion split evenly between the arms; a clearing move, an approach to a stand-off and the
insertion, the insertion a pose DMP coupled through the contact wrenches on peg and plate; then
the depth checked by robosuite's ``t`` on the observed poses, the peg advanced further under a
force limit when short, and the hole searched for across the plate's face when the tip is
blocked on it, :class:`comotion.tasks.robosuite.HoleSearch`) runs for seeded episodes of
robosuite's randomisation (joint noise per episode; the peg's radius, 1.5-3 cm, drawn once
when the plant is made), three variants side by side on
the same seeds: uncoupled (``none``), coupled without learning (``coupled``), coupled with the
coupling term learned by G's ILC (``ilc``); the depth check and search are the same in all
three. A fourth series runs the ILC variant with a second kind of arm beside a Panda. Each
series lists its failed episodes with the phase each stopped in and robosuite's ``t``, ``d``,
``cos`` at its end.

Targets (chosen for this task): with ILC, robosuite's own success (the peg's axis within 6 cm of
the hole's centre, the centre within the peg's length, the axes within 18 degrees) in >= 90 % of
the episodes, with both pairs of arms; the ILC's mean internal-force RMS during the insertion at
most the uncoupled one's.

robosuite lives in ``.venv-robosuite`` (docs/robosuite.md): see
:mod:`comotion.experiments._rs_series` for where the series run.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from . import ExperimentResult, RunContext, register
from ._params import param
from ._rs_series import not_run, reason_not_runnable, run_variants

__all__ = ["RSPegInHoleParams", "run"]

TASK = "TwoArmPegInHole"
SUCCESS_TARGET = 0.9


@dataclass(frozen=True)
class RSPegInHoleParams:
    """Parameters of RS-two-arm-peg-in-hole."""

    episodes: int = param(50, ge=3, le=10000, unit="episodes")
    other_arm_episodes: int = param(50, ge=1, le=10000, unit="episodes")
    robot: str = "Panda"
    other_robot: str = "IIWA"
    configuration: str = "opposed"
    video: bool = True
    workers: int = param(4, ge=1, le=64, unit="processes")


@register(
    "RS-two-arm-peg-in-hole",
    title="robosuite TwoArmPegInHole: cooperative DMPs split the insertion, contact-wrench "
          "coupling learned by ILC",
    source="robosuite TwoArmPegInHole; G cooperative DMPs and coupling ILC",
    params=RSPegInHoleParams(),
    quick=replace(RSPegInHoleParams(), episodes=4, other_arm_episodes=2, video=False,
                  workers=1),
    reported={"success_rate": f">= {SUCCESS_TARGET:.0%} (robosuite's _check_success, ILC)",
              "internal_force": "ILC <= uncoupled + 0.05 N (mean RMS over the episodes)"},
)
def run(params: RSPegInHoleParams, ctx: RunContext) -> ExperimentResult:
    reason = reason_not_runnable()
    if reason is not None:
        return not_run(reason)
    return run_variants(params, ctx, TASK, SUCCESS_TARGET,
                        "Contact force between peg and plate while inserting")
