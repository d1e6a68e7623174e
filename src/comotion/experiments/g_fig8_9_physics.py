"""G-fig8-9-physics: two LWR arms rigidly holding a stick learn to cut its axial force (G6).

The paper's motions (world frame, the right arm's mirrored y = 0.4 m is y = -0.4 m here)::

    left:  x = 0.75,  y =  0.4 + 0.2 sin(t pi/5),  z = 0.7 + 0.07 t
    right: x = 0.75,  y = -0.4,                    z = 0.7 + 0.07 t

over 10 s, 7 epochs, both arms adapting (l_f1 = l_f2 = 1). The arms hold a 0.8 m stick in the
MuJoCo stick scene; the coupling force is the measured one, F = F_1 - F_2 (eq 14, all three
DOFs, F_d = 0), C = c F + F_c on the left arm and -C on the right (Q = 0.99, L = 1).
Chosen, not given ("the force scaling factor was set empirically"): c = 0.05 m/N, c2 = 0.3 s,
F_c on 40 RBFs of the DMP phase, 30 DMP weights per DOF.
Checks: the RMS axial (y) force of the last epoch at least 5x below epoch 1's; both arms'
final trajectories changed (each by more than 1 cm from its original); the commanded distance
between the tools in the last epoch within 1 cm of 0.8 m throughout (the welded stick keeps the
measured distance at 0.8 m whatever the arms do, so the commands are what can show it).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..coupling import CouplingILC, LearnedCouplingTerm, MeasuredForce
from ..sim.mujoco import MujocoPlant
from . import Check, ExperimentResult, RunContext, register
from ._common_physics import EpochLog, epoch_media, open_plant, run_epoch
from ._g_common import cooperative_learner, imitated_dmp, rms, sample_times
from ._params import param
from ._plotting import new_figure


@dataclass(frozen=True)
class GFig89PhysicsParams:
    """Parameters of G-fig8-9-physics; their meaning and source are in the module docstring."""

    epochs: int = param(7, ge=1, le=1000, unit="epochs")
    duration: float = param(10.0, gt=0.0, le=600.0, unit="s")
    amplitude: float = param(0.2, ge=0.0, le=2.0, unit="m")
    z_rate: float = param(0.07, ge=-1.0, le=1.0, unit="m/s")
    c: float = param(0.05, ge=0.0, le=10.0, unit="m/N")
    c2: float = param(0.3, ge=0.0, le=1000.0, unit="s")
    q: float = param(0.99, ge=0.0, le=1.0, unit="1")
    l: float = param(1.0, ge=0.0, le=100.0, unit="1")
    n_basis: int = param(40, ge=1, le=1000, unit="basis functions")
    n_weights: int = param(30, ge=1, le=1000, unit="basis functions")
    realtime: bool = False


def trajectories(params: GFig89PhysicsParams, dt: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times and the left and right original trajectories (n, 3), m."""
    T = sample_times(params.duration, dt)
    omega = 2.0 * np.pi / params.duration  # one full sine wave: sin(t pi/5) over 10 s
    z = 0.7 + params.z_rate * T
    left = np.c_[np.full_like(T, 0.75), 0.4 + params.amplitude * np.sin(omega * T), z]
    right = np.c_[np.full_like(T, 0.75), np.full_like(T, -0.4), z]
    return T, left, right


def _learner(params: GFig89PhysicsParams, dt: float) -> CouplingILC:
    T, left, right = trajectories(params, dt)
    dmps = [imitated_dmp(T, Y, params.n_weights) for Y in (left, right)]
    learned = LearnedCouplingTerm(3, params.n_basis, params.duration, dmps[0].alpha_x)
    return cooperative_learner(dmps, MeasuredForce(2, 3), params, learned=learned,
                               leader_follower=(1.0, 1.0))


@register(
    "G-fig8-9-physics",
    title="Two MuJoCo LWR arms holding a stick learn to cut its axial force, through the UDP loop",
    source="G6, Figs. 8-9 (G3, G4); MuJoCo stick scene",
    params=GFig89PhysicsParams(),
    quick=replace(GFig89PhysicsParams(), epochs=3, duration=3.0),
    reported={"axial_force": "minimised by learning in 7 epochs",
              "distance": "kept constant", "adaptation": "both robots adapted"},
)
def run(params: GFig89PhysicsParams, ctx: RunContext) -> ExperimentResult:
    plant = MujocoPlant("stick")
    learner = _learner(params, plant.dt)
    logs: list[EpochLog] = []
    with open_plant(plant, ctx, realtime=params.realtime) as (driven, loop):
        for epoch in range(params.epochs):
            logs.append(run_epoch(learner, driven))
            ctx.progress(epoch + 1, params.epochs)
    _, left, right = trajectories(params, plant.dt)
    axial = [g.record.force[:, 0, 1] for g in logs]
    axial_rms = [rms(a) for a in axial]
    first, last = logs[0].record, logs[-1].record
    distance = np.linalg.norm(last.position[:, 0] - last.position[:, 1], axis=1)
    # the welded stick holds the tools 0.8 m apart whatever is commanded; the skill's own
    # commanded distance shows whether the arms stopped pulling on it
    commanded = [np.linalg.norm(r.command[:, 0] - r.command[:, 1], axis=1) for r in (first, last)]
    changes = [float(np.max(np.linalg.norm(last.command[:, a] - original, axis=1)))
               for a, original in enumerate((left, right))]
    measured = {
        "rms_axial_force_per_epoch_N": axial_rms,
        "max_axial_force_per_epoch_N": [float(np.max(np.abs(a))) for a in axial],
        "axial_force_reduction_rms": axial_rms[0] / axial_rms[-1],
        "final_distance_range_m": [float(distance.min()), float(distance.max())],
        "max_commanded_distance_error_first_last_m": [
            float(np.max(np.abs(d - 0.8))) for d in commanded],
        "max_trajectory_change_left_right_m": changes,
        "uncoupled_distance_range_m": [float(np.min(left[:, 1] - right[:, 1])),
                                       float(np.max(left[:, 1] - right[:, 1]))],
        **loop.summary(),
    }
    checks = [
        Check.at_least("RMS axial force, epoch 1 / last epoch", axial_rms[0] / axial_rms[-1],
                       5.0, reported="force along the stick minimised"),
        Check.at_least("smaller of the two arms' trajectory changes, m", min(changes), 0.01,
                       reported="both robots adapted"),
        Check.at_most("last-epoch max |commanded distance - 0.8 m|, m",
                      float(np.max(np.abs(commanded[1] - 0.8))), 0.01,
                      reported="distance kept constant"),
    ]
    notes = ("MuJoCo stick scene, " + ("through the UDP robot loop (lockstep server)"
             if loop.network else "in-process behind the safety filter (--no-network)")
             + ". c = 0.05 m/N, c2 = 0.3 s and the RBF/weight counts are chosen; the stick is"
             " welded to both tools (stiff constraint), forces are the 25 Hz-filtered wrist"
             " F/T readings.")
    media, no_media = epoch_media(lambda: MujocoPlant("stick"), [first.command, last.command],
                                  [1, len(logs)], ctx)
    return ExperimentResult(measured, checks, {"stick": _figure(logs, left, right)},
                            notes=notes + no_media, media=media)


def _figure(logs: list[EpochLog], left: np.ndarray, right: np.ndarray) -> Any:
    fig, axes = new_figure(2, 1, height_per_row=3.0)
    top, bottom = axes[:, 0]
    for original in (left, right):
        top.plot(original[:, 1], original[:, 2], "g--", lw=1.2)
    for i, log in enumerate(logs):
        r = log.record
        final = i == len(logs) - 1
        for a in range(2):
            top.plot(r.position[:, a, 1], r.position[:, a, 2], "r-." if final else "b-",
                     lw=1.5 if final else 0.3)
        bottom.plot(r.t, r.force[:, 0, 1], "r-." if final else ("g--" if i == 0 else "b-"),
                    lw=1.5 if final or i == 0 else 0.4,
                    label=f"epoch {r.epoch}" if final or i == 0 else None)
    top.set(xlabel="y [m]", ylabel="z [m]", title="Tool paths (original dashed green)")
    bottom.set(xlabel="t [s]", ylabel="F_y left [N]", title="Force along the stick")
    bottom.legend(fontsize=7)
    return fig
