"""G-fig5 (virtual table): contact force learned by ILC, F_d = 15 N after impact (G6, Sec. VI-B).

The paper's robot goes from 1.0 m to 0.6 m in 5 s onto a table just under 0.67 m and learns,
over 10 epochs, to press with 15 N; the reference force appears once the impact is detected.
Here the table is a virtual wall (eq 10) of an ideal plant and the force is its measured
reaction (the MuJoCo version is a separate experiment). Chosen (not given): table at 0.665 m,
stiffness 1000 N/m (table and arm compliance together), c2 = 2 s, impact detected at 0.5 N,
epochs of 1.4 x 5 s, F_c on its own phase (decay 1 over the epoch, 30 RBFs). Q, L, c are the
paper's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..coupling import EpochRecord
from . import Check, ExperimentResult, RunContext, register
from ._g_common import contact_learner
from ._params import param
from ._plotting import new_figure

# Tracking holds within 5 % of the desired force, and never more loosely than 0.75 N (5 % of the
# paper's 15 N), whatever force is asked for.
_MAX_TRACKING_ERROR_N = 0.75


@dataclass(frozen=True)
class GFig5Params:
    """Parameters of G-fig5; their meaning and source are in the module docstring."""

    epochs: int = param(10, ge=1, le=1000, unit="epochs")
    start: float = param(1.0, ge=-10.0, le=10.0, unit="m")
    goal: float = param(0.6, ge=-10.0, le=10.0, unit="m")
    duration: float = param(5.0, gt=0.0, le=600.0, unit="s")
    surface: float = param(0.665, ge=-10.0, le=10.0, unit="m")
    stiffness: float = param(1000.0, gt=0.0, le=100000.0, unit="N/m")
    desired_force: float = param(15.0, gt=0.0, le=100.0, unit="N")
    contact_threshold: float = param(0.5, gt=0.0, le=50.0, unit="N")
    c: float = param(0.5, ge=0.0, le=10.0, unit="m/N")
    c2: float = param(2.0, ge=0.0, le=1000.0, unit="s")
    q: float = param(0.99, ge=0.0, le=1.0, unit="1")
    l: float = param(1.0, ge=0.0, le=100.0, unit="1")
    dt: float = param(0.005, gt=0.0, le=0.1, unit="s")
    epoch_factor: float = param(1.4, ge=1.0, le=10.0, unit="1")
    alpha_fc: float = param(1.0, ge=0.0, le=100.0, unit="1")
    n_basis: int = param(30, ge=1, le=1000, unit="basis functions")
    n_weights: int = param(30, ge=1, le=1000, unit="basis functions")


def _contact_index(record: EpochRecord, threshold: float) -> int:
    above = np.linalg.norm(record.force[:, 0], axis=1) > threshold
    return int(np.argmax(above)) if above.any() else len(above)


@register(
    "G-fig5",
    title="Contact with a (virtual) table: 15 N learned by ILC",
    source="G6, Fig. 5 (Sec. VI-B), virtual table",
    params=GFig5Params(),
    reported={"final_force": "tracks 15 N", "positions": "trajectories of all epochs nearly"
              " overlap", "anticipation": "ILC alters the trajectory before the contact"},
)
def run(params: GFig5Params, ctx: RunContext) -> ExperimentResult:
    learner, plant = contact_learner(params, desired_force=params.desired_force,
                                     contact_threshold=params.contact_threshold)
    records = learner.learn(plant, params.epochs,
                            progress=lambda i, n: ctx.progress(i, n))
    first, last = records[0], records[-1]
    tail = slice(int(0.8 * first.n_samples), None)
    normal = np.sign(params.start - params.surface)
    tracking = [float(np.mean(np.abs(normal * r.force[tail, 0, 0] - params.desired_force)))
                for r in records]
    motion = abs(params.start - params.goal)
    overlap = float(np.abs(last.command - first.command).max()) / motion
    contact_first = _contact_index(first, params.contact_threshold)
    deviation = np.abs(last.command[:, 0, 0] - first.command[:, 0, 0])
    altered = np.nonzero(deviation > 1e-3)[0]
    altered_at = float(last.t[altered[0]]) if altered.size else float("inf")
    measured = {
        "tail_force_error_N": tracking,
        "contact_time_s": [float(r.t[min(_contact_index(r, params.contact_threshold),
                                         r.n_samples - 1)]) for r in records],
        "max_position_difference_first_last_over_motion": overlap,
        "trajectory_altered_at_s": altered_at,
        "first_epoch_contact_s": float(first.t[min(contact_first, first.n_samples - 1)]),
        "peak_force_N": [float(np.max(normal * r.force[:, 0, 0])) for r in records],
    }
    checks = [
        Check.at_most("final epoch: mean |F - 15 N| over the last 20 % of the epoch, N",
                      tracking[-1], min(0.05 * params.desired_force, _MAX_TRACKING_ERROR_N),
                      reported="tracks 15 N"),
        Check.at_most("final tracking error relative to the first epoch's", tracking[-1] /
                      tracking[0], 0.2, reported="force learned"),
        Check.at_most("max |y_last - y_first| over the motion range", overlap, 0.1,
                      reported="trajectories nearly overlap"),
        Check.true("last trajectory altered (> 1 mm) before the first epoch's contact",
                   altered_at < measured["first_epoch_contact_s"],
                   reported="ILC anticipates the contact"),
    ]
    return ExperimentResult(measured, checks, {"contact": _figure(records, params)}, notes=(
        "Virtual table (ideal plant). The force error right after impact is not learned away:"
        " F_d switches on at detection, so before it e = F = 0 and nothing is learned there."))


def _figure(records: list[EpochRecord], params: GFig5Params) -> Any:
    fig, axes = new_figure(2, 1, height_per_row=2.8)
    normal = np.sign(params.start - params.surface)
    for r in records:
        first, last = r is records[0], r is records[-1]
        style = {"color": "g", "ls": "--"} if first else (
            {"color": "r", "ls": "-."} if last else {"color": "0.7", "ls": "-"})
        label = f"epoch {r.epoch}" if first or last else None
        axes[0, 0].plot(r.t, r.command[:, 0, 0], lw=0.9, label=label, **style)
        axes[1, 0].plot(r.t, normal * r.force[:, 0, 0], lw=0.9, label=label, **style)
    axes[0, 0].axhline(params.surface, color="k", ls=":", label="table")
    axes[1, 0].axhline(params.desired_force, color="k", ls="--", label="F_d")
    axes[0, 0].set(ylabel="z [m]")
    axes[1, 0].set(xlabel="t [s]", ylabel="F [N]")
    axes[0, 0].legend(fontsize=7)
    axes[1, 0].legend(fontsize=7)
    return fig
