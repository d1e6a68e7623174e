"""Behaviour of the Cartesian (full-pose) DMP: imitation, goals, temporal scaling, unit
quaternions, hemisphere, agreement with movement_primitives, bad input."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pytransform3d import rotations as pr

from comotion import ConvergenceError, InvalidInputError
from comotion.dmp import DMP, CartesianDMP
from comotion.dmp import kernels as K


def pose_demo(duration=1.0, dt=0.01, turn=1.0):
    """A smooth pose demonstration: positions and a rotation about a turning axis."""
    T = np.arange(0.0, duration + 0.5 * dt, dt)
    s = T / duration
    blend = 10 * s**3 - 15 * s**4 + 6 * s**5
    Y = np.empty((len(T), 7))
    Y[:, 0] = 0.4 * blend
    Y[:, 1] = 0.1 * np.sin(np.pi * s) ** 2
    Y[:, 2] = -0.2 * blend
    for i in range(len(T)):
        rotvec = turn * np.array([1.2 * blend[i], 0.4 * np.sin(np.pi * s[i]), -0.6 * blend[i]])
        Y[i, 3:] = pr.quaternion_from_compact_axis_angle(rotvec)
    return T, Y


def angles(Q1, Q2):
    return np.array([pr.quaternion_dist(a, b) for a, b in zip(Q1, Q2, strict=True)])


def rms(values):
    return float(np.sqrt(np.mean(np.square(values))))


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_imitation_of_orientation_demonstration(integrator):
    T, Y = pose_demo()
    dmp = CartesianDMP(execution_time=1.0, dt=0.01, n_weights_per_dim=20, int_dt=0.001,
                       integrator=integrator)
    dmp.imitate(T, Y)
    _, P = dmp.open_loop()
    angle_rms = rms(angles(P[:, 3:], Y[:, 3:]))
    position_rms = rms(np.linalg.norm(P[:, :3] - Y[:, :3], axis=1))
    print(f"{integrator}: quaternion RMS angle error {angle_rms:.4g} rad over a"
          f" {pr.quaternion_dist(Y[0, 3:], Y[-1, 3:]):.3g} rad turn, position RMS"
          f" {position_rms:.3g} m")
    assert angle_rms < 0.01  # rad, of a 1.4 rad turn
    assert position_rms < 0.005  # m, of a 0.45 m path


def test_imitate_returns_self_and_sets_start_goal_and_duration():
    T, Y = pose_demo(duration=2.0)
    dmp = CartesianDMP()
    assert dmp.imitate(T, Y) is dmp
    np.testing.assert_allclose(dmp.start_y, Y[0], atol=1e-15)
    np.testing.assert_allclose(dmp.goal_y, Y[-1], atol=1e-15)
    assert dmp.execution_time_ == pytest.approx(2.0)
    assert dmp.weights.shape == (6, 10)


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_new_goal_orientation_is_reached(integrator):
    T, Y = pose_demo()
    dmp = CartesianDMP(n_weights_per_dim=20, integrator=integrator).imitate(T, Y)
    goal = np.concatenate([[0.1, -0.3, 0.5], pr.quaternion_from_compact_axis_angle(
        [-0.5, 1.5, 0.3])])
    dmp.configure(goal_y=goal)
    _, P = dmp.open_loop(run_t=8.0)  # the forcing term has vanished (x < 1e-6)
    assert pr.quaternion_dist(P[-1, 3:], goal[3:]) < 1e-4
    np.testing.assert_allclose(P[-1, :3], goal[:3], atol=1e-4)


def test_goal_quaternion_sign_is_irrelevant():
    T, Y = pose_demo()
    dmp = CartesianDMP(n_weights_per_dim=20).imitate(T, Y)
    _, P = dmp.open_loop()
    flipped = Y[-1].copy()
    flipped[3:] *= -1.0
    dmp.configure(goal_y=flipped)
    _, P_flipped = dmp.open_loop()
    np.testing.assert_allclose(P_flipped, P, atol=1e-12)


def test_temporal_scaling_is_exact_with_the_period_scaled():
    T, Y = pose_demo()
    for integrator in ("euler", "rk4"):
        dmp = CartesianDMP(dt=0.01, n_weights_per_dim=20, integrator=integrator).imitate(T, Y)
        dmp.configure(start_yd=np.zeros(6))  # a start velocity would not scale with tau
        _, P1 = dmp.open_loop()
        slow = CartesianDMP(execution_time=2.0, dt=0.02, n_weights_per_dim=20,
                            integrator=integrator)
        slow.weights = dmp.weights
        slow.configure(start_y=dmp.start_y, goal_y=dmp.goal_y)
        T2, P2 = slow.open_loop()
        assert T2[-1] == pytest.approx(2.0)
        np.testing.assert_array_equal(P2, P1)


def test_temporal_scaling_traces_the_same_path_at_twice_the_time():
    T, Y = pose_demo()
    dmp = CartesianDMP(dt=0.002, n_weights_per_dim=20, integrator="rk4").imitate(T, Y)
    dmp.configure(start_yd=np.zeros(6))
    _, P1 = dmp.open_loop()
    dmp.execution_time_ = 2.0
    _, P2 = dmp.open_loop()
    assert len(P2) == 2 * len(P1) - 1
    np.testing.assert_allclose(P2[::2, :3], P1[:, :3], atol=1e-7)
    assert angles(P2[::2, 3:], P1[:, 3:]).max() < 1e-7


@pytest.mark.slow
def test_unit_norm_to_1e_12_over_long_rollouts():
    T, Y = pose_demo()
    for integrator in ("euler", "rk4"):
        dmp = CartesianDMP(dt=0.001, n_weights_per_dim=20, integrator=integrator)
        dmp.imitate(T, Y)
        dmp.dt_ = 0.001
        _, P = dmp.open_loop(run_t=100.0)  # 100 000 steps
        assert np.abs(np.linalg.norm(P[:, 3:], axis=1) - 1.0).max() < 1e-12
    # stepwise, the goal kept 1 rad ahead about a fixed axis: keeps turning for 50 000 steps
    dmp = CartesianDMP(dt=0.001, n_weights_per_dim=20).imitate(T, Y)
    y, yd = dmp.start_y.copy(), dmp.start_yd.copy()
    ahead = pr.quaternion_from_compact_axis_angle(np.array([0.6, -0.48, 0.64]))
    worst, turned = 0.0, 0.0
    for _ in range(50_000):
        dmp.configure(goal_y=np.concatenate([y[:3], pr.concatenate_quaternions(ahead, y[3:])]))
        y_next, yd = dmp.step(y, yd)
        turned += pr.quaternion_dist(y[3:], y_next[3:])
        y = y_next
        worst = max(worst, abs(float(np.linalg.norm(y[3:])) - 1.0))
    assert turned > 100.0  # rad: many full turns
    assert worst < 1e-12


def test_rollout_stays_on_one_hemisphere():
    start = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    # a 170 degree turn, the goal given on the opposite hemisphere
    goal = np.concatenate([[0.2, 0.0, 0.0], -pr.quaternion_from_compact_axis_angle(
        [0.0, 0.0, np.radians(170.0)])])
    dmp = CartesianDMP(execution_time=1.0, dt=0.005, integrator="rk4")
    dmp.configure(start_y=start, goal_y=goal)
    _, P = dmp.open_loop(run_t=3.0)
    Q = P[:, 3:]
    assert np.all(np.sum(Q[1:] * Q[:-1], axis=1) > 0.0)
    assert np.all(Q @ start[3:] > 0.0)
    assert pr.quaternion_dist(Q[-1], goal[3:]) < 1e-3


def test_demonstration_sign_flips_are_removed():
    T, Y = pose_demo()
    flipped = Y.copy()
    flipped[1::2, 3:] *= -1.0
    a = CartesianDMP(n_weights_per_dim=20).imitate(T, Y)
    b = CartesianDMP(n_weights_per_dim=20).imitate(T, flipped)
    np.testing.assert_allclose(b.weights, a.weights, rtol=1e-9, atol=1e-9)


def test_rk4_is_fourth_order_and_euler_first_order():
    T, Y = pose_demo()

    def final_pose(integrator, int_dt):
        dmp = CartesianDMP(dt=0.02, n_weights_per_dim=20, int_dt=int_dt, integrator=integrator)
        dmp.imitate(T, Y)
        return dmp.open_loop()[1][-1]

    reference = final_pose("rk4", 0.02 / 256)
    for integrator, lo in (("euler", 1.6), ("rk4", 10.0)):
        errors = []
        for int_dt in (0.02 / 8, 0.02 / 16):
            pose = final_pose(integrator, int_dt)
            errors.append(pr.quaternion_dist(pose[3:], reference[3:]))
        assert errors[0] / errors[1] > lo, (integrator, errors)


def test_step_passback_matches_the_compiled_rollout():
    T, Y = pose_demo()
    for integrator in ("euler", "rk4"):
        dmp = CartesianDMP(n_weights_per_dim=20, integrator=integrator).imitate(T, Y)
        _, P = dmp.open_loop()
        dmp.reset()
        y, yd = dmp.start_y.copy(), dmp.start_yd.copy()
        stepped = [y]
        for _ in range(dmp.n_steps):
            y, yd = dmp.step(y, yd)
            stepped.append(y)
        np.testing.assert_allclose(np.array(stepped), P, atol=1e-13)


def test_angular_velocity_coupling_turns_about_its_axis():
    dmp = CartesianDMP(execution_time=1.0, dt=0.01)
    still = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    dmp.configure(start_y=still, goal_y=still)
    dmp.reset()
    y, yd = dmp.step(still, np.zeros(6), velocity_coupling=[0, 0, 0, 0, 0, 0.5])
    # tau dq/dt = 1/2 (eta + C) q with eta = 0: the turn is C dt / tau about z
    expected = pr.quaternion_from_compact_axis_angle([0.0, 0.0, 0.5 * 0.01])
    np.testing.assert_allclose(y[3:], expected, atol=1e-15)
    np.testing.assert_allclose(yd[3:], [0.0, 0.0, 0.5], atol=1e-15)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=7, max_size=7))
def test_quaternion_kernels_match_pytransform3d(values):
    rng = np.random.default_rng(abs(hash(tuple(values))) % 2**32)
    q = pr.random_quaternion(rng)
    g = pr.random_quaternion(rng)
    error = np.empty(3)
    K.rotation_error(g, q, error)
    expected = pr.compact_axis_angle_from_quaternion(
        pr.concatenate_quaternions(g, pr.q_conj(q)))
    np.testing.assert_allclose(pr.quaternion_from_compact_axis_angle(error),
                               pr.quaternion_from_compact_axis_angle(expected), atol=1e-12)
    assert np.linalg.norm(error) <= np.pi + 1e-12
    r = np.array(values[:3]) * 0.5
    out = np.empty(4)
    K.rotate_by_vector(r[0], r[1], r[2], q, out)
    np.testing.assert_allclose(out, pr.concatenate_quaternions(
        pr.quaternion_from_compact_axis_angle(r), q), atol=1e-14)


def test_to_dict_round_trip_and_get_params_holds_constructor_arguments_only():
    T, Y = pose_demo()
    dmp = CartesianDMP(n_weights_per_dim=15, integrator="rk4", alpha_z=30.0).imitate(T, Y)
    copy = CartesianDMP.from_dict(dmp.to_dict())
    np.testing.assert_array_equal(copy.open_loop()[1], dmp.open_loop()[1])
    params = dmp.get_params()
    assert CartesianDMP(**params).get_params() == params
    assert not {"weights", "start_y", "goal_y"} & set(params)
    assert not hasattr(CartesianDMP, "from_params")


def test_from_dict_rejects_a_state_with_wrong_fields_or_weights():
    state = CartesianDMP(n_weights_per_dim=4).to_dict()
    with pytest.raises(InvalidInputError, match=r"^CartesianDMP state must have the fields .*"
                       r"missing \['goal_y'\], unknown \['goal'\]$"):
        CartesianDMP.from_dict({**{k: v for k, v in state.items() if k != "goal_y"},
                                "goal": state["goal_y"]})
    with pytest.raises(InvalidInputError,
                       match=r"^weights must have shape \(6, 4\), got \(3, 4\)$"):
        CartesianDMP.from_dict({**state, "weights": np.zeros((3, 4))})


# -- bad input: one clear line each, nothing changes ---------------------------------------
def _snapshot(dmp):
    return dmp.kernel_buffer.copy(), dmp.start_y.copy(), dmp.goal_y.copy()


def _unchanged(dmp, snapshot):
    buffer, start, goal = snapshot
    np.testing.assert_array_equal(dmp.kernel_buffer, buffer)
    np.testing.assert_array_equal(dmp.start_y, start)
    np.testing.assert_array_equal(dmp.goal_y, goal)


def test_non_unit_goal_quaternion_is_rejected():
    dmp = CartesianDMP()
    before = _snapshot(dmp)
    with pytest.raises(InvalidInputError, match=r"^goal_y must hold a unit quaternion \(qw, qx,"
                       r" qy, qz\) in entries 3-6, got norm 2$"):
        dmp.configure(goal_y=[0, 0, 0, 2.0, 0, 0, 0], start_y=[0, 0, 0, 1, 0, 0, 0])
    _unchanged(dmp, before)


def test_nan_quaternion_in_demonstration_is_rejected():
    T, Y = pose_demo()
    Y[5, 4] = np.nan
    dmp = CartesianDMP()
    before = _snapshot(dmp)
    with pytest.raises(InvalidInputError, match=r"^Y must contain only finite values, found 1"
                       r" NaN or inf$"):
        dmp.imitate(T, Y)
    _unchanged(dmp, before)


def test_non_unit_quaternion_in_demonstration_is_rejected():
    T, Y = pose_demo()
    Y[7, 3:] *= 1.01
    dmp = CartesianDMP()
    before = _snapshot(dmp)
    with pytest.raises(InvalidInputError, match=r"^Y must hold unit quaternions \(qw, qx, qy,"
                       r" qz\) in columns 3-6, row 7 has norm 1.01$"):
        dmp.imitate(T, Y)
    _unchanged(dmp, before)


def test_wrong_shapes_are_rejected():
    dmp = CartesianDMP()
    before = _snapshot(dmp)
    with pytest.raises(InvalidInputError, match=r"^Y must have 7 column\(s\) \(n_dims\), got 6$"):
        dmp.imitate(np.linspace(0, 1, 20), np.zeros((20, 6)))
    with pytest.raises(InvalidInputError, match=r"^last_y must have shape \(7,\), got \(6,\)$"):
        dmp.step(np.zeros(6), np.zeros(6))
    with pytest.raises(InvalidInputError, match=r"^last_yd must have shape \(6,\), got \(7,\)$"):
        dmp.step(dmp.start_y, np.zeros(7))
    with pytest.raises(InvalidInputError,
                       match=r"^velocity_coupling must have shape \(6,\), got \(3,\)$"):
        dmp.step(dmp.start_y, np.zeros(6), velocity_coupling=np.zeros(3))
    _unchanged(dmp, before)


def test_non_unit_or_nan_step_inputs_are_rejected():
    dmp = CartesianDMP()
    before = _snapshot(dmp)
    with pytest.raises(InvalidInputError, match=r"^last_y must hold a unit quaternion \(qw, qx,"
                       r" qy, qz\) in entries 3-6, got norm 0.5$"):
        dmp.step(np.array([0, 0, 0, 0.5, 0, 0, 0.0]), np.zeros(6))
    with pytest.raises(InvalidInputError, match=r"^last_y, last_yd and the coupling inputs must"
                       r" be finite, got NaN or inf$"):
        dmp.step(np.array([0, 0, 0, np.nan, 0, 0, 0.0]), np.zeros(6))
    with pytest.raises(InvalidInputError, match=r"^last_y, last_yd and the coupling inputs must"
                       r" be finite, got NaN or inf$"):
        dmp.step(dmp.start_y, np.zeros(6), acceleration_coupling=[0, 0, 0, np.inf, 0, 0])
    _unchanged(dmp, before)


# -- agreement with movement_primitives ------------------------------------------------------
def test_agrees_with_movement_primitives_cartesian_dmp():
    mp_dmp = pytest.importorskip("movement_primitives.dmp")
    T, Y = pose_demo(dt=0.005)
    peer = mp_dmp.CartesianDMP(execution_time=1.0, dt=0.005, n_weights_per_dim=20,
                               int_dt=0.0005)
    peer.imitate(T, Y)
    _, P_peer = peer.open_loop()
    ours = CartesianDMP(execution_time=1.0, dt=0.005, n_weights_per_dim=20, int_dt=0.0005,
                        alpha_z=float(peer.alpha_y[0]), beta_z=float(peer.beta_y[0]),
                        alpha_x=peer.forcing_term_pos.alpha_z, integrator="rk4")
    ours.imitate(T, Y)
    _, P = ours.open_loop()
    n = min(len(P), len(P_peer))
    between = angles(P[:n, 3:], P_peer[:n, 3:])
    ours_to_demo = rms(angles(P[:n, 3:], Y[:n, 3:]))
    peer_to_demo = rms(angles(P_peer[:n, 3:], Y[:n, 3:]))
    print(f"RMS angle to demo: comotion {ours_to_demo:.4g} rad, movement_primitives"
          f" {peer_to_demo:.4g} rad; max between them {between.max():.4g} rad")
    assert between.max() < 0.05
    assert ours_to_demo < 0.01 and peer_to_demo < 0.03
    np.testing.assert_allclose(P[:n, :3], P_peer[:n, :3], atol=0.01)
    # both end near the demonstrated goal orientation at t = tau
    assert pr.quaternion_dist(P[-1, 3:], Y[-1, 3:]) < 0.03
    assert pr.quaternion_dist(P_peer[-1, 3:], Y[-1, 3:]) < 0.03


def test_skill_file_round_trip(tmp_path):
    from comotion.io import load_skill, save_skill

    T, Y = pose_demo()
    dmp = CartesianDMP(n_weights_per_dim=12).imitate(T, Y)
    save_skill(tmp_path / "pose.json", dmp)
    loaded = load_skill(tmp_path / "pose.json")
    assert isinstance(loaded, CartesianDMP)
    np.testing.assert_array_equal(loaded.open_loop()[1], dmp.open_loop()[1])


# -- the DMP contract: imitate re-plans the sub-steps, divergence is reported ----------------
DIVERGED = (r"^the DMP state diverged to NaN or inf from finite inputs; lower dt_, int_dt or"
            r" the coupling gains$")


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
@pytest.mark.parametrize(("dt", "int_dt", "duration"),
                         [(0.01, None, 0.3), (0.02, None, 0.12), (0.01, 0.002, 0.5),
                          (0.05, None, 2.0)])
def test_imitate_plans_the_sub_steps_of_dmp_imitate(integrator, dt, int_dt, duration):
    T, Y = pose_demo(duration=duration, dt=duration / 60)
    dmp = CartesianDMP(execution_time=1.0, dt=dt, int_dt=int_dt, n_weights_per_dim=8,
                       integrator=integrator, alpha_z=30.0)
    position_dmp = DMP(3, execution_time=1.0, dt=dt, int_dt=int_dt, n_weights_per_dim=8,
                       integrator=integrator, alpha_z=30.0)
    dmp.imitate(T, Y)
    position_dmp.imitate(T, Y[:, :3])
    assert dmp.execution_time_ == position_dmp.execution_time_ == pytest.approx(duration)
    assert dmp.n_sub_steps == position_dmp.n_sub_steps
    # the plan of the new execution time, the same one setting it would give
    dmp.execution_time_ = 1.0
    dmp.execution_time_ = duration
    assert dmp.n_sub_steps == position_dmp.n_sub_steps
    h = dmp.dt_ / dmp.n_sub_steps
    assert h < dmp.stable_step_bound()
    if int_dt is None:
        assert h <= dmp.stable_step_bound() / 2.0 * (1.0 + 1e-9)


def test_imitate_of_a_faster_demonstration_adds_sub_steps_and_stays_finite():
    T, Y = pose_demo(duration=0.2, dt=0.002)
    dmp = CartesianDMP(execution_time=1.0, dt=0.01)
    assert dmp.n_sub_steps == 1  # 10 ms against a bound of 34.5 ms at tau = 1 s
    dmp.imitate(T, Y)
    assert dmp.n_sub_steps == 3  # bound 6.9 ms at tau = 0.2 s, kept 2x below it
    _, P = dmp.open_loop()
    assert np.all(np.isfinite(P))
    assert pr.quaternion_dist(P[-1, 3:], Y[-1, 3:]) < 0.05


def test_imitate_refuses_a_demonstration_not_longer_than_dt_and_changes_nothing():
    dmp = CartesianDMP(execution_time=1.0, dt=0.01)
    before = _snapshot(dmp)
    T, Y = pose_demo(duration=0.01, dt=0.001)
    with pytest.raises(InvalidInputError, match=r"^dt must be < execution_time \(0.01 s\), got"
                       r" 0.01 s: a rollout would have at most one control period$"):
        dmp.imitate(T, Y)
    T, Y = pose_demo(duration=0.005, dt=0.0005)
    with pytest.raises(InvalidInputError, match=r"^dt must be < execution_time \(0.005 s\), got"
                       r" 0.01 s: a rollout would have at most one control period$"):
        dmp.imitate(T, Y)
    _unchanged(dmp, before)
    assert (dmp.execution_time_, dmp.n_sub_steps) == (1.0, 1)


def test_imitate_refuses_an_int_dt_unstable_at_the_new_execution_time():
    dmp = CartesianDMP(execution_time=1.0, dt=0.01, int_dt=0.01)
    before = _snapshot(dmp)
    T, Y = pose_demo(duration=0.2, dt=0.002)
    with pytest.raises(InvalidInputError, match=r"^int_dt must give a sub-step below the"
                       r" stability bound 0.006904 s of 'euler' at alpha_z=48, beta_z=12"
                       r" \(execution_time 0.2 s\), got int_dt=0.01 s \(sub-step 0.01 s at"
                       r" dt=0.01 s\); pass a smaller int_dt or int_dt=None$"):
        dmp.imitate(T, Y)
    _unchanged(dmp, before)


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_open_loop_with_huge_weights_is_reported_as_divergence(integrator):
    dmp = CartesianDMP(integrator=integrator)
    dmp.weights = np.full((6, 10), 1e308)
    with pytest.raises(ConvergenceError, match=DIVERGED):
        dmp.open_loop()
    dmp.weights = np.zeros((6, 10))
    dmp.weights[4] = 1e308  # the orientation alone
    with pytest.raises(ConvergenceError, match=DIVERGED):
        dmp.open_loop()


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_open_loop_far_past_the_stability_bound_is_reported_as_divergence(integrator):
    dmp = CartesianDMP(execution_time=1.0, dt=0.5, int_dt=0.01, integrator=integrator)
    assert dmp.n_sub_steps == 50
    _, P = dmp.open_loop(run_t=200.0)  # stable at the planned sub-steps
    np.testing.assert_allclose(P[-1, :3], dmp.goal_y[:3], atol=1e-9)
    # compiled code writing one sub-step into the live buffer: h = 0.5 tau, past the bound
    dmp.kernel_buffer[K.Param.N_SUB] = 1
    assert dmp.dt_ / dmp.n_sub_steps > 4.0 * dmp.stable_step_bound()
    with pytest.raises(ConvergenceError, match=DIVERGED):
        dmp.open_loop(run_t=200.0)


def test_the_compiled_rollout_returns_its_status():
    dmp = CartesianDMP()
    Y, YD = np.empty((dmp.n_steps + 1, 7)), np.empty((dmp.n_steps + 1, 6))
    dmp.reset()
    status = K.cartesian_rollout(dmp.kernel_buffer, 10, dmp.n_steps, Y, YD)
    assert status == K.Status.OK and np.all(np.isfinite(Y))
    dmp.weights = np.full((6, 10), 1e308)
    dmp.reset()
    status = K.cartesian_rollout(dmp.kernel_buffer, 10, dmp.n_steps, Y, YD)
    assert status == K.Status.STATE_DIVERGED
    assert not np.all(np.isfinite(Y))


def test_a_step_whose_state_overflows_from_finite_inputs_is_reported_as_divergence():
    dmp = CartesianDMP()
    with pytest.raises(ConvergenceError, match=DIVERGED):
        dmp.step(dmp.start_y, np.full(6, 1e307))  # finite, but the spring overflows
    dmp.reset()
    with pytest.raises(ConvergenceError, match=DIVERGED):
        dmp.step(dmp.start_y, np.zeros(6), acceleration_coupling=np.full(6, 1e308),
                 velocity_coupling=np.full(6, 1e308))
    dmp.reset()
    dmp.weights = np.full((6, 10), 1e308)
    with pytest.raises(ConvergenceError, match=DIVERGED):
        dmp.open_loop(coupling_term=_ZeroCoupling())  # the stepwise rollout


class _ZeroCoupling:
    def coupling(self, y, yd):
        return np.zeros(6), np.zeros(6)
