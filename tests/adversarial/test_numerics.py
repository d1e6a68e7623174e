"""Numbers that used to come out wrong without a word: overflow, divergence, NaN.

Each test failed before the fix: a DMP at a coarse control period diverged (5.4e4 m for a
0.3 m goal), and G-fig7's ILC at L = 3 or 6 reported "stable" and grew to 494 m / 5.6e19 m.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from comotion import ConvergenceError, InvalidInputError, UnstableConfigurationWarning
from comotion.dmp import DMP, STABILITY_MARGIN, TimeDMP, stable_step_bound
from comotion.experiments import g_fig7
from comotion.sim.ideal import IdealPlant


# -- item 7: sub-steps from the stability bound ----------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("integrator", ["euler", "rk4"])
@pytest.mark.parametrize("dt", [0.05, 0.1, 0.2])
def test_a_coarse_control_period_reaches_the_goal(integrator, dt):
    dmp = DMP(1, 1.0, dt, integrator=integrator)
    dmp.configure(goal_y=[0.3])
    _, Y = dmp.open_loop(run_t=20.0)  # 3e150 on a long run before
    assert np.all(np.abs(Y) <= 0.3 + 1e-9)
    assert Y[-1, 0] == pytest.approx(0.3, abs=1e-9)


def test_the_step_loop_at_a_coarse_period_stays_bounded():
    dmp = DMP(1, 1.0, 0.05)
    dmp.configure(goal_y=[0.3])
    y, yd = dmp.start_y.copy(), dmp.start_yd.copy()
    for _ in range(200):  # raised "last_y ... must be finite" before: blamed the caller
        y, yd = dmp.step(y, yd)
    assert y[0] == pytest.approx(0.3, abs=1e-9)


def test_the_automatic_sub_step_keeps_the_margin_below_the_bound():
    for dt in (0.001, 0.01, 0.05, 0.3):
        for integrator in ("euler", "rk4"):
            dmp = DMP(2, 1.0, dt, integrator=integrator)
            h = dmp.dt_ / dmp.n_sub_steps
            assert h <= dmp.stable_step_bound() / STABILITY_MARGIN * (1 + 1e-12)
            # and no more sub-steps than the margin needs
            assert dmp.n_sub_steps == 1 or dt / (dmp.n_sub_steps - 1) > (
                dmp.stable_step_bound() / STABILITY_MARGIN)


@pytest.mark.parametrize(("args", "message"), [
    ((0.0, 48.0, 1.0), "stiffness must be a number > 0, got 0.0"),
    ((576.0, -1.0, 1.0), "damping must be a number >= 0, got -1.0"),
    ((576.0, 48.0, 0.0), "time_constant must be a number > 0, got 0.0"),
    ((576.0, 48.0, 1.0, "rk5"), "integrator must be one of 'euler', 'rk4', got 'rk5'"),
])
def test_the_stability_bound_refuses_gains_without_a_bound(args, message):
    # before: K = 0 divided by zero, D < 0 took a square root of a negative number, and an
    # unknown integrator was silently taken for RK4
    with pytest.raises(InvalidInputError, match=f"^{message}$"):
        stable_step_bound(*args)


def test_the_euler_bound_is_where_the_discrete_map_stops_decaying():
    dmp = DMP(1, 1.0, 0.01, alpha_z=48.0, beta_z=12.0)
    bound = dmp.stable_step_bound()
    assert bound == pytest.approx(4.0 / (48.0 + np.sqrt(48.0**2 + 4 * 48.0 * 12.0)))
    K, D = 48.0 * 12.0, 48.0
    for a, expect_stable in ((0.999 * bound, True), (1.001 * bound, False)):
        M = np.array([[1 - a * a * K, a * (1 - a * D)], [-a * K, 1 - a * D]])
        assert bool(np.max(np.abs(np.linalg.eigvals(M))) < 1.0) is expect_stable


def test_the_rk4_bound_is_where_rk4_stops_decaying():
    dmp = DMP(1, 1.0, 0.01, alpha_z=48.0, beta_z=12.0, integrator="rk4")
    bound = dmp.stable_step_bound()
    assert bound == pytest.approx(2.785 / 24.0, rel=1e-3)  # double eigenvalue -24 / tau
    below = DMP(1, 1.0, 2 * 0.98 * bound, int_dt=0.98 * bound, integrator="rk4")
    below.configure(goal_y=[1.0])
    assert below.n_sub_steps == 2
    Y = below.open_loop(run_t=20.0)[1][:, 0]
    # just below the bound the modes decay slowly, but they decay
    assert abs(Y[-1] - 1.0) < 1e-3 and abs(Y[-1] - 1.0) < abs(Y[len(Y) // 2] - 1.0)
    with pytest.raises(InvalidInputError, match=r"stability bound 0\.1161 s of 'rk4'"):
        DMP(1, 1.0, 2 * 1.02 * bound, int_dt=1.02 * bound, integrator="rk4")


def test_an_unstable_explicit_int_dt_is_refused_with_the_bound():
    message = (r"int_dt must give a sub-step below the stability bound 0\.03452 s of 'euler' at"
               r" alpha_z=48, beta_z=12 \(execution_time 1 s\), got int_dt=0\.05 s \(sub-step"
               r" 0\.05 s at dt=0\.05 s\); pass a smaller int_dt or int_dt=None")
    with pytest.raises(InvalidInputError, match=message):
        DMP(1, 1.0, 0.05, int_dt=0.05)


def test_setters_re_plan_the_sub_steps():
    dmp = DMP(1, 1.0, 0.01)
    assert dmp.n_sub_steps == 1
    dmp.dt_ = 0.1
    assert dmp.n_sub_steps == 6  # 0.1 / (0.0345 / 2) = 5.8
    dmp.dt_ = 0.01
    dmp.execution_time_ = 0.2  # the bound scales with tau: 6.9 ms, 3.45 ms with the margin
    assert dmp.n_sub_steps == 3
    dmp.configure(goal_y=[0.3])
    assert dmp.open_loop()[1][-1, 0] == pytest.approx(0.3, abs=2e-3)


def test_a_shorter_execution_time_that_makes_an_explicit_int_dt_unstable_is_refused():
    dmp = DMP(1, 1.0, 0.01, int_dt=0.01)
    with pytest.raises(InvalidInputError, match=r"int_dt must give a sub-step below the"
                       r" stability bound 0\.006904 s .*\(execution_time 0\.2 s\)"):
        dmp.execution_time_ = 0.2
    assert dmp.execution_time_ == 1.0 and dmp.n_sub_steps == 1  # nothing changed
    T = np.linspace(0.0, 0.2, 21)
    with pytest.raises(InvalidInputError, match="int_dt must give a sub-step below"):
        dmp.imitate(T, np.c_[T**2])
    assert dmp.execution_time_ == 1.0


@pytest.mark.parametrize("make", [lambda: DMP(1, 1.0, 1.0), lambda: DMP(1, 0.5, 0.7)])
def test_dt_at_or_above_the_execution_time_is_an_error(make):
    with pytest.raises(InvalidInputError, match=r"dt must be < execution_time"):
        make()


def test_setting_dt_above_the_execution_time_is_an_error_and_changes_nothing():
    dmp = DMP(1, 1.0, 0.01)
    with pytest.raises(InvalidInputError, match=r"dt must be < execution_time \(1 s\), got 2 s"):
        dmp.dt_ = 2.0
    with pytest.raises(InvalidInputError, match=r"dt must be < execution_time \(0.005 s\)"):
        dmp.execution_time_ = 0.005
    assert (dmp.dt_, dmp.execution_time_) == (0.01, 1.0)


@pytest.mark.parametrize("make", [lambda: DMP(1, 1.0, 0.1), lambda: TimeDMP(1, 1.0, 0.1)])
def test_a_rollout_shorter_than_half_a_period_is_an_error_not_empty(make):
    with pytest.raises(InvalidInputError, match=r"run_t must be at least half the control"
                       r" period dt_=0.1 s, got 0.04 s"):
        make().open_loop(run_t=0.04)


def test_a_stiff_time_dmp_at_a_coarse_period_is_sub_stepped():
    dmp = TimeDMP(1, 1.0, 0.05, alpha=200.0)  # Euler bound 4 / (200 + 283) = 8.3 ms
    assert dmp.n_sub_steps == 13
    dmp.configure(start_y=[0.0], goal_y=[0.3])
    _, Y = dmp.open_loop(run_t=3.0)
    assert np.all(np.isfinite(Y)) and Y[-1, 0] == pytest.approx(0.3, abs=1e-6)
    with pytest.raises(InvalidInputError, match=r"stability bound 0.008284 s of semi-implicit"
                       r" Euler at alpha=200, beta=50, got int_dt=0.01 s"):
        TimeDMP(1, 1.0, 0.05, int_dt=0.01, alpha=200.0)


def test_an_overflowing_state_from_finite_inputs_is_reported_as_divergence():
    dmp = DMP(1, 1.0, 0.01)
    message = r"the DMP state diverged to NaN or inf from finite inputs"
    with pytest.raises(ConvergenceError, match=message):
        dmp.step([1e308], [1e308])  # finite, but the spring overflows
    dmp.weights = np.full((1, 10), 1e308)
    with pytest.raises(ConvergenceError, match=message):
        dmp.open_loop()
    time_dmp = TimeDMP(1, 1.0, 0.01, alpha_w=100.0)
    time_dmp.weights = np.full((1, 10), 1e308)
    with pytest.raises(ConvergenceError, match=message):
        time_dmp.open_loop()


# -- item 8: ILC that is "stable" by rho and diverges -------------------------------------------
def _fig7_learn(l: float, epochs: int = 40):
    params = dataclasses.replace(g_fig7.GFig7Params(), l=l, epochs=epochs)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        records, learner = g_fig7.learn(params, 0.0, np.random.default_rng(0))
    messages = [str(w.message) for w in caught if w.category is UnstableConfigurationWarning]
    return records, learner, messages


@pytest.mark.slow
@pytest.mark.parametrize("l", [3.0, 6.0])
def test_fig7_at_a_high_gain_stops_as_diverged_and_warns(l):
    records, learner, messages = _fig7_learn(l)
    prediction = learner.stability()
    assert prediction.stable and prediction.rho < 1.0  # what it reported before
    assert not prediction.monotone and prediction.norm_bound > 1.0
    assert any("can grow before they converge" in m for m in messages)
    assert learner.status_ == "diverged" and len(records) < 40
    assert learner.diverged_epoch_ == len(records) + 1
    assert any(f"ILC diverged at epoch {learner.diverged_epoch_}" in m for m in messages)
    assert all(np.isfinite(r.rms_error) for r in records)
    assert max(r.rms_error for r in records) <= 100.0 * records[0].rms_error
    # the learned term is the one that ran the last epoch within the bound
    plant = IdealPlant(2, 3, 0.005)
    assert learner.execute(plant).rms_error == pytest.approx(records[-1].rms_error, rel=1e-9)
    assert learner.learn(plant, 3) == []  # learns nothing more until reset


def test_fig7_at_the_paper_gain_converges_without_a_warning():
    records, learner, messages = _fig7_learn(1.0, epochs=10)
    assert messages == []
    assert learner.status_ == "learning" and len(records) == 10
    assert learner.stability().monotone
    assert records[-1].rms_error < 0.1 * records[0].rms_error


def test_the_divergence_factor_is_validated():
    _, learner, _ = _fig7_learn(1.0, epochs=1)
    with pytest.raises(InvalidInputError, match=r"divergence_factor must be a number > 1"):
        type(learner)(learner.coupled, divergence_factor=1.0)
