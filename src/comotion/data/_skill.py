"""From a demonstration file to a DMP: load any supported source, prepare, imitate."""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .._errors import FileFormatError, InvalidInputError
from ..dmp import DMP, CartesianDMP
from ..validation import check_int, check_number
from ._bags import load_bag
from ._demonstration import Demonstration, resample, smooth, trim
from ._tables import load_csv, load_npz

__all__ = ["Imitation", "imitate_demonstration", "imitate_with_report", "is_pose",
           "load_demonstration"]

BAG_SUFFIXES = (".bag", ".db3", ".mcap")


def load_demonstration(
    source: str | os.PathLike[str],
    *,
    topics: Sequence[str] | None = None,
    columns: Sequence[str] | None = None,
    dt: float | None = None,
) -> Demonstration:
    """Load a CSV, NPZ or bag (``.bag``, ``.db3``, ``.mcap`` or a ROS 2 bag folder).

    ``topics`` is required for bags; ``columns`` selects columns of any source.
    """
    path = Path(source)
    if not path.exists():
        raise FileFormatError(f"demonstration {path} does not exist")
    suffix = path.suffix.lower()
    if path.is_dir() or suffix in BAG_SUFFIXES:
        if not topics:
            raise InvalidInputError(f"topics must name at least one topic of the bag {path}")
        demo = load_bag(path, list(topics), dt=dt)
        return demo if columns is None else demo.select(list(columns))
    if topics:
        raise InvalidInputError(f"topics are only for bags, {path} is a {suffix} file")
    if suffix == ".csv":
        return load_csv(path, columns=columns)
    if suffix == ".npz":
        return load_npz(path, columns=columns)
    raise FileFormatError(
        f"demonstration {path} has an unknown format; expected .csv, .npz, .bag, .db3, .mcap or"
        " a ROS 2 bag folder"
    )


@dataclass(frozen=True)
class Imitation:
    """A skill imitated from a demonstration, and what the preparation did to it.

    Attributes
    ----------
    skill : DMP or CartesianDMP
        A CartesianDMP for a pose demonstration, else a DMP of every column.
    demonstration : Demonstration
        The prepared demonstration (resampled, smoothed, trimmed) on the original clock: the
        skill's t = 0 is ``demonstration.T[0]``.
    trimmed_start_s, trimmed_end_s : float
        Rest cut before and after the motion, s (0 without trimming).
    pose : bool
        Whether the demonstration was imitated as a pose (x, y, z, qw, qx, qy, qz).
    """

    skill: DMP | CartesianDMP
    demonstration: Demonstration
    trimmed_start_s: float
    trimmed_end_s: float
    pose: bool

    def message(self) -> str:
        """One line on the trim: how much was cut, and where the skill's t = 0 lies."""
        if self.trimmed_start_s == 0.0 and self.trimmed_end_s == 0.0:
            return "trim: nothing cut, the skill's t = 0 is the demonstration's first sample"
        return (f"trim: cut {self.trimmed_start_s:.3f} s of rest before the motion and"
                f" {self.trimmed_end_s:.3f} s after it; the skill's t = 0 is t ="
                f" {self.trimmed_start_s:.3f} s of the demonstration (--no-trim keeps them)")


def is_pose(columns: Sequence[str]) -> bool:
    """Whether ``columns`` are recognisably one pose: seven names ending in x, y, z, qw, qx, qy,
    qz (``x y z qw qx qy qz``, ``arm/pose.x ... arm/pose.qz``) with one prefix."""
    suffixes = ("x", "y", "z", "qw", "qx", "qy", "qz")
    if len(columns) != len(suffixes) or not all(
            name.endswith(suffix) for name, suffix in zip(columns, suffixes, strict=True)):
        return False
    return len({name[:-len(suffix)] for name, suffix in zip(columns, suffixes,
                                                             strict=True)}) == 1


def imitate_with_report(
    demo: Demonstration,
    *,
    n_weights_per_dim: int = 30,
    dt: float | None = None,
    smoothing: str = "savgol",
    trim_rest: bool = True,
    regularization: float = 1e-6,
    pose: bool | None = None,
    end_at_goal: bool = True,
) -> Imitation:
    """Resample to ``dt`` (default: the median period), smooth, trim and imitate.

    Parameters
    ----------
    demo : Demonstration
    n_weights_per_dim : int, default=30
    dt : float, optional
        Resampling period, s; also the skill's control period.
    smoothing : {"savgol", "butterworth", "none"}, default="savgol"
    trim_rest : bool, default=True
        Cut the rest before and after the motion (:func:`trim`); how much is reported in
        the result (the skill's t = 0 is then later than the demonstration's).
    regularization : float, default=1e-6
    pose : bool, optional
        Imitate as a pose with a :class:`~comotion.dmp.CartesianDMP` (unit quaternions kept
        on one hemisphere): True requires columns x, y, z, qw, qx, qy, qz in that order, False
        imitates every column with a :class:`~comotion.dmp.DMP` (quaternions component-wise).
        Default: a pose when the columns are recognisably one (:func:`is_pose`).
    end_at_goal : bool, default=True
        Fit the weights so that the rollout ends on the goal at the execution time
        (:meth:`comotion.dmp.DMP.imitate`).
    """
    n_weights_per_dim = check_int("n_weights_per_dim", n_weights_per_dim, minimum=1)
    regularization = check_number("regularization", regularization, minimum=0.0)
    recognised = is_pose(demo.columns)
    if pose is None:
        pose = recognised
    elif pose and not recognised:
        raise InvalidInputError(
            "pose demonstrations need the columns x, y, z, qw, qx, qy, qz (one prefix) in that"
            f" order, got {', '.join(demo.columns)}")
    resampled = smooth(resample(demo, dt), smoothing)
    prepared = trim(resampled) if trim_rest else resampled
    period = float(prepared.T[1] - prepared.T[0])
    T = prepared.T - prepared.T[0]
    skill: DMP | CartesianDMP
    if pose:
        skill = CartesianDMP(execution_time=prepared.duration, dt=period,
                             n_weights_per_dim=n_weights_per_dim)
    else:
        skill = DMP(prepared.n_dims, execution_time=prepared.duration, dt=period,
                    n_weights_per_dim=n_weights_per_dim)
    skill.imitate(T, prepared.Y, regularization_coefficient=regularization,
                  end_at_goal=bool(end_at_goal))
    return Imitation(skill, prepared, float(prepared.T[0] - resampled.T[0]),
                     float(resampled.T[-1] - prepared.T[-1]), bool(pose))


def imitate_demonstration(
    demo: Demonstration,
    *,
    n_weights_per_dim: int = 30,
    dt: float | None = None,
    smoothing: str = "savgol",
    trim_rest: bool = True,
    regularization: float = 1e-6,
    pose: bool | None = None,
    end_at_goal: bool = True,
) -> DMP | CartesianDMP:
    """The skill of :func:`imitate_with_report` (same arguments), without the report."""
    return imitate_with_report(demo, n_weights_per_dim=n_weights_per_dim, dt=dt,
                               smoothing=smoothing, trim_rest=trim_rest,
                               regularization=regularization, pose=pose,
                               end_at_goal=end_at_goal).skill
