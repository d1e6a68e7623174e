"""Shared pieces of the adversarial robot-loop tests: a recording plant and trace measures."""

from __future__ import annotations

import numpy as np

from comotion.sim import Measurement
from comotion.sim.mujoco import MujocoPlant


class Forwarding:
    """A wrapper around a MuJoCo plant, as a user writes one (no ``workspace`` forwarded)."""

    def __init__(self, plant: MujocoPlant) -> None:
        self.plant = plant
        self.dt, self.n_agents, self.n_dims = plant.dt, plant.n_agents, plant.n_dims

    def reset(self, position: np.ndarray) -> Measurement:
        return self.plant.reset(position)

    def step(self, command: np.ndarray) -> Measurement:
        return self.plant.step(command)


class RecordingPlant:
    """Forwards to a MuJoCo plant and records every target the server applied (and refusals)."""

    def __init__(self, plant: MujocoPlant) -> None:
        self.plant = plant
        self.dt, self.n_agents, self.n_dims = plant.dt, plant.n_agents, plant.n_dims
        self.workspace = plant.workspace
        self.applied: list[np.ndarray] = []
        self.refused: list[np.ndarray] = []

    def check_command(self, command: np.ndarray) -> np.ndarray:
        return self.plant.check_command(command)

    def reset(self, position: np.ndarray) -> Measurement:
        measurement = self.plant.reset(position)
        self.applied = [np.array(measurement.position)]
        return measurement

    def step(self, command: np.ndarray) -> Measurement:
        try:
            measurement = self.plant.step(command)
        except Exception:
            self.refused.append(np.array(command, dtype=float))
            raise
        self.applied.append(np.array(command, dtype=float))
        return measurement


def accelerations(applied: list[np.ndarray], dt: float) -> np.ndarray:
    """Norms of the second differences of an applied target trace (periods, agents), m/s^2."""
    trace = np.array(applied)
    velocity = np.diff(trace, axis=0) / dt
    return np.linalg.norm(np.diff(velocity, axis=0), axis=-1) / dt
