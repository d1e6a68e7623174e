"""The behaviours movement_primitives' own DMP tests pin down, checked on comotion's DMP.

Each test names the movement_primitives test (test/test_dmp.py) whose behaviour it checks;
the code is comotion's. Where numbers are compared, movement_primitives itself runs beside
comotion (skipped when it is not installed: it comes with the ``bench`` extra).

comotion's phase decays as exp(-alpha_x t / tau) with alpha_x = 2 by default; where a test
depends on the forcing term having vanished by the end (movement_primitives' phase is 0.01 at
the execution time), it uses ``alpha_x = ln 100`` to match that, and RK4 where
movement_primitives' rollout defaults to RK4.
"""

import math

import numpy as np
import pytest

from comotion.dmp import DMP

PEER_ALPHA_X = math.log(100.0)  # the phase reaches 0.01 at the execution time
# A new start and goal are reached at t = tau within movement_primitives' tolerance only with
# imitate(..., end_at_goal=True): the plain fit ends where the demonstration's end leaves it
# (1-D 1.9e-4 off, 2-D with 100 weights 1.3e-2 off, measured 2026-12-15), and that end error
# carries over unchanged to every new start and goal (the system is linear in y - g and the
# start's transient has decayed by tau). The constrained fit ends on the goal to 1e-9.


def _random_weights_dmp(dt, **options):
    dmp = DMP(1, 1.0, dt, 6, alpha_x=PEER_ALPHA_X, **options)
    dmp.configure(start_y=[0.0], goal_y=[1.0])
    dmp.weights = 200.0 * np.random.RandomState(0).randn(1, 6)
    return dmp


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_rollout_past_the_execution_time_at_a_coarse_dt_ends_at_the_goal(integrator):
    # movement_primitives: test_dmp1d (dt = 0.05, 200 x randn weights, run_t = 2 tau)
    dmp = _random_weights_dmp(0.05, integrator=integrator)
    T, Y = dmp.open_loop(run_t=2.0)
    assert T[0] == 0.0 and T[-1] == pytest.approx(2.0)
    assert Y.shape == (41, 1)
    np.testing.assert_allclose(Y[0], [0.0], atol=1e-12)
    np.testing.assert_allclose(Y[-1], [1.0], atol=1.5e-3)
    # 50 ms is above Euler's stable step of the default gains (34.5 ms): it was sub-stepped
    assert dmp.dt_ / dmp.n_sub_steps <= dmp.stable_step_bound() / 2.0


def test_steps_reach_the_goal_and_reset_starts_over():
    # movement_primitives: test_dmp_steps and test_dmp_reset
    dmp = DMP(1, 1.0, 0.01)
    dmp.configure(start_y=[0.0], goal_y=[1.0], start_yd=[0.0])
    for _ in range(2):
        dmp.reset()
        y, yd = np.zeros(1), np.zeros(1)
        y, yd = dmp.step(y, yd)
        assert np.linalg.norm(1.0 - y) > 1e-4
        for _ in range(100):
            y, yd = dmp.step(y, yd)
        assert np.linalg.norm(1.0 - y) < 1e-4


def test_1d_imitation_and_a_new_start_and_goal():
    # movement_primitives: test_dmp1d_imitation (dt = 1 ms, 30 weights, cos 2 pi t)
    T = np.arange(0.0, 1.0 + 0.0005, 0.001)
    Y_demo = np.cos(2 * np.pi * T)[:, np.newaxis]
    dmp = DMP(1, 1.0, 0.001, 30, alpha_x=PEER_ALPHA_X, integrator="rk4").imitate(
        T, Y_demo, end_at_goal=True)
    _, Y = dmp.open_loop()
    np.testing.assert_allclose(Y, Y_demo, atol=1.5e-2)
    dmp.configure(start_y=[1.0], goal_y=[0.5])
    _, Y = dmp.open_loop()
    np.testing.assert_allclose(Y[0], [1.0], atol=1.5e-4)
    np.testing.assert_allclose(Y[-1], [0.5], atol=1.5e-4)


def test_2d_imitation_and_a_new_start_and_goal():
    # movement_primitives: test_dmp2d_imitation (100 weights). This demonstration does not end
    # at rest (x moves at 7.9 m/s at t = 1 s) but is imitated as if it did: both libraries
    # stop it within the last 30 ms, where the rollout leaves the demonstration (up to 2.7 cm
    # here); before that it follows to movement_primitives' 1.5e-2.
    T = np.arange(0.0, 1.0 + 0.0005, 0.001)
    Y_demo = np.c_[np.cos(2.5 * np.pi * T), 0.5 + np.cos(1.5 * np.pi * T)]
    dmp = DMP(2, 1.0, 0.001, 100, alpha_x=PEER_ALPHA_X, integrator="rk4").imitate(
        T, Y_demo, end_at_goal=True)
    _, Y = dmp.open_loop()
    np.testing.assert_allclose(Y[:-30], Y_demo[:-30], atol=1.5e-2)
    np.testing.assert_allclose(Y[-1], Y_demo[-1], atol=1e-9)
    dmp.configure(start_y=[1.0, 1.5], goal_y=[0.2, 0.3])
    _, Y = dmp.open_loop(run_t=1.0)
    np.testing.assert_allclose(Y[0], [1.0, 1.5], atol=1.5e-4)
    np.testing.assert_allclose(Y[-1], [0.2, 0.3], atol=1.5e-3)


def test_rk4_is_closer_to_the_demonstration_than_euler():
    # movement_primitives: test_compare_integrators (at a 10 ms step, where it matters)
    T = np.arange(0.0, 1.0 + 0.005, 0.01)
    Y_demo = np.c_[np.cos(2.5 * np.pi * T), 0.5 + np.cos(1.5 * np.pi * T)]
    errors = {}
    for integrator in ("euler", "rk4"):
        dmp = DMP(2, 1.0, 0.01, 50, integrator=integrator).imitate(T, Y_demo)
        errors[integrator] = np.linalg.norm(dmp.open_loop()[1] - Y_demo)
    assert errors["rk4"] < errors["euler"]


def test_a_finer_int_dt_gives_the_same_path_at_the_control_samples():
    # movement_primitives: test_get_set_weights (dt = 1 ms, int_dt = 0.1 ms)
    T = np.linspace(0.0, 1.0, 1001)
    sigmoid = 0.5 * (np.tanh(1.5 * np.pi * (T - 0.5)) + 1.0)
    Y_demo = np.c_[np.full_like(T, 0.6), -0.2 + 0.4 * sigmoid]
    paths = []
    for int_dt in (None, 0.0001):
        dmp = DMP(2, 1.0, 0.001, 10, int_dt)
        dmp.imitate(T, Y_demo, allow_final_velocity=True)
        T2, Y2 = dmp.open_loop()
        np.testing.assert_allclose(T2, T, atol=1e-12)
        np.testing.assert_allclose(Y2, Y_demo, atol=1.5e-2)
        dmp.set_weights(dmp.get_weights())
        np.testing.assert_array_equal(dmp.open_loop()[1], Y2)
        paths.append(Y2)
    assert dmp.n_sub_steps == 10
    np.testing.assert_allclose(paths[1], paths[0], atol=2e-3)


def test_temporal_scaling_traces_the_same_path():
    # movement_primitives: test_temporal_scaling (tau 2 s demo; 1 s and 4 s rollouts)
    T = np.arange(0.0, 2.0 + 0.0005, 0.001)
    Y_demo = np.c_[np.cos(2.5 * np.pi * T), 0.5 + np.cos(1.5 * np.pi * T)]
    dmp = DMP(2, 2.0, 0.001, 100).imitate(T, Y_demo)
    _, Y2 = dmp.open_loop()
    dmp.execution_time_ = 1.0
    _, Y1 = dmp.open_loop()
    dmp.execution_time_ = 4.0
    _, Y4 = dmp.open_loop()
    assert np.linalg.norm(Y1 - Y2[::2]) / len(Y1) < 1e-3
    assert np.linalg.norm(Y2 - Y4[::2]) / len(Y2) < 1e-3


@pytest.mark.parametrize("dt", [0.01, 0.05])
def test_without_forcing_the_euler_path_matches_movement_primitives(dt):
    # the same transformation system (alpha_y = 25, beta_y = 6.25) and semi-implicit Euler at
    # movement_primitives' fixed int_dt = 1 ms: the two libraries' numbers agree
    mp_dmp = pytest.importorskip("movement_primitives.dmp")
    peer = mp_dmp.DMP(n_dims=2, execution_time=1.0, dt=dt, n_weights_per_dim=6, int_dt=0.001)
    peer.configure(start_y=np.array([0.0, 0.2]), goal_y=np.array([0.3, -0.1]))
    T_peer, Y_peer = peer.open_loop(step_function="euler")
    ours = DMP(2, 1.0, dt, 6, 0.001, alpha_z=25.0, beta_z=6.25)
    ours.configure(start_y=[0.0, 0.2], goal_y=[0.3, -0.1])
    T_ours, Y_ours = ours.open_loop()
    np.testing.assert_allclose(T_ours, T_peer, atol=1e-12)
    np.testing.assert_allclose(Y_ours, Y_peer, atol=1e-9)
