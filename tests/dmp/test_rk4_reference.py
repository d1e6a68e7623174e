"""The compiled RK4 step against classical RK4 written out stage by stage (four derivatives).

The kernel folds RK4's stage gains into one linear map per sub-step (the DMP is linear in its
state, goal, coupling inputs and forcing term); this checks it is still classical RK4.
"""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from comotion.dmp import DMP, exponential_phase_basis, normalized_rbf


def _forcing(x, weights, centers, widths):
    return x * weights @ normalized_rbf(np.array([x]), centers, widths)[0]


def _reference_rollout(dmp, weights, start, goal, n_steps, n_sub, cv, ca):
    """(y, yd) after each control period, RK4 with four derivative evaluations per sub-step."""
    tau, az, bz = dmp.execution_time_, dmp.alpha_z, dmp.beta_z
    centers, widths = exponential_phase_basis(dmp.n_weights_per_dim, dmp.alpha_x)
    h = dmp.dt_ / n_sub

    def derivative(y, z, x):
        f = _forcing(x, weights, centers, widths)
        return (z + cv) / tau, (az * (bz * (goal - y) - z) + f + ca) / tau

    y, z, x = start.astype(float).copy(), np.zeros_like(start, dtype=float), 1.0
    out = []
    for _ in range(n_steps):
        for _ in range(n_sub):
            x_mid, x_end = x * math.exp(-dmp.alpha_x * 0.5 * h / tau), \
                x * math.exp(-dmp.alpha_x * h / tau)
            k1 = derivative(y, z, x)
            k2 = derivative(y + 0.5 * h * k1[0], z + 0.5 * h * k1[1], x_mid)
            k3 = derivative(y + 0.5 * h * k2[0], z + 0.5 * h * k2[1], x_mid)
            k4 = derivative(y + h * k3[0], z + h * k3[1], x_end)
            y = y + h / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            z = z + h / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            x = x_end
        out.append((y.copy(), (z + cv) / tau))
    return out


@settings(max_examples=20, deadline=None)
@given(n_dims=st.integers(1, 9), n_weights=st.integers(1, 25), n_sub=st.integers(1, 4),
       tau=st.floats(0.3, 3.0), alpha_z=st.floats(5.0, 50.0), seed=st.integers(0, 2**31 - 1),
       coupled=st.booleans())
def test_the_compiled_rk4_step_is_classical_rk4(n_dims, n_weights, n_sub, tau, alpha_z, seed,
                                                coupled):
    rng = np.random.default_rng(seed)
    dt = 0.01
    dmp = DMP(n_dims, execution_time=tau, dt=dt, n_weights_per_dim=n_weights, int_dt=dt / n_sub,
              integrator="rk4", alpha_z=alpha_z)
    start, goal = rng.normal(size=n_dims), rng.normal(size=n_dims)
    dmp.configure(start_y=start, goal_y=goal)
    dmp.weights = 50.0 * rng.standard_normal(dmp.weights.shape)
    cv = rng.normal(size=n_dims) * coupled
    ca = 10.0 * rng.normal(size=n_dims) * coupled
    expected = _reference_rollout(dmp, dmp.weights, start, goal, 30, n_sub, cv, ca)
    y, yd = start.copy(), np.zeros(n_dims)
    for want_y, want_yd in expected:
        y, yd = dmp.step(y, yd, velocity_coupling=cv, acceleration_coupling=ca)
        np.testing.assert_allclose(y, want_y, rtol=1e-11, atol=1e-11)
        np.testing.assert_allclose(yd, want_yd, rtol=1e-11, atol=1e-10)
    if not coupled:
        _, Y = dmp.open_loop(run_t=30 * dt)
        np.testing.assert_allclose(Y[1:], [e[0] for e in expected], rtol=1e-11, atol=1e-11)


@settings(max_examples=15, deadline=None)
@given(n_weights=st.integers(1, 30), n_sub=st.integers(1, 3), seed=st.integers(0, 2**31 - 1),
       event=st.sampled_from(["reset", "time", "execution_time", "weights"]))
def test_carried_activations_give_the_numbers_of_recomputed_ones(n_weights, n_sub, seed, event):
    """A step starts from the activations the last step ended at; clearing them before every
    step (so each step recomputes them) must give the same numbers, bit for bit, also across a
    reset, a jump in time, a new execution time and new weights between steps."""
    from comotion.dmp import kernels

    rng = np.random.default_rng(seed)
    dmps = [DMP(3, execution_time=1.0, dt=0.01, n_weights_per_dim=n_weights,
                int_dt=0.01 / n_sub, integrator="rk4") for _ in range(2)]
    weights = 50.0 * rng.standard_normal(dmps[0].weights.shape)
    for dmp in dmps:
        dmp.configure(start_y=np.zeros(3), goal_y=np.ones(3))
        dmp.weights = weights
    states = [(np.zeros(3), np.zeros(3)), (np.zeros(3), np.zeros(3))]
    for k in range(40):
        if k == 20:
            for dmp in dmps:
                if event == "reset":
                    dmp.reset()
                elif event == "time":
                    dmp.configure(t=0.05)
                elif event == "execution_time":
                    dmp.configure(execution_time=1.5)
                else:
                    dmp.weights = 2.0 * weights
        dmps[1].kernel_buffer[kernels.Param.CARRIED_HI] = 0.0  # recompute at this step
        states = [dmp.step(*state) for dmp, state in zip(dmps, states, strict=True)]
        np.testing.assert_array_equal(states[0][0], states[1][0])
        np.testing.assert_array_equal(states[0][1], states[1][1])
