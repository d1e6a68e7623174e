"""Finding the hole when the peg's tip lands on the plate, and inserting to a checked depth.

After the coupled insertion the peg-in-hole skill checks the depth by robosuite's own measure
``t`` (the hole's centre along the peg's axis from the peg's centre) on what it observes: the
peg's measured pose and the perceived hole, which moves with the plate's hand. Not deep enough,
it advances further (*deepen*): peg and plate close along the insertion at ``speed``, slowed as
the axial contact force grows and stopped at ``push_n`` (the tip leans on what it meets instead
of ramming it). An advance that makes no progress in ``t`` for ``stall_s`` while the axial force
exceeds ``contact_n`` is blocked: the tip is on the plate's face. Then the search: each try
draws the tip back (``backoff_m``), moves the aim across the plate's face, a further
``backoff_m`` back, to the next offset of
a square spiral whose step is the clearance (the hole's half width less the peg's radius: one
step moves the tip by as much as the hole tolerates) and advances again. Where the blocked
tip's contact pushes (its line of action, from the wrench on the peg) lies off the peg's axis,
the plate is on that side, so the spiral starts on the other. A peg deep enough but crooked
(its axis off the hole's normal) is drawn out behind the face and tried again straight first.
The search ends when an advance reaches the depth, and gives up after ``tries`` tries or
``time_s``, the tip drawn back off the plate. Every phase is named (``search 3 of 24:
insert``) so an episode's last phase says where it stopped.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...plant import Measurement
from ...validation import check_int, check_number
from ._contact import line_of_action
from ._frames import pose_to_frame
from ._skills import (
    DemonstratedMove,
    ObjectFrame,
    Phase,
    PhaseSequencer,
    demo_line,
    follow,
    pose_measurement,
    steps_in,
)

__all__ = ["HoleSearch", "spiral_offsets"]


@dataclass(frozen=True)
class HoleSearch:
    """The depth check and the search for the hole (their meaning: the module docstring).

    Attributes
    ----------
    depth_m : float
        Deep enough: the observed ``t`` at most this, m (robosuite's success allows up to
        0.14 m; the perceived hole's error along the axis is the margin).
    contact_n : float
        Axial force that says the tip presses on the plate, N.
    speed : float
        Closing speed of peg and plate along the insertion while advancing, m/s.
    push_n : float
        Axial force at which the advance stops, N.
    stall_s : float
        Time without 1 mm of progress in ``t`` after which a pressing advance is blocked, s.
    backoff_m : float
        How far the tip is drawn back before each move across the face, m.
    move_s : float
        Duration of each back-off and each move across the face, s.
    tries : int
        Offsets tried before the search gives up (24: the spiral's first two rings, three
        clearances each way).
    time_s : float
        The whole search's time bound, s (no try begins after it).
    centre_fraction : float
        A contact's line of action at least this fraction of the peg's radius off its axis
        says which side the plate is on.
    min_cos : float
        Inserted also needs the peg's axis this close to the hole's normal (the cosine of the
        angle; robosuite's success needs 0.95): a peg forced in crooked is drawn back out and
        inserted again straight.
    """

    depth_m: float = 0.08
    contact_n: float = 3.0
    speed: float = 0.05
    push_n: float = 15.0
    stall_s: float = 0.5
    backoff_m: float = 0.02
    move_s: float = 0.5
    tries: int = 24
    time_s: float = 90.0
    centre_fraction: float = 0.3
    min_cos: float = 0.98

    def __post_init__(self) -> None:
        for name in ("depth_m", "contact_n", "speed", "push_n", "stall_s", "backoff_m",
                     "move_s", "time_s"):
            check_number(name, getattr(self, name), minimum=0.0, exclusive_minimum=True)
        for name in ("centre_fraction", "min_cos"):
            check_number(name, getattr(self, name), minimum=0.0, maximum=1.0)
        check_int("tries", self.tries, minimum=0, maximum=1000)


def spiral_offsets(step: float, n: int, first: NDArray[np.float64] | None = None
                   ) -> NDArray[np.float64]:
    """The first ``n`` offsets (n, 2), m, of a square spiral of ``step`` m around the origin,
    ring by ring, each ring's points in order of their angle from direction ``first`` (2,)
    (default: +x), of two at the same angle the nearer first."""
    step = check_number("step", step, minimum=0.0, exclusive_minimum=True)
    n = check_int("n", n, minimum=0)
    start = 0.0 if first is None else float(np.arctan2(first[1], first[0]))
    points: list[tuple[int, int]] = []
    ring = 0
    while len(points) < n:
        ring += 1
        cells = [(i, j) for i in range(-ring, ring + 1) for j in range(-ring, ring + 1)
                 if max(abs(i), abs(j)) == ring]
        cells.sort(key=lambda c: (abs(_wrapped(np.arctan2(c[1], c[0]) - start)),
                                  np.hypot(*c)))
        points.extend(cells)
    return step * np.array(points[:n], dtype=float).reshape(n, 2)


def _wrapped(angle: float) -> float:
    return float((angle + np.pi) % (2.0 * np.pi) - np.pi)


class HoleSearcher:
    """One episode's depth check and hole search (see the module).

    Parameters
    ----------
    search : HoleSearch
    frame : ObjectFrame
        The insertion frame: x along the insertion, origin at the peg's tool when inserted.
    inserted : ndarray, shape (2, 7)
        The tools' inserted poses in ``frame``.
    centre_in_plate_tool : ndarray, shape (4, 4)
        The perceived hole centre's frame in arm 1's tool frame (z its normal).
    peg_radius, peg_half_length, clearance : float
        The peg's radius and half length and the hole's half width less the radius, m.
    face_m : float
        The separation at which the tip meets the plate's face, m (the peg's half length and
        the plate's half thickness).
    dt : float
        Control period, s.
    reachable : callable, optional
        ``reachable(poses, phase)`` raises when goal poses (2, 7) of the phase named lie
        outside the plant's workspace (the episode ends there); default: no check.
    """

    def __init__(self, search: HoleSearch, frame: ObjectFrame, inserted: NDArray[np.float64],
                 centre_in_plate_tool: NDArray[np.float64], peg_radius: float,
                 peg_half_length: float, clearance: float, face_m: float, dt: float,
                 reachable: Callable[[NDArray[np.float64], str], None] | None = None) -> None:
        self.search = search
        self.frame = frame
        self.inserted = np.array(inserted, dtype=float)
        self.centre = centre_in_plate_tool
        self.peg_radius = peg_radius
        self.peg_half_length = peg_half_length
        self.face_m = face_m
        self.clearance = clearance
        self.dt = dt
        self.reachable = reachable or (lambda poses, phase: None)
        self._move = DemonstratedMove(demo_line(0.05, steps_in(search.move_s, dt) + 1),
                                      search.move_s, dt)
        self.tries_ = 0
        self.outcome_ = "inserted"

    # -- what the skill observes ----------------------------------------------------------------
    def depth(self, m: Measurement) -> float:
        """robosuite's ``t`` on the observed poses: the perceived hole's centre along the peg's
        axis from the peg's centre, m."""
        peg = pose_to_frame(m.extra["objects"]["peg"])
        return float((self._hole(m)[:3, 3] - peg[:3, 3]) @ peg[:3, 2])

    def alignment(self, m: Measurement) -> float:
        """robosuite's ``cos`` on the observed poses: of the angle between the peg's axis and
        the perceived hole's normal."""
        peg = pose_to_frame(m.extra["objects"]["peg"])
        return float(abs(peg[:3, 2] @ self._hole(m)[:3, 2]))

    def _hole(self, m: Measurement) -> NDArray[np.float64]:
        """The perceived hole centre's frame now, carried by arm 1's measured tool."""
        return pose_to_frame(np.concatenate([m.position[1], m.extra["orientation"][1]])
                             ) @ self.centre

    def axial(self, m: Measurement) -> float:
        """The contact force pushing peg and plate apart along the insertion, N."""
        x = self.frame.rotation[:, 0]
        return float((m.force[1] - m.force[0]) @ x / 2.0)

    def separation(self, m: Measurement) -> float:
        """How far peg and plate are apart along the insertion beyond the inserted pose, m."""
        local = self.frame.poses_in(pose_measurement(m).position)
        return float((local[1, 0] - local[0, 0]) - (self.inserted[1, 0] - self.inserted[0, 0]))

    def plate_side(self, m: Measurement) -> NDArray[np.float64] | None:
        """Direction (2,) across the insertion (the frame's y, z) from the peg's axis to where
        the contact pushes on the peg's tip (its line of action met with the tip's plane), or
        None when that is near the axis (or there is no contact)."""
        wrench = np.concatenate([m.force[0], m.extra["torque_3d"][0]])
        line = line_of_action(wrench, m.position[0], min_force=self.search.contact_n)
        if line is None:
            return None
        peg = pose_to_frame(m.extra["objects"]["peg"])
        axis = peg[:3, 2]
        (point, direction), reach = line, float(line[1] @ axis)
        if abs(reach) < 0.5:
            return None  # a force mostly across the peg: not its tip on a face
        tip = point + direction * (self.peg_half_length - (point - peg[:3, 3]) @ axis) / reach
        across = (self.frame.rotation.T @ (tip - peg[:3, 3]))[1:]
        size = float(np.linalg.norm(across))
        if size < self.search.centre_fraction * self.peg_radius:
            return None
        return across / size

    def poses(self, s: float, offset: NDArray[np.float64]) -> NDArray[np.float64]:
        """World tool poses (2, 7) with peg and plate ``s`` m apart beyond inserted along the
        insertion and the peg ``offset`` (2,), m, across it, each arm half of both."""
        local = self.inserted.copy()
        half = np.concatenate([[-s], offset]) / 2.0
        local[0, :3] += half
        local[1, :3] -= half
        return self.frame.poses_out(local)

    # -- the phases ----------------------------------------------------------------------------
    def run(self, sequencer: PhaseSequencer, m: Measurement) -> Measurement:
        """Check the depth; deepen, and search when blocked; ends with the tip in the hole
        (``outcome_`` "inserted", "deepened", "found") or drawn back ("gave up")."""
        p = self.search
        if self.inside(m):
            return m
        m, outcome = self._advance(sequencer, m, "deepen", max(self.separation(m), 0.0),
                                   np.zeros(2))
        if outcome == "in":
            self.outcome_ = "deepened"
            return m
        offsets = spiral_offsets(self.clearance, p.tries, self._away(m))
        if outcome != "blocked":  # in the hole but crooked, or short: first again straight
            offsets = np.vstack([np.zeros((1, 2)), offsets[:-1]])
        start, offset = m.t, np.zeros(2)
        for k, target in enumerate(offsets[:p.tries], 1):
            if m.t - start > p.time_s:
                break
            self.tries_ = k
            name = f"search {k} of {p.tries}"
            m = self._move_to(sequencer, m, f"{name}: back off", self.poses(self._back(m),
                                                                             offset))
            offset = target
            back = self._back(m)
            for goal in (self.poses(back, offset), self.poses(0.0, offset)):
                self.reachable(goal, f"{name}: across")
            m = self._move_to(sequencer, m, f"{name}: across", self.poses(back, offset))
            m, outcome = self._advance(sequencer, m, f"{name}: insert", back, offset)
            if outcome == "in":
                self.outcome_ = "found"
                return m
        self.outcome_ = "gave up"
        return self._move_to(sequencer, m, f"search gave up after {self.tries_} tries",
                             self.poses(self._back(m), offset))

    def inside(self, m: Measurement) -> bool:
        """The peg deep enough and along the hole's normal, as observed."""
        return (self.depth(m) <= self.search.depth_m
                and self.alignment(m) >= self.search.min_cos)

    def _back(self, m: Measurement) -> float:
        """The separation ``backoff_m`` behind the tip's contact or the plate's face."""
        return max(self.separation(m), self.face_m) + self.search.backoff_m

    def _away(self, m: Measurement) -> NDArray[np.float64] | None:
        side = self.plate_side(m)
        return None if side is None else -side

    def _move_to(self, sequencer: PhaseSequencer, m: Measurement, name: str,
                 goal: NDArray[np.float64]) -> Measurement:
        """A demonstrated move of each tool from its last command to ``goal`` (2, 7)."""
        command = np.hstack([m.extra["target_3d"], m.extra["target_orientation"]])
        path = np.stack([self._move.generalise(command[i], goal[i]) for i in range(2)], axis=1)
        return sequencer.run(Phase(name, len(path) - 1, follow(path), held=True), m)

    def _advance(self, sequencer: PhaseSequencer, m: Measurement, name: str, s: float,
                 offset: NDArray[np.float64]) -> tuple[Measurement, str]:
        """Close peg and plate from ``s`` m apart (see the module): ``"in"``, ``"crooked"``
        (deep enough, the axes apart), ``"blocked"`` or ``"short"`` (its time bound)."""
        p = self.search
        state: dict[str, Any] = {"s": s, "best": self.depth(m), "since": 0.0,
                                 "outcome": "short"}

        def command(_: int, now: Measurement) -> NDArray[np.float64]:
            slow = float(np.clip(1.0 - max(self.axial(now), 0.0) / p.push_n, 0.0, 1.0))
            state["s"] = max(state["s"] - p.speed * self.dt * slow, 0.0)
            return self.poses(state["s"], offset)

        def until(_: int, now: Measurement) -> bool:
            depth = self.depth(now)
            if depth <= p.depth_m and state["s"] <= 0.0:
                state["outcome"] = "in" if self.alignment(now) >= p.min_cos else "crooked"
                return True
            if depth < state["best"] - 1e-3:
                state["best"], state["since"] = depth, 0.0
                return False
            state["since"] += self.dt
            if state["since"] > p.stall_s and self.axial(now) > p.contact_n:
                state["outcome"] = "blocked"
                return True
            return False

        bound = steps_in(s / p.speed + 2.0 * p.stall_s + 1.0, self.dt)
        m = sequencer.run(Phase(name, bound, command, held=True, until=until), m)
        return m, str(state["outcome"])
