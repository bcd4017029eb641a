"""The generalized-momentum observer on systems with known dynamics (pure numpy, no PyBullet)."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from panda_sim.sim.momentum_observer import (DEFAULT_GAIN_PER_S, MomentumObserver,
                                             MomentumObserverParams)

DT = 1e-3


# -- a planar two-link arm in a vertical plane: M, C, g in closed form -------------------------
class TwoLinkArm:
    """Spong's two-link arm; C is the Christoffel form, so dM/dt - 2C is skew-symmetric."""

    m1, m2, l1, lc1, lc2, i1, i2, g0 = 2.0, 1.5, 0.5, 0.25, 0.2, 0.05, 0.03, 9.81

    def mass_matrix(self, q):
        c2 = np.cos(q[1])
        m11 = (self.m1 * self.lc1 ** 2 + self.m2 * (self.l1 ** 2 + self.lc2 ** 2
               + 2 * self.l1 * self.lc2 * c2) + self.i1 + self.i2)
        m12 = self.m2 * (self.lc2 ** 2 + self.l1 * self.lc2 * c2) + self.i2
        m22 = self.m2 * self.lc2 ** 2 + self.i2
        return np.array([[m11, m12], [m12, m22]])

    def coriolis_matrix(self, q, dq):
        h = -self.m2 * self.l1 * self.lc2 * np.sin(q[1])
        return np.array([[h * dq[1], h * (dq[0] + dq[1])], [-h * dq[0], 0.0]])

    def gravity(self, q):
        c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
        return np.array([(self.m1 * self.lc1 + self.m2 * self.l1) * self.g0 * c1
                         + self.m2 * self.lc2 * self.g0 * c12,
                         self.m2 * self.lc2 * self.g0 * c12])


def lagged(signal, gain, dt):
    """The ideal discrete response y_{k+1} = (1 - K dt) y_k + K dt u_k, y_0 = 0."""
    y = np.zeros_like(signal)
    for k in range(1, len(signal)):
        y[k] = (1.0 - gain * dt) * y[k - 1] + gain * dt * signal[k - 1]
    return y


def simulate_two_link(seconds, tau_fn, ext_fn, observer, q0=(0.3, -0.6)):
    """Semi-implicit Euler (what PyBullet does); returns ext and r (C^T dq analytic)."""
    arm = TwoLinkArm()
    q, dq = np.array(q0, float), np.zeros(2)
    ext, res = [], []
    for k in range(int(round(seconds / DT))):
        t = k * DT
        m, c, g = arm.mass_matrix(q), arm.coriolis_matrix(q, dq), arm.gravity(q)
        tau, e = tau_fn(t, q, dq, g), ext_fn(t)
        ctdq = c.T @ dq
        res.append(observer.update(DT, m, dq, tau, g, ctdq))
        ext.append(e)
        dq = dq + DT * np.linalg.solve(m, tau + e - c @ dq - g)
        q = q + DT * dq
    return np.array(ext), np.array(res)


def moving_tau(t, q, dq, g):
    """Gravity compensation plus a PD pulling the arm along a circle-ish path."""
    q_d = np.array([0.3 + 0.5 * np.sin(2.0 * t), -0.6 + 0.7 * np.sin(3.0 * t)])
    return g + 40.0 * (q_d - q) - 4.0 * dq


def ext_steps(t):
    return np.array([2.0 if t >= 0.2 else 0.0, -1.5 if t >= 0.5 else 0.0]) \
        + np.array([0.5, 0.3]) * np.sin(7.0 * t) * (t >= 0.8)


# -- exact behaviour on a constant-inertia system ------------------------------------------------
@settings(max_examples=40)
@given(gain=st.floats(5.0, 900.0), e=st.lists(st.floats(-50.0, 50.0), min_size=3, max_size=3),
       m_diag=st.lists(st.floats(0.1, 5.0), min_size=3, max_size=3),
       onset=st.integers(0, 50))
def test_step_response_is_the_exact_first_order_lag(gain, e, m_diag, onset):
    """Constant M, no Coriolis: r_{k0+n} = tau_ext (1 - (1 - K dt)^n), to rounding."""
    rng = np.random.default_rng(0)
    a = rng.normal(size=(3, 3))
    m = a @ a.T * 0.1 + np.diag(m_diag)
    g = np.array([3.0, -1.0, 0.5])
    obs = MomentumObserver(MomentumObserverParams(gain_per_s=gain), n_joints=3)
    dq = np.zeros(3)
    e = np.array(e)
    m_inv = np.linalg.inv(m)
    steps = np.arange(onset + 150)
    out = np.empty((len(steps), 3))
    for k in steps:
        ext = e if k >= onset else np.zeros(3)
        tau = g + np.array([0.2, -0.1, 0.3]) * np.sin(0.05 * k)  # any torque history
        out[k] = obs.update(DT, m, dq, tau, g, np.zeros(3))
        dq = dq + DT * (m_inv @ (tau + ext - g))
    n = np.clip(steps - onset, 0, None)[:, None]
    expected = e * (1.0 - (1.0 - gain * DT) ** n)
    np.testing.assert_allclose(out, expected, atol=1e-9 * (1.0 + np.abs(e).max()))


def test_default_gain_settles_within_0_3_s_but_is_not_instantaneous():
    obs = MomentumObserver()
    m, g = np.eye(7) * 0.5, np.zeros(7)
    dq, e = np.zeros(7), np.linspace(-10.0, 10.0, 7)
    out = []
    for k in range(400):
        out.append(obs.update(DT, m, dq, g, g, np.zeros(7)))
        dq = dq + DT * np.linalg.solve(m, e)
    err = np.abs(np.array(out) - e).max(axis=1) / np.abs(e).max()
    settled = np.flatnonzero(err > 0.02).max() + 1  # first sample after the last miss
    assert settled * DT < 0.3
    assert settled * DT == pytest.approx(np.log(0.02) / np.log(1 - DEFAULT_GAIN_PER_S * DT) * DT,
                                         abs=2 * DT)
    assert err[1] > 0.5  # one sample after the onset the estimate is still far off


def test_per_joint_gains_give_per_joint_time_constants():
    gains = np.array([10.0, 20.0, 40.0, 80.0, 160.0, 320.0, 640.0])
    obs = MomentumObserver(MomentumObserverParams(gain_per_s=gains, filter_time_constant_s=0.0))
    m, dq, e = np.eye(7), np.zeros(7), np.ones(7)
    for _ in range(51):
        r = obs.update(DT, m, dq, np.zeros(7), np.zeros(7), np.zeros(7))
        dq = dq + DT * e
    np.testing.assert_allclose(r, 1.0 - (1.0 - gains * DT) ** 50, rtol=1e-9)


def test_filter_is_a_first_order_low_pass_of_the_residual():
    tf = 0.02
    obs = MomentumObserver(MomentumObserverParams(filter_time_constant_s=tf), n_joints=1)
    raw = MomentumObserver(MomentumObserverParams(filter_time_constant_s=0.0), n_joints=1)
    m, dq, y = np.eye(1), np.zeros(1), 0.0
    for k in range(300):
        r = obs.update(DT, m, dq, np.zeros(1), np.zeros(1), np.zeros(1))
        r_raw = raw.update(DT, m, dq, np.zeros(1), np.zeros(1), np.zeros(1))
        np.testing.assert_array_equal(r, r_raw)
        np.testing.assert_array_equal(raw.tau_ext_filtered_nm, r_raw)
        y = y + DT / (tf + DT) * (r[0] - y)
        assert obs.tau_ext_filtered_nm[0] == pytest.approx(y, rel=1e-12, abs=1e-15)
        dq = dq + DT * np.array([np.sin(40.0 * k * DT)])
    assert abs(obs.tau_ext_filtered_nm[0] - obs.tau_ext_nm[0]) > 1e-3  # it does filter


# -- a moving arm whose inertia changes: the C^T dq helper -------------------------------------
def test_moving_two_link_arm_residual_tracks_the_lagged_external_torque():
    obs = MomentumObserver(MomentumObserverParams(filter_time_constant_s=0.0), n_joints=2)
    ext, res = simulate_two_link(1.5, moving_tau, ext_steps, obs)
    ideal = np.column_stack([lagged(ext[:, j], DEFAULT_GAIN_PER_S, DT) for j in range(2)])
    # What is left is the backward difference of dM/dt: a first-order error, about
    # dt * d/dt(dM/dt dq), here 3e-3 Nm against external torques of up to 2 Nm
    assert np.abs(res - ideal).max() < 5e-3
    after = slice(int(0.3 / DT), int(0.5 / DT))  # settled on the first step, arm moving
    np.testing.assert_allclose(res[after, 0], 2.0, atol=5e-3)


def test_without_the_coriolis_transpose_term_the_residual_is_wrong():
    """The check above can fail: drop C^T dq and a moving arm shows a phantom torque."""
    arm = TwoLinkArm()
    obs = MomentumObserver(MomentumObserverParams(filter_time_constant_s=0.0), n_joints=2)
    q, dq, worst = np.array([0.3, -0.6]), np.zeros(2), 0.0
    for k in range(1000):
        m, c, g = arm.mass_matrix(q), arm.coriolis_matrix(q, dq), arm.gravity(q)
        tau = moving_tau(k * DT, q, dq, g)
        worst = max(worst, np.abs(obs.update(DT, m, dq, tau, g, np.zeros(2))).max())
        dq = dq + DT * np.linalg.solve(m, tau - c @ dq - g)
        q = q + DT * dq
    assert worst > 0.05  # ten times the tolerance above


# -- state handling and bad input -----------------------------------------------------------
def _inputs(k):
    m = np.eye(7) * (1.0 + 0.1 * np.sin(k * DT))
    dq = np.full(7, 0.01 * k)
    return m, dq, np.full(7, 0.5), np.full(7, 0.2), np.full(7, 0.01)


def test_first_update_returns_zero_and_reset_restarts():
    obs = MomentumObserver()
    for k in range(50):
        r = obs.update(DT, *_inputs(k))
    assert np.abs(r).max() > 0.0 and obs.initialized
    obs.reset()
    assert not obs.initialized
    np.testing.assert_array_equal(obs.tau_ext_nm, np.zeros(7))
    np.testing.assert_array_equal(obs.update(DT, *_inputs(7)), np.zeros(7))


@pytest.mark.parametrize("which", range(5))
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_is_refused_and_the_state_kept(which, bad):
    ref, obs = MomentumObserver(), MomentumObserver()
    for k in range(30):
        ref.update(DT, *_inputs(k))
        obs.update(DT, *_inputs(k))
    poisoned = list(_inputs(30))
    poisoned[which] = poisoned[which].copy()
    poisoned[which].flat[3] = bad
    with pytest.raises(ValueError, match="finite"):
        obs.update(DT, *poisoned)
    np.testing.assert_array_equal(obs.tau_ext_nm, ref.tau_ext_nm)
    for k in range(30, 60):
        np.testing.assert_array_equal(obs.update(DT, *_inputs(k)), ref.update(DT, *_inputs(k)))
    np.testing.assert_array_equal(obs.tau_ext_filtered_nm, ref.tau_ext_filtered_nm)


def test_returned_arrays_do_not_alias_the_state():
    obs = MomentumObserver()
    ref = MomentumObserver()
    for k in range(20):
        r = obs.update(DT, *_inputs(k))
        ref.update(DT, *_inputs(k))
        r[:] = 1e6
        obs.tau_ext_nm[:] = 1e6
        obs.tau_ext_filtered_nm[:] = 1e6
    np.testing.assert_array_equal(obs.tau_ext_nm, ref.tau_ext_nm)


@pytest.mark.parametrize("args, match", [
    ((0.0,), "dt_s"), ((-1e-3,), "dt_s"), ((np.nan,), "dt_s"),
    ((0.011,), "gain_per_s \\* dt_s"),  # K dt = 1.1 with the default gain
])
def test_bad_time_step_is_refused(args, match):
    obs = MomentumObserver()
    with pytest.raises(ValueError, match=match):
        obs.update(args[0], *_inputs(0))


def test_bad_shapes_are_refused():
    obs = MomentumObserver()
    m, dq, tau, g, ct = _inputs(0)
    with pytest.raises(ValueError, match="mass_matrix"):
        obs.update(DT, np.eye(6), dq, tau, g, ct)
    with pytest.raises(ValueError, match="dq_radps"):
        obs.update(DT, m, dq[:6], tau, g, ct)
    with pytest.raises(ValueError, match="tau_j_nm"):
        obs.update(DT, m, dq, np.zeros((7, 1)), g, ct)
    assert not obs.initialized


@pytest.mark.parametrize("params, match", [
    (MomentumObserverParams(gain_per_s=-1.0), "positive"),
    (MomentumObserverParams(gain_per_s=np.ones(6)), "shape"),
    (MomentumObserverParams(gain_per_s=np.nan), "positive"),
    (MomentumObserverParams(filter_time_constant_s=-0.1), "filter_time_constant_s"),
])
def test_bad_parameters_are_refused(params, match):
    with pytest.raises(ValueError, match=match):
        MomentumObserver(params)


def test_gain_times_dt_of_one_is_deadbeat():
    obs = MomentumObserver(MomentumObserverParams(gain_per_s=1000.0, filter_time_constant_s=0.0))
    m, dq, e = np.eye(7), np.zeros(7), np.arange(7.0)
    for k in range(5):
        r = obs.update(DT, m, dq, np.zeros(7), np.zeros(7), np.zeros(7))
        dq = dq + DT * e
    np.testing.assert_allclose(r, e, atol=1e-9)
