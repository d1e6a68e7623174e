"""Compliant insertion: the bar's end pushed into the fixture's socket under force guidance.

Both tools advance along the bar (-y, into the socket) at ``speed``, slowed as the axial force
grows (the advance stops at ``push_force``: the bar leans on the socket instead of ramming it);
the lateral (x, z) wrist forces, with the bar's weight as read just before the approach tared
out, move the commanded position along them by an admittance (``admittance``, m/(N s)): a bar
end that meets the chamfer is pushed towards the hole's axis by it, and the admittance lets it
go there instead of holding it against the chamfer with the arms' stiffness; the correction is
limited to ``max_correction`` (the chamfer's width and the clearance: beyond it the bar's end
meets the fixture's face, and no lateral force says where the hole is). Before the
approach the tools' measured position error (the bar's weight sags them by a few mm) is
corrected once. The insertion stops when the bar's end is ``depth`` past the mouth (as the
robot's kinematics say: the measured tool positions), jams when the axial force exceeds
``jam_force`` or the advance has made no progress for ``stall_s``, and is given up after
``timeout_s``. Without force guidance (``guided = False``, the ablation) the tools advance at
``speed`` in position control, the arms' impedance their only compliance.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..._errors import InvalidInputError
from ...dmp import minimum_jerk
from ...validation import check_array, check_number

__all__ = ["InsertionGains", "InsertionLog", "insert"]

AXIS = 1
LATERAL = np.array([1.0, 0.0, 1.0])


@dataclass(frozen=True)
class InsertionGains:
    """The insertion's gains and limits (their meaning: the module docstring)."""

    speed: float = 0.02  # m/s
    push_force: float = 10.0  # N
    admittance: float = 0.004  # m/(N s)
    depth: float = 0.04  # m
    jam_force: float = 20.0  # N
    stall_s: float = 1.0  # s
    timeout_s: float = 6.0  # s
    max_correction: float = 0.0125  # m: the chamfer's width and the clearance
    gap: float = 0.015  # m: the bar's end before the mouth when the approach starts
    align_s: float = 0.5  # s
    guided: bool = True

    def __post_init__(self) -> None:
        for name in ("speed", "push_force", "depth", "jam_force", "stall_s", "timeout_s",
                     "max_correction", "gap", "align_s"):
            check_number(name, getattr(self, name), minimum=0.0, exclusive_minimum=True)
        check_number("admittance", self.admittance, minimum=0.0)


@dataclass(frozen=True, eq=False)
class InsertionLog:
    """What an insertion measured.

    Attributes
    ----------
    outcome : str
        ``"inserted"``, ``"jammed"`` (axial force beyond the limit, or no progress) or
        ``"timeout"``.
    message : str
        One line on why it ended.
    axial : ndarray, shape (n,)
        The axial force pushing the bar into the socket at each sample, N.
    lateral : ndarray, shape (n, 2)
        The lateral (x, z) wrist force, tared, at each sample, N.
    correction : ndarray, shape (2,)
        The admittance's lateral correction at the end (x, z), m.
    commands : ndarray, shape (n, 2, 3)
        The tools' commanded positions, m.
    """

    outcome: str
    message: str
    axial: NDArray[np.float64]
    lateral: NDArray[np.float64]
    correction: NDArray[np.float64]
    commands: NDArray[np.float64]

    @property
    def peak_axial(self) -> float:
        """Largest axial force of the insertion, N (0 for none)."""
        return float(np.max(self.axial, initial=0.0))


def insert(plant: Any, measurement: Any, gains: InsertionGains,
           target: NDArray[np.float64]) -> InsertionLog:
    """Insert the held bar from where ``measurement`` (the last one of ``plant``) finds it.

    ``target`` (2, 3), m: where the tools are when the bar's end is at the sighted mouth,
    aligned with the hole. The tools first move (in ``align_s``) to the approach's start,
    ``gains.gap`` before ``target`` along +y, aiming the measured tools rather than the commands
    (the bar's weight sags them); then the approach runs until the tools are ``gains.depth``
    beyond ``target``. A jammed or timed-out insertion backs off to the approach's start.
    """
    if not isinstance(gains, InsertionGains):
        raise InvalidInputError(f"gains must be an InsertionGains, got {type(gains).__name__}")
    target = check_array("target", target, shape=(2, 3))
    dt = float(plant.dt)
    sag = np.asarray(measurement.extra["target_3d"]) - np.asarray(measurement.position)
    start = target + [0.0, gains.gap, 0.0] + sag * LATERAL
    command = np.asarray(measurement.extra["target_3d"], dtype=float)
    commands, measurement = _move(plant, command, start, gains.align_s)
    base = np.asarray(measurement.force).sum(axis=0)
    command = start.copy()
    end = target[:, AXIS] - gains.depth
    axial_log, lateral_log = [], []
    correction = np.zeros(3)
    best, since, outcome = np.inf, 0.0, "timeout"
    message = f"not inserted within {gains.timeout_s:g} s"
    for _ in range(int(round(gains.timeout_s / dt))):
        force = np.asarray(measurement.force).sum(axis=0) - base
        axial = float(force[AXIS])  # the socket pushes the bar back along +y
        axial_log.append(axial)
        lateral_log.append(force[[0, 2]].copy())
        if axial > gains.jam_force:
            outcome = "jammed"
            message = (f"axial force {axial:.1f} N exceeded the jam limit"
                       f" {gains.jam_force:g} N")
            break
        reached = float(np.asarray(measurement.position)[:, AXIS].mean() - end.mean())
        if reached <= 0.0:
            outcome, message = "inserted", f"inserted {1e3 * gains.depth:.0f} mm"
            break
        if reached < best - 1e-4:
            best, since = reached, 0.0
        else:
            since += dt
            if since > gains.stall_s:
                outcome = "jammed"
                message = (f"no progress for {gains.stall_s:g} s at axial force {axial:.1f} N,"
                           f" {1e3 * reached:.1f} mm short")
                break
        advance = gains.speed * dt
        if gains.guided:
            advance *= float(np.clip(1.0 - max(axial, 0.0) / gains.push_force, 0.0, 1.0))
            correction += gains.admittance * dt * force * LATERAL
            correction *= min(1.0, gains.max_correction / max(np.linalg.norm(correction),
                                                               1e-12))
        command[:, AXIS] = np.maximum(command[:, AXIS] - advance, end - 0.005)
        commands.append(command + correction)
        measurement = plant.step(command + correction)
    if outcome != "inserted":
        commands += _move(plant, command + correction, start, gains.align_s)[0]
    return InsertionLog(outcome, message, np.array(axial_log), np.array(lateral_log),
                        correction[[0, 2]].copy(), np.array(commands).reshape(-1, 2, 3))


def _move(plant: Any, source: NDArray[np.float64], destination: NDArray[np.float64],
          duration: float) -> tuple[list[NDArray[np.float64]], Any]:
    """Command the tools from ``source`` to ``destination`` (2, 3), m, along a minimum-jerk
    path of ``duration`` s; the commands given and the last measurement."""
    n = max(1, int(round(duration / float(plant.dt))))
    blend = minimum_jerk(np.arange(n + 1, dtype=np.float64), 0.0, 1.0)[1:]
    commands = [source + b * (destination - source) for b in blend]
    measurement = None
    for command in commands:
        measurement = plant.step(command)
    return commands, measurement
