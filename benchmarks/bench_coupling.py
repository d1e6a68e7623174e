"""Cooperative two-agent stepping and ILC learning, against movement_primitives in one process.

* One control step of two 3-D DMPs coupled by a virtual spring (distance vector), with a learned
  F_c on 40 RBFs, through the public ``CooperativeDMP.step(measurement)`` (validation included;
  the measurement is built once, as a plant would build it) and as the bare compiled kernel.
  Peer: movement_primitives' ``DualCartesianDMP`` with its
  ``CouplingTermDualCartesianDistance`` (its default int_dt = 1 ms, i.e. 5 sub-steps per 5 ms
  step; it also integrates the two orientations, which the cooperative step of G3 does not need).
* One whole G-fig7 learning run (10 epochs of 4 s at 200 Hz, fits included), compiled epochs
  against the same run stepped through the Plant protocol in Python. Each run has its own
  learning gain (L = 1 within 1e-12), so the monotone-convergence check, cached per
  configuration, is computed in every run.
* That check alone: the frequency-domain bound of ||Q (I - L P)||_2 from the Markov parameters
  (``comotion.analysis.ilc_norm_bounds``) against the dense SVD norm of the 801 x 801 lifted map
  (``ilc_norm_bound`` of ``lifted_plant``), both from G-fig7's discretised model.
"""

from __future__ import annotations

import itertools

import numpy as np

from _timing import median_seconds, row
from comotion.analysis import (
    coupled_state_space,
    discretize_zoh,
    ilc_norm_bound,
    ilc_norm_bounds,
    lifted_plant,
    markov_parameters,
)
from comotion.coupling import CooperativeDMP, CouplingILC, LearnedCouplingTerm, VirtualSpring
from comotion.coupling import kernels as K
from comotion.dmp.kernels import all_finite
from comotion.experiments._g_common import imitated_dmp
from comotion.experiments.g_fig7 import GFig7Params, trajectories
from comotion.sim import Measurement
from comotion.sim.ideal import IdealPlant

PARAMS = GFig7Params()

STEPS = 400
# a distinct gain for every learning run, so that no run finds its check in the cache
_GAINS = (PARAMS.l * (1.0 + 1e-12 * i) for i in itertools.count(1))


def _coupled(learned: bool = True) -> CooperativeDMP:
    T, left, right = trajectories(PARAMS)
    dmps = [imitated_dmp(T, Y, PARAMS.n_weights) for Y in (left, right)]
    term = LearnedCouplingTerm(3, PARAMS.n_basis, PARAMS.duration, dmps[0].alpha_x)
    if learned:
        term.weights_ = 0.1 * np.random.default_rng(0).standard_normal(term.weights_.shape)
    return CooperativeDMP(dmps, VirtualSpring(20.0, [0.0, 0.8, 0.0]), c=0.5, c2=30.0,
                          learned=term)


def _public_steps(coupled: CooperativeDMP) -> None:
    position = coupled.reset()
    measurement = Measurement(0.0, position, np.zeros_like(position))
    for _ in range(STEPS):
        coupled.step(measurement)


def _kernel_steps(coupled: CooperativeDMP) -> None:
    position = coupled.reset()
    force = np.zeros_like(position)
    buf1, buf2 = coupled.dmps[0].kernel_buffer, coupled.dmps[1].kernel_buffer
    run, logs, records = coupled._run, coupled._logs, coupled._records
    for _ in range(STEPS):
        K.packed_step(buf1, buf2, run, position, force, position, logs, records)


def _peer():
    from movement_primitives.dmp import CouplingTermDualCartesianDistance, DualCartesianDMP

    T, left, right = trajectories(PARAMS)
    quaternion = np.tile([1.0, 0.0, 0.0, 0.0], (len(T), 1))
    Y = np.hstack([left, quaternion, right, quaternion])
    dmp = DualCartesianDMP(execution_time=PARAMS.duration, dt=PARAMS.dt,
                           n_weights_per_dim=PARAMS.n_weights)
    dmp.imitate(T, Y)
    term = CouplingTermDualCartesianDistance(0.8, lf=(1.0, 1.0), k=20.0, c1=0.5, c2=30.0)
    return dmp, term, Y[0]


def _peer_steps(peer) -> None:
    dmp, term, start = peer
    dmp.reset()
    y, yd = start.copy(), np.zeros(12)
    for _ in range(STEPS):
        y, yd = dmp.step(y, yd, coupling_term=term)


def _learn(stepped: bool) -> None:
    learner = CouplingILC(_coupled(learned=False), q=PARAMS.q, l=next(_GAINS))
    plant = IdealPlant(2, 3, PARAMS.dt)
    if not stepped:
        learner.learn(plant, epochs=PARAMS.epochs)
        return
    for _ in range(PARAMS.epochs):
        m = plant.reset(learner.begin_epoch())
        while not learner.epoch_done:
            m = plant.step(learner.step(m))
        learner.finish_epoch(m)


def _fig7_system():
    """G-fig7's discretised model as the learner builds it, and its samples per epoch."""
    coupled = _coupled(learned=False)
    dmp = coupled.dmps[0]
    model = coupled_state_space(dmp.alpha_z, dmp.beta_z, dmp.execution_time_, coupled.c,
                                coupled.source.stiffness, coupled.effective_c2)
    return discretize_zoh(model, coupled.dt_), coupled.n_steps


def _check_rows(repeat: int) -> list[dict]:
    system, n_steps = _fig7_system()
    bounds = ilc_norm_bounds(markov_parameters(system, n_steps), PARAMS.q, PARAMS.l)
    exact = ilc_norm_bound(lifted_plant(system, n_steps), PARAMS.q, PARAMS.l)
    fast = median_seconds(lambda: ilc_norm_bounds(markov_parameters(system, n_steps),
                                                  PARAMS.q, PARAMS.l), repeat=repeat)
    dense = median_seconds(lambda: ilc_norm_bound(lifted_plant(system, n_steps), PARAMS.q,
                                                  PARAMS.l), repeat=max(1, repeat // 2))
    return [row(f"G-fig7 monotone check, {n_steps + 1} samples: frequency-domain bound", fast,
                peer=f"dense SVD of the {n_steps + 1} x {n_steps + 1} lifted map",
                peer_seconds=dense,
                notes=f"bound {bounds.upper:.6f} (lower {bounds.lower:.4f}, exact"
                      f" {bounds.exact}) vs SVD norm {exact:.6f}; monotone"
                      f" {bounds.monotone} / {exact < 1.0}")]


def _empty_calls(flag: np.ndarray) -> None:
    for _ in range(STEPS):
        all_finite(flag)


def run(quick: bool) -> list[dict]:
    repeat = 3 if quick else 7
    flag = np.zeros(1)
    empty = median_seconds(lambda: _empty_calls(flag), repeat=repeat) / STEPS
    coupled = _coupled()
    peer = _peer()
    public = median_seconds(lambda: _public_steps(coupled), repeat=repeat) / STEPS
    kernel = median_seconds(lambda: _kernel_steps(coupled), repeat=repeat) / STEPS
    peer_step = median_seconds(lambda: _peer_steps(peer), repeat=repeat) / STEPS
    fast = median_seconds(lambda: _learn(False), repeat=repeat)
    stepped = median_seconds(lambda: _learn(True), repeat=max(1, repeat // 2))
    return [
        row("load indicator: one near-empty compiled call", empty,
            notes="grows with machine load: compare rows only within one run"),
        row("cooperative step, 2 agents x 3-D, learned F_c (public step)", public,
            peer="movement_primitives DualCartesianDMP + distance coupling",
            peer_seconds=peer_step, target="< 10 us"),
        row("cooperative step, 2 agents x 3-D, learned F_c (compiled kernel)", kernel,
            peer="movement_primitives DualCartesianDMP + distance coupling",
            peer_seconds=peer_step),
        row("G-fig7 learning run, 10 epochs x 800 steps, compiled epochs", fast,
            peer="same run stepped through the Plant protocol", peer_seconds=stepped,
            target="<= 40 ms, the monotone check computed in every run"),
        *_check_rows(repeat),
    ]
