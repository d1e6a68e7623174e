"""robosuite's two-arm tasks (TwoArmLift, TwoArmPegInHole, TwoArmHandover) as comotion plants.

:class:`RobosuitePlant` runs a robosuite environment behind the :class:`comotion.sim.PosePlant`
contract: absolute tool-pose commands for robosuite's operational-space controller, tool poses
and gravity-tared wrist wrenches measured, grippers opened and closed by :meth:`~RobosuitePlant.
grip`, the task's objects, reward and success in every measurement's ``extra``. robosuite is
imported when a plant is made, not with this package: it lives in a venv of its own
(``.venv-robosuite``, docs/robosuite.md); without it the plant raises
:class:`RobosuiteUnavailableError` saying how to get it.
"""

from ._plant import (
    CONFIGURATIONS,
    ROBOTS,
    TASKS,
    UNAVAILABLE_MESSAGE,
    RobosuitePlant,
    RobosuiteUnavailableError,
    robosuite_available,
)

__all__ = ["CONFIGURATIONS", "ROBOTS", "TASKS", "UNAVAILABLE_MESSAGE", "RobosuitePlant",
           "RobosuiteUnavailableError", "robosuite_available"]
