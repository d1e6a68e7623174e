"""K-robot-physics: two MuJoCo LWR arms joined by a bar learn to help each other (K6, K-robot).

The K paper's robot experiment: two KUKA arms coupled by a rigid bar, both learning
(d rho/dt = mu D F, K4), each following its own planned path, which avoids its obstacle when the
arm is alone; coupled, each arm holds the other back, so before learning an obstacle is hit.
Here each arm is an :class:`comotion.interaction.InteractiveAgent` (the K paper's time-based
DMP, per-sample gains, lengths in cm) whose force input F^S is the arm's measured wrist force;
the commands are the agents' outputs converted to metres at the edge. K frame -> world:
K x (travel) = world z, K y (the bar) = world y, K z = world x; origin (0.75, 0, 0.72) m.

Chosen, not given (the paper gives neither paths, obstacles nor the force scale): 5 s trials
(1000 samples), 50 cm of travel upwards, the arms 80 cm apart (the bar), P's (left) path bulging
7 cm forward (world +x) around a 4 cm obstacle on its straight path at mid-travel, Q's path
straight; P has a vision reflex forward (Gamma_V,z = 0.02, so that near its obstacle P is busy
avoiding and ignores pushes, eta = 0); m = 100 (F^S / m with F^S in N: the robot's force scale)
and mu = 1e-4 (the paper's mu = 0.001 is for its own force units; with newtons and m = 100 it
makes rho overshoot within a trial).
Checks: the weights stop changing within the trials run, Q's after 4 +- 1 trials (the paper:
3 (P) and 4 (Q)); P's obstacle is hit before learning and not after; the mean bar force falls.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..dmp import TimeDMP
from ..interaction import InteractiveAgent, Sphere
from ..sim.mujoco import MujocoPlant
from . import Check, ExperimentResult, RunContext, register
from ._common_physics import epoch_media, open_plant
from ._k_scenarios import BUMP, N_WEIGHTS
from ._params import param
from ._plotting import new_figure

ORIGIN = np.array([0.75, 0.0, 0.72])  # world position of the K origin, m
OBSTACLE_P = (25.0, 40.0, 0.0)  # on P's straight path at mid-travel, cm (K frame)
OBSTACLE_RADIUS = 4.0

@dataclass(frozen=True)
class KRobotPhysicsParams:
    """Parameters of K-robot-physics; their meaning and source are in the module docstring."""

    trials: int = param(8, ge=1, le=1000, unit="trials")
    samples: int = param(1000, ge=10, le=1000000, unit="samples")
    travel_cm: float = param(50.0, gt=0.0, le=200.0, unit="cm")
    bump_p: float = param(1.0, ge=-1000.0, le=1000.0, unit="1")
    mass: float = param(100.0, gt=0.0, le=10000.0, unit="1")
    learning_rate: float = param(1e-4, ge=0.0, le=1.0, unit="1")
    gamma_vision_p: float = param(0.02, ge=0.0, le=10.0, unit="1")
    realtime: bool = False


def to_world(k: np.ndarray) -> np.ndarray:
    """K-frame positions (..., 3), cm, to world positions, m."""
    k = np.asarray(k, dtype=np.float64)
    return ORIGIN + np.stack([k[..., 2], k[..., 1], k[..., 0]], axis=-1) / 100.0


def to_k(world: np.ndarray, *, offset: bool = True) -> np.ndarray:
    """World vectors (..., 3) to the K frame; positions (m -> cm) or, with ``offset=False``,
    forces (N, axes only)."""
    w = np.asarray(world, dtype=np.float64)
    if offset:
        w = (w - ORIGIN) * 100.0
    return np.stack([w[..., 2], w[..., 1], w[..., 0]], axis=-1)


def _agents(params: KRobotPhysicsParams) -> list[InteractiveAgent]:
    agents = []
    for y, bump, vision in ((40.0, params.bump_p, params.gamma_vision_p),
                            (-40.0, 0.0, 0.0)):
        dmp = TimeDMP(3, execution_time=float(params.samples), dt=1.0, n_weights_per_dim=N_WEIGHTS)
        weights = np.zeros((3, N_WEIGHTS))
        weights[2] = bump * BUMP
        dmp.weights = weights
        dmp.configure(start_y=[0.0, y, 0.0], goal_y=[params.travel_cm, y, 0.0])
        dmp.reset()
        agents.append(InteractiveAgent(dmp, mass=params.mass,
                                       learning_rate=params.learning_rate,
                                       gamma_vision=[0.0, 0.0, vision]))
    return agents


def _trial(agents: list[InteractiveAgent], plant: Any, samples: int) -> dict[str, np.ndarray]:
    obstacles = [Sphere(np.array(OBSTACLE_P), OBSTACLE_RADIUS)]
    for agent in agents:
        agent.reset(obstacles)
    y = np.array([agent.dmp.start_y for agent in agents], dtype=np.float64)
    yd = np.zeros_like(y)
    measurement = plant.reset(to_world(y))
    log: dict[str, list[Any]] = {"command": [], "position": [], "force": [], "displaced": []}
    for _ in range(samples):
        force = to_k(measurement.force, offset=False)
        for a, agent in enumerate(agents):
            y[a], yd[a] = agent.step(y[a], yd[a], force[a])
        log["displaced"].append([bool(np.any(agent.signals.displacement != 0.0))
                                 for agent in agents])
        measurement = plant.step(to_world(y))
        log["command"].append(y.copy())
        log["position"].append(to_k(measurement.position))
        log["force"].append(force)
    return {name: np.array(values) for name, values in log.items()}


REPORTED: dict[str, Any] = {"weights_stable_after_trials": {"P": 3, "Q": 4},
                           "obstacles": "hit before learning, avoided after"}


@register(
    "K-robot-physics",
    title="Two MuJoCo LWR arms joined by a bar learn interaction (Hebbian), through the UDP loop",
    source="K6, K-robot (K2-K4); MuJoCo stick scene",
    params=KRobotPhysicsParams(),
    quick=replace(KRobotPhysicsParams(), trials=4, samples=600),
    reported=REPORTED,
)
def run(params: KRobotPhysicsParams, ctx: RunContext) -> ExperimentResult:
    plant = MujocoPlant("stick")
    agents = _agents(params)
    trials, weights = [], [np.array([a.rho_.copy() for a in agents])]
    with open_plant(plant, ctx, realtime=params.realtime) as (driven, loop):
        for i in range(params.trials):
            trials.append(_trial(agents, driven, params.samples))
            weights.append(np.array([a.rho_.copy() for a in agents]))
            ctx.progress(i + 1, params.trials)
    changed = np.array([[np.any(np.abs(weights[i + 1][a] - weights[i][a]) > 0.0)
                         for a in range(2)] for i in range(len(trials))])
    trials_to_learn = [int(np.max(np.nonzero(changed[:, a])[0]) + 1) if changed[:, a].any()
                       else 0 for a in range(2)]
    clearance = [float(np.min(np.linalg.norm(t["position"][:, 0] - OBSTACLE_P, axis=1))
                       - OBSTACLE_RADIUS) for t in trials]
    mean_force = [float(np.mean(np.linalg.norm(t["force"], axis=2))) for t in trials]
    measured = {
        "trials_to_learn_P_Q": trials_to_learn,
        "weights_per_trial": [w.tolist() for w in weights],
        "P_obstacle_clearance_per_trial_cm": clearance,
        "mean_bar_force_per_trial_N": mean_force,
        "displacement_triggered_per_trial": [t["displaced"].any(axis=0).tolist()
                                             for t in trials],
        **loop.summary(),
    }
    settled = max(trials_to_learn) < len(trials)
    paper_trials = REPORTED["weights_stable_after_trials"]
    checks = [
        Check.true("weights stop changing within the trials run", settled,
                   reported="stable after {P} (P) and {Q} (Q) trials".format(**paper_trials)),
        Check.close("trials until Q's weights are stable", trials_to_learn[1],
                    float(paper_trials["Q"]), atol=1.0),
        Check.true("P's obstacle hit before learning", clearance[0] < 0.0,
                   reported="obstacles hit prior to learning"),
        Check.at_least("P's obstacle clearance in the last trial, cm", clearance[-1], 0.0,
                       reported="avoided after learning"),
        Check.at_most("mean bar force, last / first trial", mean_force[-1] / mean_force[0],
                      1.0, reported="the arms help each other"),
    ]
    notes = ("MuJoCo stick scene, " + ("through the UDP robot loop (lockstep server)"
             if loop.network else "in-process (--no-network)") + "; paths, obstacle, m, mu and"
             " P's reflex are chosen (see the module docs); the obstacle is a sensor-only"
             " sphere.")
    if clearance[0] >= 0.0:
        notes += (" P's reflex already keeps it clear of the obstacle before learning, so the"
                  " paper's 'hit before learning' does not happen here; without the reflex P"
                  " hits it, but then P also learns to yield to the bar and keeps hitting it.")
    if max(trials_to_learn) <= 1:
        notes += (" Learning ends after the first trial: once Q follows the bar's pull its"
                  " displacement stays inside Theta_D = 1 cm, so D = 0 and rho is frozen"
                  " (the paper needed 3 and 4 trials).")
    start = to_world(np.array([agent.dmp.start_y for agent in agents], dtype=np.float64))
    media, no_media = epoch_media(
        lambda: MujocoPlant("stick"),
        [np.concatenate([start[None], to_world(t["command"])]) for t in (trials[0], trials[-1])],
        [1, len(trials)], ctx, unit="trial")
    return ExperimentResult(measured, checks, {"k_robot": _figure(trials)},
                            notes=notes + no_media, media=media)


def _figure(trials: list[dict[str, np.ndarray]]) -> Any:
    fig, axes = new_figure(2, 1, height_per_row=3.0)
    for i, t in enumerate(trials):
        final = i == len(trials) - 1
        style = "r-." if final else ("g--" if i == 0 else "b-")
        for a in range(2):
            axes[0, 0].plot(t["position"][:, a, 0], t["position"][:, a, 2], style,
                            lw=1.4 if final or i == 0 else 0.4)
        axes[1, 0].plot(np.linalg.norm(t["force"][:, 0], axis=1), style,
                        lw=1.4 if final or i == 0 else 0.4,
                        label=f"trial {i + 1}" if final or i == 0 else None)
    circle = OBSTACLE_P[0], OBSTACLE_P[2]
    axes[0, 0].plot(*circle, "ko")
    axes[0, 0].set(xlabel="K x (up) [cm]", ylabel="K z (forward) [cm]",
                   title="Paths of P (bulging) and Q; P's obstacle")
    axes[1, 0].set(xlabel="sample", ylabel="|F| on P [N]")
    axes[1, 0].legend(fontsize=7)
    return fig
