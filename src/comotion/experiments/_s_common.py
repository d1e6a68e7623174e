"""Shared parts of the S experiments: exploring the simulated kitchen and grounding its symbols."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..spatial import (
    CommonSense,
    Grounding,
    ObjectLocationMemory,
    Observation,
    ground,
    simulate_exploration,
)
from ._params import param

__all__ = ["ExplorationParams", "explore", "ground_kitchen", "plot_grounding"]

@dataclass(frozen=True)
class ExplorationParams:
    """Parameters of S-fig6-7 and S-plan (shared exploration part).

    Their meaning and source are in the module docstring.
    """

    objects: list[str] = param(["beer", "bread", "coffee", "cup", "dough", "juice", "milk", "pot"])
    fridge_objects: list[str] = param(["beer", "dough", "juice", "milk"])
    p_home: float = param(0.8, ge=0.0, le=1.0, unit="1")
    n_moves: int = param(3, ge=1, le=1000, unit="moves")
    noise_m: float = param(0.01, ge=0.0, le=1.0, unit="m")
    gamma: float = param(1.0, gt=0.0, le=1000.0, unit="1")
    w_prune: float = param(0.001, ge=0.0, le=1.0, unit="1")
    d_min: float = param(1.0, ge=0.0, le=1000.0, unit="1")
    method: str = "runnalls"
    max_deviation_mm: float = param(400.0, gt=0.0, le=10000.0, unit="mm")


def placement(params: ExplorationParams, p_home: float) -> dict[str, float]:
    """P(fridge) of each object: ``p_home`` for fridge objects, ``1 - p_home`` for the rest."""
    return {o: (p_home if o in params.fridge_objects else 1.0 - p_home)
            for o in params.objects}


def explore(params: ExplorationParams, rng: np.random.Generator, p_home: float | None = None
            ) -> tuple[ObjectLocationMemory, list[Observation], dict[str, np.ndarray]]:
    """Simulated exploration stored in an object-location memory."""
    p = params.p_home if p_home is None else p_home
    observations, final = simulate_exploration(
        params.objects, rng, p_fridge=placement(params, p), n_moves=params.n_moves,
        noise_m=params.noise_m)
    memory = ObjectLocationMemory(params.gamma, params.w_prune, params.d_min)
    for ob in observations:
        memory.observe(ob.label, ob.action, ob.mean, ob.covariance)
    return memory, observations, final


def ground_kitchen(memory: ObjectLocationMemory, params: ExplorationParams,
                   method: str | None = None) -> Grounding:
    """Ground ``fridge`` and ``table`` in the support locations of every object (Table I)."""
    explored = memory.query("object")
    return ground(explored, CommonSense.table_i(), ("fridge", "table"),
                  method=method or params.method,
                  max_deviation=params.max_deviation_mm / 1000.0)


def plot_grounding(grounding: Grounding, title: str) -> Any:
    """Top view (x-y, m) of the explored locations, their clusters and P(fridge | cluster)."""
    from ._plotting import new_figure

    fig, axes = new_figure(1, 1, height_per_row=3.6)
    ax = axes[0, 0]
    clusters = grounding.clusters
    means = clusters.means
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    for k, members in enumerate(clusters.members):
        colour = colours[k % len(colours)]
        for m in members:
            label = grounding.labels[m]
            ax.text(*_member_xy(grounding, m), label[:2], color=colour, fontsize=7,
                    ha="center", va="center")
        _ellipse(ax, means[k, :2], clusters.covariances[k, :2, :2], colour)
        names = [s for s, c in grounding.constants.items() if c == k]
        name = f"{names[0]} cluster" if names else f"O{k + 1}"
        ax.annotate(f"{name}: P(fridge)={grounding.probability('fridge', k):.2f}",
                    means[k, :2], xytext=(0, 60), textcoords="offset points", ha="center",
                    color=colour, fontsize=8)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title, fontsize=9)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(-1.0, 3.2)
    ax.set_ylim(-1.0, 1.0)
    return fig


def _member_xy(grounding: Grounding, index: int) -> np.ndarray:
    return np.asarray(grounding.explored.means[index, :2])


def _ellipse(ax: Any, centre: np.ndarray, cov: np.ndarray, colour: str) -> None:
    values, vectors = np.linalg.eigh(cov)
    angle = np.linspace(0, 2 * np.pi, 100)
    circle = np.stack([np.cos(angle), np.sin(angle)])
    points = centre[:, None] + vectors @ (2 * np.sqrt(values)[:, None] * circle)
    ax.plot(points[0], points[1], color=colour, lw=1)
