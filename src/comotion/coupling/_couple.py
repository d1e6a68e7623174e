"""Two agents' skills coupled into one cooperative skill that learns its coupling term."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._errors import InvalidInputError
from ..dmp import DMP, CartesianDMP
from ..validation import check_choice, check_number
from ._cooperative import CooperativeDMP
from ._cooperative_pose import CooperativePoseDMP
from ._encoding import LearnedCouplingTerm
from ._ilc import CouplingILC
from ._pose import WRENCH_DIMS, PoseSpring, relative_pose
from ._sources import MeasuredForce, VirtualSpring

__all__ = ["COUPLINGS", "couple"]

COUPLINGS = ("measured-force", "spring")


def couple(
    left: DMP | CartesianDMP,
    right: DMP | CartesianDMP,
    *,
    coupling: str = "measured-force",
    stiffness: float | None = None,
    rotational_stiffness: float | None = None,
    desired: ArrayLike | None = None,
    c: float = 0.5,
    c2: float = 0.0,
    c_rotation: float = 0.5,
    leader_follower: Sequence[float] = (1.0, 1.0),
    desired_force: ArrayLike | None = None,
    q: float = 0.99,
    l: float = 1.0,
    n_basis: int = 30,
) -> CouplingILC:
    """Couple two agents' skills (G3) and learn the coupling term by ILC (G4).

    Parameters
    ----------
    left, right : DMP or CartesianDMP
        Agent 1 and agent 2: both DMPs of the same DOFs or both CartesianDMPs, with the same
        ``dt_`` and execution time (one phase drives both). Used in place.
    coupling : {"measured-force", "spring"}, default="measured-force"
        Where the coupling force comes from. ``"measured-force"``: the wrist sensors, F = F_1 -
        F_2 (:class:`MeasuredForce`; wrenches for poses); the choice when the arms hold a real
        object (the MuJoCo stick and obstacles scenes, a real robot), as the physics
        experiments do. ``"spring"``: a virtual spring between the measured tool positions
        (:class:`VirtualSpring`; :class:`PoseSpring` for poses), for arms that hold nothing
        or an ideal plant.
    stiffness : float, optional
        N/m. Required for ``"spring"``; for ``"measured-force"`` the object's stiffness, if
        known (then the ILC's stability is predicted; poses: must be None).
    rotational_stiffness : float, optional
        N m/rad of a pose spring (default: ``stiffness`` times 1 m^2).
    desired : array-like, optional
        The spring's desired distance p_1 - p_2 (m; a pose spring's relative pose, 7); default:
        the skills' start (what they hold at the start).
    c, c2, c_rotation, leader_follower, desired_force
        As :class:`CooperativeDMP` (c m/N, c2 s, c_rotation rad/(N m) for poses, l_f1 and
        l_f2, F_d N).
    q, l : float
        ILC filter Q and learning gain L (:class:`CouplingILC`).
    n_basis : int, default=30
        RBFs of the learned term F_c, on the first skill's phase over its execution time.

    Returns
    -------
    CouplingILC
        Save it with :func:`comotion.io.save_skill`; ``comotion skill run`` runs it.
    """
    coupling = check_choice("coupling", coupling, COUPLINGS)
    poses = _check_pair(left, right)
    if stiffness is not None:
        stiffness = check_number("stiffness", stiffness, minimum=0.0, exclusive_minimum=True)
    if coupling == "spring" and stiffness is None:
        raise InvalidInputError("stiffness must be given for a spring coupling, N/m")
    n_dims = WRENCH_DIMS if poses else left.n_dims
    learned = LearnedCouplingTerm(n_dims, n_basis, left.execution_time_, left.alpha_x)
    shared: dict[str, Any] = {"c": c, "c2": c2, "leader_follower": leader_follower,
                              "desired_force": desired_force, "learned": learned}
    if poses:
        coupled: CooperativeDMP = CooperativePoseDMP(
            [left, right], _pose_source(coupling, left, right, stiffness,
                                        rotational_stiffness, desired),
            c_rotation=c_rotation, **shared)
    else:
        if rotational_stiffness is not None:
            raise InvalidInputError("rotational_stiffness is for pose skills (CartesianDMP)")
        if coupling == "spring":
            distance = (left.start_y - right.start_y) if desired is None else desired
            source: Any = VirtualSpring(stiffness, distance)  # type: ignore[arg-type]
        else:
            source = MeasuredForce(2, n_dims, stiffness=stiffness)
        coupled = CooperativeDMP([left, right], source, **shared)
    return CouplingILC(coupled, q=q, l=l)


def _check_pair(left: Any, right: Any) -> bool:
    """Whether the pair are CartesianDMPs (True) or DMPs (False); anything else is refused."""
    kinds = {type(left), type(right)}
    if kinds == {CartesianDMP}:
        return True
    if kinds == {DMP}:
        if left.n_dims != right.n_dims:
            raise InvalidInputError(
                f"left and right must move the same DOFs, got {left.n_dims} and"
                f" {right.n_dims}")
        return False
    raise InvalidInputError(
        "left and right must both be DMPs or both CartesianDMPs, got"
        f" {type(left).__name__} and {type(right).__name__}")


def _pose_source(coupling: str, left: CartesianDMP, right: CartesianDMP,
                 stiffness: float | None, rotational_stiffness: float | None,
                 desired: ArrayLike | None) -> PoseSpring | MeasuredForce:
    if coupling == "measured-force":
        if stiffness is not None or rotational_stiffness is not None:
            raise InvalidInputError(
                "stiffness must be None for measured wrenches of pose skills: no ILC"
                " stability prediction exists for full-pose coupling yet")
        return MeasuredForce(2, WRENCH_DIMS)
    pose = relative_pose(left.start_y, right.start_y) if desired is None else desired
    rotational = float(stiffness) if rotational_stiffness is None else rotational_stiffness
    return PoseSpring(float(stiffness), rotational, np.asarray(pose, dtype=np.float64))
