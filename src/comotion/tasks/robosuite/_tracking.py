"""An outer tracking loop: the commanded tool positions corrected by the measured error.

robosuite's operational-space controller leaves a steady error between the commanded and the
reached tool position that depends on the arm and its configuration (a Sawyer as arm 1 of
TwoArmLift stops 40-70 mm off its target, a Panda 1-5 mm). :class:`TrackingCorrection` keeps
an offset per arm added to every commanded position; while it integrates, each period adds
``gain`` times the measured error (the uncorrected target minus the reached position) to it,
its length bounded by ``bound_m``, so a steady error goes to zero. It integrates only in free
motion, at a still target and a tool at rest (its positions over the last ``window`` periods
within ``still_m`` of each other: the lag of a moving tool is no steady error, and integrating
it, or the turning points of a tool swinging about its target, would carry the tool past it),
and only while the measured external force on the tool stays below ``contact_n``: once a tool
touches something, what is left of its error is the contact's, not the controller's, and the
offset stays as it is (:meth:`freeze`).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ...plant import Measurement
from ...validation import check_array, check_int, check_number

__all__ = ["TrackingCorrection"]


class TrackingCorrection:
    """Per-arm position offsets that cancel a controller's steady tracking error.

    Parameters
    ----------
    n_agents : int
        The number of arms.
    gain : float
        The share of the measured error added to the offset per period (0 to 1).
    bound_m : float
        The largest length of an arm's offset, m.
    contact_n : float
        An arm stops integrating while the external force on its tool exceeds this, N.
    still_m : float
        An arm integrates only while its tool's positions over the last ``window`` periods
        lie within this of each other (the largest extent of their bounding box), m.
    window : int
        The periods that decide whether a tool is at rest.

    Attributes
    ----------
    offsets : ndarray (n_agents, 3)
        The offsets added to the commanded positions now, m.
    """

    def __init__(self, n_agents: int = 2, gain: float = 0.3, bound_m: float = 0.1,
                 contact_n: float = 2.0, still_m: float = 0.004, window: int = 8) -> None:
        self.gain = check_number("gain", gain, minimum=0.0, maximum=1.0, exclusive_minimum=True)
        self.bound_m = check_number("bound_m", bound_m, minimum=0.0, exclusive_minimum=True)
        self.contact_n = check_number("contact_n", contact_n, minimum=0.0,
                                      exclusive_minimum=True)
        self.still_m = check_number("still_m", still_m, minimum=0.0, exclusive_minimum=True)
        self.window = check_int("window", window, minimum=2)
        self.offsets = np.zeros((check_int("n_agents", n_agents, minimum=1), 3))
        self._frozen = False
        self._recent: deque[NDArray[np.float64]] = deque(maxlen=self.window)
        self._still = np.zeros(len(self.offsets), dtype=bool)

    def freeze(self) -> None:
        """Keep the offsets as they are from now on (the tools are about to touch)."""
        self._frozen = True

    def corrected(self, poses: NDArray[np.float64]) -> NDArray[np.float64]:
        """``poses`` (n_agents, 7) with the offsets added to their positions (a copy)."""
        out = check_array("poses", poses, shape=(len(self.offsets), 7)).copy()
        out[:, :3] += self.offsets
        return out

    def errors(self, poses: NDArray[np.float64], measurement: Measurement
               ) -> NDArray[np.float64]:
        """Each arm's distance from its target position in ``poses`` (n_agents,), m."""
        poses = self._checked_poses(poses)
        return np.linalg.norm(poses[:, :3] - measurement.position, axis=1)

    def _checked_poses(self, poses: NDArray[np.float64]) -> NDArray[np.float64]:
        return check_array("poses", poses, shape=(len(self.offsets), 7))

    def update(self, poses: NDArray[np.float64], measurement: Measurement) -> None:
        """Integrate the error between the targets ``poses`` (n_agents, 7; uncorrected) and
        the reached positions, for the arms in free motion (unless frozen)."""
        poses = self._checked_poses(poses)
        self._recent.append(measurement.position.copy())
        recent = np.array(self._recent)
        spread = np.ptp(recent, axis=0).max(axis=1)
        self._still = (len(recent) == self.window) & (spread < self.still_m)
        if self._frozen:
            return
        free = (np.linalg.norm(measurement.force, axis=1) < self.contact_n) & self._still
        step = self.gain * (poses[:, :3] - measurement.position)
        offsets = self.offsets + np.where(free[:, None], step, 0.0)
        length = np.linalg.norm(offsets, axis=1, keepdims=True)
        self.offsets = offsets * np.minimum(1.0, self.bound_m / np.maximum(length, 1e-12))

    def holding(self, poses: NDArray[np.float64]
                ) -> Callable[[int, Measurement], NDArray[np.float64]]:
        """A phase's command that holds the targets ``poses`` (n_agents, 7), integrating the
        error each period, the correction applied."""
        poses = self._checked_poses(poses)

        def command(_: int, measurement: Measurement) -> NDArray[np.float64]:
            self.update(poses, measurement)
            return self.corrected(poses)
        return command

    def following(self, path: NDArray[np.float64]
                  ) -> Callable[[int, Measurement], NDArray[np.float64]]:
        """A phase's command that steps along ``path`` (n + 1, n_agents, 7; row k + 1 at step
        k) with the offsets as they are (a moving target is not integrated on)."""
        path = check_array("path", path, shape=(None, len(self.offsets), 7))
        self._recent.clear()
        return lambda k, _: self.corrected(path[k + 1])

    def settled(self, poses: NDArray[np.float64], tolerance_m: float
                ) -> Callable[[int, Measurement], bool]:
        """A phase's end test: every arm within ``tolerance_m`` of its target in ``poses`` and
        at rest at the last :meth:`update` (see ``still_m``)."""
        poses = self._checked_poses(poses)
        check_number("tolerance_m", tolerance_m, minimum=0.0, exclusive_minimum=True)
        return lambda _, measurement: bool(np.all(self.errors(poses, measurement) < tolerance_m)
                                           and np.all(self._still))
