"""Dynamic movement primitives: the phase-based DMP (G1), its full-pose form (Ude et al. 2014)
and the time-based DMP (K1).

The API follows movement_primitives: ``DMP(n_dims, execution_time, dt, n_weights_per_dim)``,
``imitate(T, Y)``, ``configure(...)``, ``reset()``, ``step(last_y, last_yd, coupling_term)``
returning ``(y, yd)``, ``open_loop()`` returning ``(T, Y)``.

One contract for every DMP class: ``execution_time_`` (s) and ``dt_`` (s) are settable
properties over the compiled state that take effect at the next step; ``n_steps`` is the number
of control periods of one ``open_loop``; ``configure`` is keyword-only and never resets the
current state, ``reset()`` does. The compiled kernels are public in :mod:`comotion.dmp.kernels`
for code that composes a DMP step.

Integration is stable for any control period: unless ``int_dt`` is given, each period is split
into the fewest sub-steps that stay ``STABILITY_MARGIN`` below :func:`stable_step_bound` (the
derivation is in that function's module), recomputed when ``dt_`` or ``execution_time_``
change; an explicit ``int_dt`` at or above the bound is refused, and so is
``dt >= execution_time``.

A rollout has at most ``MAX_STEPS`` (10^6) control periods and ``MAX_INTEGRATION_STEPS``
(10^8) integration sub-steps: ``execution_time / dt`` (and ``run_t / dt``) beyond them is
refused with one error by the constructor, ``from_dict``, ``configure``, ``imitate``, the
``dt_`` setter and ``open_loop``, before anything is allocated.

A skill moved to a new start and goal: ``configure`` keeps the forcing term as learned (G1's
form, the reproductions' default); :func:`retarget` scales it per DOF as Ijspeert et al. (2013)
do, so the movement keeps its shape, and :func:`transform` moves a whole skill into another
frame. ``imitate(..., end_at_goal=True)`` fits the weights so that the rollout ends on the goal
at the execution time, for the demonstration's start and goal and (by linearity) any other.
"""

from . import kernels
from ._basis import (
    MAX_ALPHA_X,
    check_alpha_x,
    exponential_phase_basis,
    fit_weights,
    fit_weights_ending_at,
    normalized_rbf,
)
from ._cartesian import CartesianDMP, check_pose
from ._common import MAX_INTEGRATION_STEPS, MAX_STEPS
from ._coupling import CouplingTerm
from ._dmp import DMP
from ._retarget import FORCING_SCALINGS, forcing_scales, retarget, transform
from ._stability import INTEGRATORS, STABILITY_MARGIN, plan_sub_steps, stable_step_bound
from ._time_dmp import TimeDMP, sigmoid_phase
from ._trajectories import minimum_jerk, sample_times

__all__ = [
    "DMP",
    "FORCING_SCALINGS",
    "INTEGRATORS",
    "MAX_ALPHA_X",
    "MAX_INTEGRATION_STEPS",
    "MAX_STEPS",
    "STABILITY_MARGIN",
    "CartesianDMP",
    "CouplingTerm",
    "TimeDMP",
    "check_alpha_x",
    "check_pose",
    "exponential_phase_basis",
    "fit_weights",
    "fit_weights_ending_at",
    "forcing_scales",
    "kernels",
    "minimum_jerk",
    "normalized_rbf",
    "plan_sub_steps",
    "retarget",
    "sample_times",
    "sigmoid_phase",
    "stable_step_bound",
    "transform",
]
