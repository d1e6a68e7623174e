"""G-fig5-physics: an LWR arm learns to press on a table with 15 N (G6, Fig. 5), in MuJoCo.

The arm's tool moves down from 1.0 m to 0.6 m in 5 s (a minimum-jerk profile: chosen, the paper
gives only the end points) onto a table whose top is at 0.665 m ("just under 0.67 m"). The DMP
is modulated by the measured wrist force from the first epoch on, C = c (F - F_d) + F_c with
both levels (tau dy/dt = z + C, tau dz/dt = ... + c2 dC/dt), and the desired force F_d = 15 N
applies from the first sample the force exceeds the contact threshold (the reference "set to
appear after the impact is detected"). ILC learns F_c over 10 epochs (Q = 0.99, L = 1).

Chosen, not given: c = 0.05 m/N ("set empirically" in the paper; the paper's c = 0.5 is for its
ideal simulations — with the controller's 2000 N/m contact stiffness it makes the loop ring),
c2 = 0.3 s, contact threshold 3 N, 6 s epochs (the motion's 5 s plus 1 s of holding), F_c on 40
RBFs of its own phase not multiplied by x (so the learned force does not fade at the end).
Checks: the mean |F - 15 N| over the final epoch's last second within 10 % of 15 N; the first
epoch's peak force below 3 x 15 N (the paper's point that force feedback from the first epoch
keeps the contact safe); the final epoch's command leaving the first epoch's before the first
epoch's contact (the ILC anticipates the contact).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..coupling import CouplingILC, LearnedCouplingTerm, MeasuredForce
from ..sim.mujoco import MujocoPlant
from . import Check, ExperimentResult, RunContext, register
from ._common_physics import EpochLog, epoch_media, minimum_jerk, open_plant, run_epoch
from ._g_common import cooperative_learner, imitated_dmp, sample_times
from ._params import param
from ._plotting import new_figure


@dataclass(frozen=True)
class GFig5PhysicsParams:
    """Parameters of G-fig5-physics; their meaning and source are in the module docstring."""

    epochs: int = param(10, ge=1, le=1000, unit="epochs")
    start: float = param(1.0, ge=-10.0, le=10.0, unit="m")
    end: float = param(0.6, ge=-10.0, le=10.0, unit="m")
    motion_s: float = param(5.0, gt=0.0, le=600.0, unit="s")
    epoch_s: float = param(6.0, gt=0.0, le=600.0, unit="s")
    desired_force: float = param(15.0, gt=0.0, le=100.0, unit="N")
    contact_threshold: float = param(3.0, gt=0.0, le=50.0, unit="N")
    c: float = param(0.05, ge=0.0, le=10.0, unit="m/N")
    c2: float = param(0.3, ge=0.0, le=1000.0, unit="s")
    q: float = param(0.99, ge=0.0, le=1.0, unit="1")
    l: float = param(1.0, ge=0.0, le=100.0, unit="1")
    n_basis: int = param(40, ge=1, le=1000, unit="basis functions")
    n_weights: int = param(30, ge=1, le=1000, unit="basis functions")
    realtime: bool = False


def _learner(params: GFig5PhysicsParams, dt: float) -> CouplingILC:
    T = sample_times(params.motion_s, dt)
    Y = minimum_jerk(T, params.start, params.end)
    dmp = imitated_dmp(T, Y[:, np.newaxis], params.n_weights)
    learned = LearnedCouplingTerm(1, params.n_basis, params.epoch_s, dmp.alpha_x,
                                  multiply_by_phase=False)
    return cooperative_learner(
        dmp, MeasuredForce(1, 1), params, learned=learned,
        desired_force=[params.desired_force], contact_threshold=params.contact_threshold,
        epoch_time=params.epoch_s)


@register(
    "G-fig5-physics",
    title="Table contact at 15 N learned by ILC on a MuJoCo LWR arm, through the UDP loop",
    source="G6, Fig. 5 (G2, G4); MuJoCo table-contact scene",
    params=GFig5PhysicsParams(),
    quick=replace(GFig5PhysicsParams(), epochs=3),
    reported={"final_force_N": "tracks 15 N after 10 epochs",
              "first_epoch": "force feedback from epoch 1 keeps the force low (no damage)",
              "anticipation": "the ILC alters the trajectory before the contact"},
)
def run(params: GFig5PhysicsParams, ctx: RunContext) -> ExperimentResult:
    plant = MujocoPlant("table-contact", axes="z")
    learner = _learner(params, plant.dt)
    logs: list[EpochLog] = []
    with open_plant(plant, ctx, realtime=params.realtime) as (driven, loop):
        for epoch in range(params.epochs):
            logs.append(run_epoch(learner, driven))
            ctx.progress(epoch + 1, params.epochs)
    first, last = logs[0].record, logs[-1].record
    f_first, f_last = first.force[:, 0, 0], last.force[:, 0, 0]
    hold = last.t >= last.t[-1] - 1.0
    final_error = float(np.mean(np.abs(f_last[hold] - params.desired_force)))
    contact = int(np.argmax(f_first > params.contact_threshold))
    departure = np.abs(last.command[:, 0, 0] - first.command[:, 0, 0]) > 1e-3
    anticipated = bool(np.any(departure[:contact]))
    measured = {
        "final_mean_force_N": float(np.mean(f_last[hold])),
        "final_mean_abs_force_error_N": final_error,
        "first_epoch_peak_force_N": float(f_first.max()),
        "first_epoch_final_force_N": float(np.mean(f_first[hold])),
        "peak_force_per_epoch_N": [float(g.record.force.max()) for g in logs],
        "rms_force_error_per_epoch_N": [g.record.rms_error for g in logs],
        "first_contact_time_s": float(first.t[contact]),
        "final_departs_before_contact_s": (float(first.t[np.argmax(departure)])
                                           if departure.any() else None),
        "max_position_difference_first_last_m": float(
            np.max(np.abs(last.position - first.position))),
        **loop.summary(),
    }
    desired = params.desired_force
    checks = [
        Check.at_most("final force error (mean |F - 15 N|, last second) / 15 N",
                      final_error / desired, 0.10, reported="tracks 15 N"),
        Check.at_most("first-epoch peak force / desired force", f_first.max() / desired, 3.0,
                      reported="low thanks to force feedback from epoch 1"),
        Check.true("final command departs from epoch 1's before epoch 1's contact",
                   anticipated, reported="ILC anticipates the contact"),
    ]
    media, no_media = epoch_media(lambda: MujocoPlant("table-contact", axes="z"),
                                  [first.command, last.command], [1, len(logs)], ctx)
    return ExperimentResult(measured, checks, {"table_contact": _figure(logs, desired)},
                            notes=_notes(loop.network) + no_media, media=media)


def _notes(network: bool) -> str:
    path = ("through the UDP robot loop (lockstep server on 127.0.0.1)" if network
            else "in-process behind the same safety filter (--no-network)")
    return (f"MuJoCo table-contact scene, run {path}. c = 0.05 m/N, c2 = 0.3 s, the minimum-jerk"
            " profile, the 3 N contact threshold and 6 s epochs are chosen. Forces are the"
            " wrist F/T readings low-passed at 25 Hz (the sensor model); the contact is"
            " softened as by a rubber tip. The impact transient is physics, not learned away.")


def _figure(logs: list[EpochLog], desired: float) -> Any:
    fig, axes = new_figure(2, 1, height_per_row=3.0)
    top, bottom = axes[:, 0]
    for i, log in enumerate(logs):
        r = log.record
        style = "g--" if i == 0 else ("r-." if i == len(logs) - 1 else "b-")
        width = 1.5 if style != "b-" else 0.4
        top.plot(r.t, r.position[:, 0, 0], style, lw=width)
        bottom.plot(r.t, r.force[:, 0, 0], style, lw=width,
                    label=f"epoch {r.epoch}" if style != "b-" else None)
    top.axhline(0.665, color="k", lw=0.6)
    top.set(ylabel="z [m]", title="Tool height (table top at 0.665 m)")
    bottom.axhline(desired, color="k", ls="--", lw=0.8, label="F_d")
    bottom.set(xlabel="t [s]", ylabel="F_z [N]")
    bottom.legend(fontsize=7)
    return fig
