"""Runs of the robot loop and of K trials, as channel mappings for :func:`write_run_mcap`.

:func:`loop_run` turns a robot loop's log (commands, applied targets, measured states and
wrenches per control period) into a run; :func:`trial_run` does the same for one trial of
:class:`comotion.interaction.CoupledAgents`. Both use the channel layout of
:func:`comotion.data.epochs_run`: ``<name>/<quantity>/agent<i>``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._errors import InvalidInputError
from ..validation import check_array, check_positive
from ._export import _checked_channels

__all__ = ["loop_run", "trial_run"]

Channels = dict[str, tuple[Any, ...]]


def _per_agent(name: str, value: ArrayLike, n_samples: int) -> NDArray[np.float64]:
    array = check_array(name, value, ndim=3)
    if len(array) != n_samples:
        raise InvalidInputError(
            f"{name} must have one row per sample ({n_samples}), got {len(array)}")
    return array


def loop_run(
    T: ArrayLike,
    *,
    command: ArrayLike,
    applied: ArrayLike,
    position: ArrayLike,
    force: ArrayLike,
    pose: ArrayLike | None = None,
    wrench: ArrayLike | None = None,
    flags: ArrayLike | None = None,
    session: ArrayLike | None = None,
    name: str = "robot",
    axes: str | None = None,
) -> Channels:
    """A run of the robot loop's log: one sample per control period.

    Parameters
    ----------
    T : array-like, shape (n,)
        Time of each period since the log started, s (strictly increasing).
    command, applied, position, force : array-like, shape (n, n_agents, n_dims)
        The client's command, the target applied after the safety filter (m), the measured
        tool position (m) and force (N) of each period.
    pose : array-like, shape (n, n_agents, 7), optional
        Measured tool pose x, y, z (m), qw, qx, qy, qz.
    wrench : array-like, shape (n, n_agents, 6), optional
        Measured wrist wrench fx, fy, fz (N), tx, ty, tz (Nm).
    flags : array-like, shape (n,), optional
        The state packet's flags of each period.
    session : array-like, shape (n,), optional
        The number of the reset (epoch) each period belongs to.
    name : str
        Prefix of every channel.
    axes : str, optional
        The commanded axes (e.g. "z", "xyz"), which name the force components (CSV columns
        ``<name>/force/agent<i>.z [N]``); default x, y, z for 3 DOFs, else f0, f1, ...

    Returns
    -------
    dict
        ``<name>/{command,applied,position}/agent<i>`` ("pose" for 3 DOFs, else "array"),
        ``<name>/force/agent<i>`` ("force", its components named by ``axes``),
        ``<name>/pose/agent<i>`` ("pose"), ``<name>/wrench/agent<i>`` ("wrench"),
        ``<name>/flags`` and ``<name>/session`` ("array"), the optional ones when given.
    """
    T = check_array("T", T, ndim=1, min_length=1)
    quantities = {"command": command, "applied": applied, "position": position, "force": force}
    arrays = {key: _per_agent(key, value, len(T)) for key, value in quantities.items()}
    shape = arrays["command"].shape[1:]
    for key, array in arrays.items():
        if array.shape[1:] != shape:
            raise InvalidInputError(
                f"{key} must have shape (n, {shape[0]}, {shape[1]}) like command, got "
                f"{array.shape}")
    run: dict[str, tuple[Any, Any, str]] = {}
    kind = "pose" if shape[1] == 3 else "array"
    if axes is not None and (not isinstance(axes, str) or len(axes) != shape[1]
                             or not set(axes) <= set("xyz")):
        raise InvalidInputError(
            f"axes must name the {shape[1]} commanded axes (letters of 'xyz'), got {axes!r}")
    for key, array in arrays.items():
        for i in range(shape[0]):
            channel = f"{name}/{key}/agent{i + 1}"
            if key == "force":
                run[channel] = ((T, array[:, i], "force") if axes is None
                                else (T, array[:, i], "force", tuple(axes)))
            else:
                run[channel] = (T, array[:, i], kind)
    for key, value, width in (("pose", pose, 7), ("wrench", wrench, 6)):
        if value is None:
            continue
        array = _per_agent(key, value, len(T))
        if array.shape[1:] != (shape[0], width):
            raise InvalidInputError(
                f"{key} must have shape (n, {shape[0]}, {width}), got {array.shape}")
        for i in range(shape[0]):
            run[f"{name}/{key}/agent{i + 1}"] = (T, array[:, i], key)
    for key, value in (("flags", flags), ("session", session)):
        if value is not None:
            column = check_array(key, value, shape=(len(T),))
            run[f"{name}/{key}"] = (T, column[:, np.newaxis], "array")
    return _checked_channels(run)


_TRIAL_PER_AGENT = ("actual", "planned", "spring_force", "u_avoid", "u_interact", "displacement",
                    "force", "weights")
_TRIAL_SCALARS = ("touch", "vision", "eta", "distance")


def trial_run(trial: Any, *, seconds_per_unit: float = 1.0, name: str = "k") -> Channels:
    """A run of one K trial (:class:`comotion.interaction.Trial`).

    Parameters
    ----------
    trial : Trial
        The record of :meth:`CoupledAgents.run_trial`.
    seconds_per_unit : float
        Seconds per unit of ``trial.t`` (the K gains count time in samples: give the sample
        period to play the trial back in real time).
    name : str
        Prefix of every channel.

    Returns
    -------
    dict
        ``<name>/<quantity>/agent<i>`` for actual, planned, spring_force, u_avoid, u_interact,
        displacement, force and weights, and ``<name>/<signal>`` (one column per agent) for
        touch, vision, eta and distance (left out when infinite: no obstacle); all "array"
        (the K paper's units are its own).
    """
    fields = ("t", *_TRIAL_PER_AGENT, *_TRIAL_SCALARS)
    if not all(hasattr(trial, f) for f in fields):
        raise InvalidInputError(f"trial must be a comotion.interaction.Trial, got "
                                f"{type(trial).__name__}")
    scale = check_positive("seconds_per_unit", seconds_per_unit)
    t = check_array("trial.t", trial.t, ndim=1, min_length=1)
    T = (t - t[0]) * scale
    run: dict[str, tuple[Any, Any, str]] = {}
    for key in _TRIAL_PER_AGENT:
        array = check_array(f"trial.{key}", getattr(trial, key), ndim=3)
        for i, agent in enumerate(array):
            run[f"{name}/{key}/agent{i + 1}"] = (T, agent, "array")
    for key in _TRIAL_SCALARS:
        array = check_array(f"trial.{key}", getattr(trial, key), ndim=2, finite=False)
        if key == "distance" and not np.all(np.isfinite(array)):
            continue  # infinite without obstacles: no channel
        run[f"{name}/{key}"] = (T, array.T, "array")
    return _checked_channels(run)
