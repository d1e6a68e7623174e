"""The one DMP contract: settable dt_ / execution_time_, n_steps, configure never resets."""

import numpy as np
import pytest

from comotion import InvalidInputError
from comotion.dmp import DMP, MAX_ALPHA_X, CartesianDMP, TimeDMP, exponential_phase_basis, kernels


def _demo_dmp(integrator="rk4", dt=0.01, int_dt=None):
    T = np.linspace(0.0, 1.0, 101)
    Y = np.c_[np.sin(np.pi * T) + T, T**2]
    dmp = DMP(2, 1.0, dt, 15, int_dt, integrator=integrator)
    return dmp.imitate(T, Y)


def test_setting_dt_changes_the_rollout_sampling_and_not_the_path():
    dmp = _demo_dmp()
    T_old, Y_old = dmp.open_loop()
    dmp.dt_ = 0.001
    T_new, Y_new = dmp.open_loop()
    assert dmp.n_steps == 1000 == len(T_new) - 1
    np.testing.assert_allclose(T_new, np.arange(1001) * 0.001, atol=1e-12)
    assert T_new[-1] == pytest.approx(1.0)
    # the same movement at both periods, within RK4's integration error at 10 ms
    np.testing.assert_allclose(Y_new[::10], Y_old, atol=2e-3)
    assert np.max(np.abs(Y_new[::10] - Y_old)) > 0.0  # it really integrated at 1 ms


def test_a_coarser_dt_is_sub_stepped_at_the_kept_int_dt():
    dmp = _demo_dmp(integrator="euler", dt=0.01, int_dt=0.005)
    assert dmp.n_sub_steps == 2
    _, Y_fine = dmp.open_loop()
    dmp.dt_ = 0.02
    assert (dmp.n_sub_steps, dmp.int_dt, dmp.n_steps) == (4, 0.005, 50)
    _, Y_coarse = dmp.open_loop()
    # same integration step 5 ms: the coarse samples are every other fine sample
    np.testing.assert_allclose(Y_coarse, Y_fine[::2], rtol=0.0, atol=1e-12)
    dmp.dt_ = 0.001
    assert dmp.n_sub_steps == 1


def test_setting_dt_takes_effect_at_the_next_step():
    dmp = _demo_dmp()
    y, yd = dmp.start_y.copy(), dmp.start_yd.copy()
    y, yd = dmp.step(y, yd)
    assert dmp.t == pytest.approx(0.01)
    dmp.dt_ = 0.002
    dmp.step(y, yd)
    assert dmp.t == pytest.approx(0.012)


def test_doubled_execution_time_traces_the_same_path():
    dmp = _demo_dmp(int_dt=0.02)  # one sub-step at both periods below
    dmp.configure(start_yd=np.zeros(2))  # a start velocity would not scale with tau
    _, Y = dmp.open_loop()
    dmp.execution_time_ = 2.0
    T2, Y2 = dmp.open_loop()
    assert dmp.n_steps == 200 and T2[-1] == pytest.approx(2.0)
    np.testing.assert_allclose(Y2[::2], Y, atol=2e-3)
    # with the period doubled too, the discrete updates are the same ones
    dmp.dt_ = 0.02
    _, Y3 = dmp.open_loop()
    np.testing.assert_allclose(Y3, Y, rtol=0.0, atol=1e-12)


def test_setters_validate_before_changing_anything():
    dmp = _demo_dmp()
    with pytest.raises(InvalidInputError, match="dt must be a number > 0, got -1.0"):
        dmp.dt_ = -1.0
    with pytest.raises(InvalidInputError, match="execution_time must be a number > 0"):
        dmp.execution_time_ = 0.0
    assert (dmp.dt_, dmp.execution_time_) == (0.01, 1.0)


@pytest.mark.parametrize("make", [lambda: _demo_dmp(), lambda: TimeDMP(2, 100.0, 1.0)])
def test_configure_is_keyword_only_and_never_resets(make):
    dmp = make()
    with pytest.raises(TypeError):
        dmp.configure(np.zeros(2))  # type: ignore[misc]
    dmp.configure(start_y=[0.0, 0.0], goal_y=[1.0, 1.0])
    dmp.reset()
    y, yd = dmp.start_y.copy(), np.zeros(2)
    for _ in range(5):
        y, yd = dmp.step(y, yd)
    t = dmp.t
    dmp.configure(start_y=[5.0, 5.0], goal_y=[2.0, 2.0])
    assert dmp.t == t  # the state is kept ...
    dmp.reset()
    assert dmp.t == 0.0  # ... until reset
    _, Y = dmp.open_loop()
    np.testing.assert_array_equal(Y[0], [5.0, 5.0])


def test_time_dmp_setters_resample_the_same_moving_goal():
    dmp = TimeDMP(1, execution_time=100.0, dt=1.0)
    dmp.configure(start_y=[0.0], goal_y=[10.0])
    _, _, _, R = dmp.rollout()
    assert dmp.n_steps == 100
    dmp.dt_ = 0.5
    T, _, _, R_half = dmp.rollout()
    assert dmp.n_steps == 200 and len(T) == 201 and T[-1] == pytest.approx(100.0)
    np.testing.assert_allclose(R_half[::2], R, atol=1e-9)
    dmp.dt_ = 1.0
    dmp.execution_time_ = 200.0
    _, _, _, R_long = dmp.rollout()
    np.testing.assert_allclose(R_long[::2], R, atol=1e-9)


def test_time_dmp_goal_change_applies_at_the_next_step_without_reset():
    dmp = TimeDMP(1, execution_time=10.0, dt=1.0)
    dmp.configure(start_y=[0.0], goal_y=[10.0])
    dmp.reset()
    y, yd = dmp.step(np.zeros(1), np.zeros(1))
    dmp.configure(goal_y=[-10.0])
    for _ in range(9):
        y, yd = dmp.step(y, yd)
    assert dmp.t == 10.0
    np.testing.assert_allclose(dmp.goal_path, [-8.0])  # 1 s towards +10, 9 s towards -10


def test_named_layouts_cover_the_buffer():
    layout = kernels.packed_layout(3, 7)
    assert layout.params == slice(0, kernels.N_PARAMS)
    assert layout.size == layout.basis.stop
    assert layout.state.stop - layout.state.start == kernels.N_STATE_ROWS * 3
    assert layout.weights.stop - layout.weights.start == 3 * 7
    dmp = DMP(3, n_weights_per_dim=7)
    assert dmp.kernel_buffer.shape == (layout.size,)
    assert dmp.kernel_buffer[kernels.Param.TAU] == dmp.execution_time_
    assert dmp.kernel_buffer[kernels.Param.DT] == dmp.dt_
    assert int(kernels.Status.OK) == 0 and int(kernels.Status.NON_FINITE_INPUT) == 1


@pytest.mark.parametrize("make", [
    lambda a: DMP(2, alpha_x=a),
    lambda a: CartesianDMP(alpha_x=a),
    lambda a: exponential_phase_basis(10, a),
])
def test_a_phase_decay_rate_whose_widths_overflow_is_refused(make):
    """exp(-alpha_x) spacing squared underflows past alpha_x ~ 350: the widths would be inf."""
    with pytest.raises(InvalidInputError,
                       match=r"^alpha_x must be a number > 0 and <= 100, got 474\.0$"):
        make(474.0)
    centers, widths = exponential_phase_basis(1000, MAX_ALPHA_X)
    assert np.all(np.isfinite(widths)) and np.all(centers > 0.0)
