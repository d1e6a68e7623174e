"""Coupling terms (G2), cooperative two-agent DMPs (G3) and iterative learning of the coupling
term (G4) of Gams et al. (2014).

* Coupling terms take ``coupling(y, yd) -> (cd, cdd)`` like movement_primitives' and plug into
  :meth:`comotion.dmp.DMP.step`: :class:`RepulsiveLimit` (7-8), :class:`ForceCoupling`
  (6, 9, 11-13) with a :class:`VirtualWall` (10) or measured forces, :class:`ObstacleAvoidance`.
* :class:`CooperativeDMP` couples one DMP to its environment or two DMPs to each other through
  a :class:`VirtualSpring` (15-16) or a :class:`MeasuredForce` (14), with leader/follower
  factors (17-22) and a learned term :class:`LearnedCouplingTerm` (26-29).
* Full-pose skills: :class:`CooperativePoseDMP` couples :class:`comotion.dmp.CartesianDMP` s
  by wrenches (force and torque), e.g. through a virtual 6-D :class:`PoseSpring` on the
  tools' relative pose; :class:`ForceCoupling` takes 6-D wrenches with a separate rotational
  gain.
* :class:`CouplingILC` learns that term epoch by epoch (23-25), either running the epochs
  itself (``learn(plant, epochs=...)``) or fed by your own loop.
* :func:`couple` builds that learner from two agents' skills (``comotion skill couple``):
  measured forces for arms holding a real object, a virtual spring otherwise.

Vocabulary shared with :mod:`comotion.analysis`: the coupling levels are
:data:`COUPLING_LEVELS` = ``("velocity", "acceleration", "both")``; the force gain ``c`` is in
m/N (C = c (F - F_d) + F_c enters ``tau dy/dt = z + C``, z and C in m); the ILC gains are
checked by :func:`comotion.analysis.check_q` (0 < Q <= 1) and
:func:`comotion.analysis.check_l` (L >= 0) and the stable range of L is
:func:`comotion.analysis.ilc_stable_l_range`. The compiled kernels are public in
:mod:`comotion.coupling.kernels`.
"""

from . import kernels
from ._cooperative import CooperativeDMP
from ._cooperative_pose import CooperativePoseDMP
from ._couple import COUPLINGS, couple
from ._encoding import LearnedCouplingTerm
from ._ilc import CouplingILC, ILCStability
from ._obstacle import ObstacleAvoidance
from ._pose import PoseSpring, relative_pose
from ._records import EpochRecord
from ._sources import SPRING_MODES, MeasuredForce, VirtualSpring
from ._terms import COUPLING_LEVELS, ForceCoupling, ForceField, RepulsiveLimit, VirtualWall

__all__ = [
    "COUPLINGS",
    "COUPLING_LEVELS",
    "SPRING_MODES",
    "CooperativeDMP",
    "CooperativePoseDMP",
    "CouplingILC",
    "EpochRecord",
    "ForceCoupling",
    "ForceField",
    "ILCStability",
    "LearnedCouplingTerm",
    "MeasuredForce",
    "ObstacleAvoidance",
    "PoseSpring",
    "RepulsiveLimit",
    "VirtualSpring",
    "VirtualWall",
    "couple",
    "kernels",
    "relative_pose",
]
