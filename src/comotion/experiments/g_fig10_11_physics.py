"""G-fig10-11-physics: two LWR arms and a simulated person put a tight lid on a moved box (G6).

In the MuJoCo lid scene the arms hold the near edge of a lid whose plug fits the box opening
with 3 mm clearance per side; a simulated person (an impedance on the far edge) holds the other
side. The task was demonstrated with the box at (0.92, 0, 0.75) m; the box now stands 12 cm in
-x and 7 cm in +y. Each arm runs its own DMP, coupled only to its own wrist force in x and y
(F_d,x,y = 0, the arms "independently controlled"; z follows the demonstration and is not
corrected), C = c F + F_c learned by ILC over 8 epochs (Q = 0.99, L = 1). The person guides
the lid towards where they see the box, along their own path, with a random 5 mm offset and
0.1 s timing jitter per epoch, so epochs are not perfectly repeatable.

Chosen, not given: the demonstrated motion (tools from z = 1.0 m down to the seated height,
0.856 m, in 6 s, minimum jerk; 1 s hold), c = 0.1 m/N, c2 = 0.3 s, lid friction 0.4, the
person's stiffness 150 N/m and damping 30 N s/m, 30 RBFs for F_c on its own phase (not
multiplied by x). The quick variant (8 epochs of 3.5 s) brings the lid to about 6 mm of
the box centre but does not seat it: it shows the approach, not the fit.
Checks: the lid is seated (plug inside the opening, lid within 5 mm of its seated height and of
the box centre) in the last epoch; the first epoch it is seated is at most 5 (the paper: from
epoch 5); the mean |F_xy| on the arms over the last second of the last epoch at most 2 N, and
below a fifth of the first epoch's.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Any

import numpy as np

from ..coupling import CouplingILC, LearnedCouplingTerm, MeasuredForce
from ..sim import Measurement
from ..sim.mujoco import MujocoPlant, PersonImpedance
from . import Check, ExperimentResult, RunContext, register
from ._common_physics import epoch_media, minimum_jerk, open_plant
from ._g_common import cooperative_learner, imitated_dmp, sample_times
from ._params import param
from ._plotting import new_figure

DEMO_BOX = np.array([0.92, 0.0])
BOX = np.array([0.80, 0.07])  # 12 cm in -x, 7 cm in +y of the demonstration
SEATED_LID_Z = 0.85  # lid origin when the plate rests on the walls (box top 0.85 m)
TIP_ABOVE_LID = 0.006  # the tools hold the plate's mid-height
LID_HALF_X = 0.17

@dataclass(frozen=True)
class GFig1011PhysicsParams:
    """Parameters of G-fig10-11-physics; their meaning and source are in the module docstring."""

    epochs: int = param(8, ge=1, le=1000, unit="epochs")
    motion_s: float = param(6.0, gt=0.0, le=600.0, unit="s")
    hold_s: float = param(1.0, gt=0.0, le=600.0, unit="s")
    start_z: float = param(1.0, ge=-10.0, le=10.0, unit="m")
    c: float = param(0.1, ge=0.0, le=10.0, unit="m/N")
    c2: float = param(0.3, ge=0.0, le=1000.0, unit="s")
    q: float = param(0.99, ge=0.0, le=1.0, unit="1")
    l: float = param(1.0, ge=0.0, le=100.0, unit="1")
    person_stiffness: float = param(150.0, gt=0.0, le=10000.0, unit="N/m")
    person_damping: float = param(30.0, ge=0.0, le=1000.0, unit="N s/m")
    person_variability: float = param(0.005, ge=0.0, le=0.1, unit="m")
    person_timing_jitter: float = param(0.1, ge=0.0, le=2.0, unit="s")
    n_basis: int = param(30, ge=1, le=1000, unit="basis functions")
    n_weights: int = param(30, ge=1, le=1000, unit="basis functions")
    realtime: bool = False


def _demonstration(params: GFig1011PhysicsParams, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Times and the tools' demonstrated paths (2, n, 3), m, ending with a hold."""
    T = sample_times(params.motion_s + params.hold_s, dt)
    moving = params.motion_s >= T
    z = np.full_like(T, SEATED_LID_Z + TIP_ABOVE_LID)
    z[moving] = minimum_jerk(T[moving], params.start_z, SEATED_LID_Z + TIP_ABOVE_LID)
    x = DEMO_BOX[0] - LID_HALF_X
    paths = np.array([np.c_[np.full_like(T, x), np.full_like(T, y), z] for y in (0.4, -0.4)])
    return T, paths


def _person(params: GFig1011PhysicsParams, T: np.ndarray, paths: np.ndarray,
            rng: np.random.Generator) -> PersonImpedance:
    """The person's wanted path for the far edge: the demonstration shifted to the real box."""
    far_edge = paths.mean(axis=0) + [2 * LID_HALF_X, 0.0, 0.0]
    shift = np.r_[BOX - DEMO_BOX, 0.0]
    moving = np.clip(T / params.motion_s, 0.0, 1.0)
    wanted = far_edge + np.outer(moving, shift)
    return PersonImpedance("lid_person", T, wanted, stiffness=params.person_stiffness,
                           damping=params.person_damping,
                           variability=params.person_variability,
                           timing_jitter=params.person_timing_jitter, rng=rng)


def _learners(params: GFig1011PhysicsParams, T: np.ndarray, paths: np.ndarray
              ) -> list[CouplingILC]:
    learners = []
    for path in paths:
        dmp = imitated_dmp(T, path[:, :2], params.n_weights)
        learned = LearnedCouplingTerm(2, params.n_basis, float(T[-1]), dmp.alpha_x,
                                      multiply_by_phase=False)
        learners.append(cooperative_learner(dmp, MeasuredForce(1, 2), params, learned=learned))
    return learners


def _arm_view(measurement: Measurement, arm: int) -> Measurement:
    """What arm ``arm``'s x-y learner sees: its own tool position and wrist force."""
    return Measurement(measurement.t, measurement.position[arm:arm + 1, :2],
                       measurement.force[arm:arm + 1, :2], MappingProxyType({}))


def _run_epoch(learners: list[CouplingILC], plant: Any, z: np.ndarray,
               person: PersonImpedance) -> dict[str, np.ndarray]:
    """One epoch of both arms' learners; the person's force is read from the simulated person
    itself (ground truth of the simulation, not a robot measurement, so not in the packets)."""
    starts = [learner.begin_epoch() for learner in learners]
    start = np.array([np.r_[s[0], z[0]] for s in starts])
    measurement = plant.reset(start)
    log: dict[str, list[Any]] = {"force": [], "position": [], "lid": [], "person": [],
                                 "command": [start]}
    j = 0
    while True:
        log["force"].append(measurement.force.copy())
        log["position"].append(measurement.position.copy())
        log["lid"].append(np.array(measurement.extra["object_position"]))
        log["person"].append(person.last_force.copy())
        if learners[0].epoch_done:
            break
        j += 1
        xy = [learner.step(_arm_view(measurement, a)) for a, learner in enumerate(learners)]
        command = np.array([np.r_[xy[a][0], z[j]] for a in range(2)])
        log["command"].append(command)
        measurement = plant.step(command)
    for a, learner in enumerate(learners):
        learner.finish_epoch(_arm_view(measurement, a))
    return {name: np.array(values) for name, values in log.items()}


def _seated(lid: np.ndarray) -> bool:
    """Lid at its seated height and centred on the box (plug inside the opening)."""
    return bool(abs(lid[2] - SEATED_LID_Z) < 0.005 and np.all(np.abs(lid[:2] - BOX) < 0.005))


FIT_EPOCH = 5  # the paper's first epoch with the lid seated


@register(
    "G-fig10-11-physics",
    title="Two MuJoCo LWR arms and a simulated person fit a tight lid on a moved box",
    source="G6, Figs. 10-11 (G2, G4); MuJoCo lid scene",
    params=GFig1011PhysicsParams(),
    quick=replace(GFig1011PhysicsParams(), epochs=8, motion_s=3.0, hold_s=0.5),
    reported={"fit": f"the lid fits from epoch {FIT_EPOCH} (8 epochs)",
              "forces": "reduced to the desired 0 N once the lid fits",
              "person": "had to push on the lid in the first three epochs"},
)
def run(params: GFig1011PhysicsParams, ctx: RunContext) -> ExperimentResult:
    probe = MujocoPlant("lid")
    T, paths = _demonstration(params, probe.dt)
    person = _person(params, T, paths, ctx.rng)
    plant = MujocoPlant("lid", person=person)
    learners = _learners(params, T, paths)
    logs = []
    with open_plant(plant, ctx, realtime=params.realtime) as (driven, loop):
        for epoch in range(params.epochs):
            logs.append(_run_epoch(learners, driven, paths[0, :, 2], person))
            ctx.progress(epoch + 1, params.epochs)
    hold = T[-1] - min(1.0, params.hold_s) <= T
    final_force = [float(np.mean(np.linalg.norm(log["force"][hold][:, :, :2], axis=2)))
                   for log in logs]
    seated = [_seated(log["lid"][-1]) for log in logs]
    first_fit = next((i + 1 for i, s in enumerate(seated) if s), None)
    lid_end = logs[-1]["lid"][-1]
    measured = {
        "lid_seated_per_epoch": seated,
        "first_epoch_seated": first_fit,
        "final_lid_position_m": lid_end,
        "final_lid_offset_from_box_m": (lid_end[:2] - BOX).tolist(),
        "lid_offset_per_epoch_m": [float(np.linalg.norm(log["lid"][-1][:2] - BOX))
                                   for log in logs],
        "end_mean_xy_force_per_epoch_N": final_force,
        "peak_person_force_per_epoch_N": [
            float(np.max(np.linalg.norm(log["person"], axis=1))) for log in logs],
        **loop.summary(),
    }
    checks = [
        Check.true("lid seated in the last epoch", seated[-1], reported="lid fits"),
        Check.at_most("first epoch with the lid seated", first_fit or np.inf, FIT_EPOCH,
                      reported=f"from epoch {FIT_EPOCH}"),
        Check.at_most("last epoch: mean |F_xy| on the arms over the final second, N",
                      final_force[-1], 2.0, reported="forces go to 0 N"),
        Check.at_most("last / first epoch end force", final_force[-1] / final_force[0], 0.2,
                      reported="forces reduced by learning"),
    ]
    notes = ("MuJoCo lid scene, " + ("through the UDP robot loop (lockstep server)"
             if loop.network else "in-process (--no-network)") + "; each arm learns from its"
             " own wrist force in x, y. The demonstrated motion, gains, person impedance and"
             " variability are chosen (see the module docs).")
    if first_fit is None:
        offset = 1e3 * measured["lid_offset_per_epoch_m"][-1]
        notes += (f" Does not reproduce the fit: the lid is seated in no epoch (the last ends"
                  f" {offset:.1f} mm from the box centre in x-y, its origin"
                  f" {1e3 * (lid_end[2] - SEATED_LID_Z):+.1f} mm from the seated height; seated"
                  " means within 5 mm of both).")
        if ctx.quick:
            notes += (" The quick variant's shorter motion shows the approach, not the fit (see"
                      " the module docs).")
    elif first_fit > FIT_EPOCH:
        notes += (f" The lid is first seated in epoch {first_fit}, later than the paper's"
                  f" {FIT_EPOCH}.")
    # the replay draws the person's variability anew from the (now spent) run generator
    media, no_media = epoch_media(lambda: MujocoPlant("lid", person=person),
                                  [logs[0]["command"], logs[-1]["command"]], [1, len(logs)], ctx)
    return ExperimentResult(measured, checks, {"lid": _figure(logs, T)}, notes=notes + no_media,
                            media=media)


def _figure(logs: list[dict[str, np.ndarray]], T: np.ndarray) -> Any:
    fig, axes = new_figure(3, 1, height_per_row=2.4)
    for i, log in enumerate(logs):
        final = i == len(logs) - 1
        style = "r-." if final else ("g--" if i == 0 else "b-")
        width = 1.4 if final or i == 0 else 0.4
        n = len(log["force"])
        axes[0, 0].plot(T[:n], log["force"][:, 0, 1], style, lw=width,
                        label=f"epoch {i + 1}" if final or i == 0 else None)
        axes[1, 0].plot(T[:n], log["lid"][:, 0], style, lw=width)
        axes[2, 0].plot(T[:n], log["lid"][:, 2], style, lw=width)
    axes[0, 0].set(ylabel="F_y left [N]", title="Lid placement, epochs 1 (green) to last (red)")
    axes[0, 0].legend(fontsize=7)
    axes[1, 0].axhline(BOX[0], color="k", lw=0.6)
    axes[1, 0].set(ylabel="lid x [m]")
    axes[2, 0].axhline(SEATED_LID_Z, color="k", lw=0.6)
    axes[2, 0].set(xlabel="t [s]", ylabel="lid z [m]")
    return fig
