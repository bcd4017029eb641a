"""scale_into_limits: the command keeps its direction and the total stays within the limits;
shape_torque: clipped to the limits and rate limited."""
import numpy as np
import pytest
from hypothesis import given, strategies as st

from panda_sim.model.panda_model import PANDA_LIMITS
from panda_sim.model.torque_shaping import scale_into_limits, shape_torque

TAU_MAX = PANDA_LIMITS.tau_max_nm


def test_within_limits_unchanged():
    tau = np.array([10.0, -20.0, 5.0, 1.0, 2.0, -3.0, 0.5])
    g = np.array([0.0, -30.0, 1.0, 20.0, 0.5, 1.0, 0.0])
    out, scale = scale_into_limits(tau, g, TAU_MAX)
    assert scale == 1.0
    np.testing.assert_array_equal(out, tau)


def test_wrist_saturation_scales_the_whole_vector():
    # a brake asking joint 6 for 24 Nm: everything halves, the direction is kept
    tau = np.array([40.0, -10.0, 4.0, 8.0, 6.0, 24.0, -2.0])
    out, scale = scale_into_limits(tau, np.zeros(7), TAU_MAX)
    assert scale == pytest.approx(0.5)
    np.testing.assert_allclose(out, 0.5 * tau)
    assert abs(out[5]) == pytest.approx(12.0)


def test_gravity_share_counts():
    # joint 2 carries -80 Nm of gravity: only 7 Nm of room downwards, 167 Nm upwards
    g = np.array([0.0, -80.0, 0, 0, 0, 0, 0])
    down, s_down = scale_into_limits(np.array([0, -14.0, 0, 0, 0, 0, 0]), g, TAU_MAX)
    assert s_down == pytest.approx(0.5) and down[1] == pytest.approx(-7.0)
    up, s_up = scale_into_limits(np.array([0, 100.0, 0, 0, 0, 0, 0]), g, TAU_MAX)
    assert s_up == 1.0 and up[1] == 100.0


def test_gravity_over_the_limit_gives_zero():
    g = np.array([0.0, 0, 0, 0, 0, 0, 13.0])  # beyond 12 Nm already
    out, scale = scale_into_limits(np.array([0, 0, 0, 0, 0, 0, 1.0]), g, TAU_MAX)
    assert scale == 0.0 and np.all(out == 0.0)


finite = st.floats(-500.0, 500.0, allow_nan=False)


@given(st.lists(finite, min_size=7, max_size=7), st.lists(st.floats(-10, 10), min_size=7, max_size=7))
def test_property_direction_and_limits(tau, g):
    tau, g = np.array(tau), np.array(g)
    out, scale = scale_into_limits(tau, g, TAU_MAX)
    assert 0.0 <= scale <= 1.0
    np.testing.assert_allclose(out, scale * tau)
    # within the limits wherever gravity leaves room (|g| < 10 Nm < 12 Nm everywhere here)
    assert np.all(np.abs(out + g) <= TAU_MAX + 1e-9)


def test_torque_is_clipped_and_rate_limited():
    prev = np.zeros(7)
    tau, sat = shape_torque(np.full(7, 500.0), prev, TAU_MAX, np.full(7, 1000.0), 1e-3)
    np.testing.assert_allclose(tau, np.ones(7))  # 1000 Nm/s for 1 ms
    assert sat.all()
    prev = np.array([86.5, 0, 0, 0, 11.8, 0, 0])
    tau, sat = shape_torque(np.array([100.0, 0.5, 0, 0, 50.0, 0, 0]), prev, TAU_MAX,
                            np.full(7, 1000.0), 1e-3)
    np.testing.assert_allclose(tau, [87.0, 0.5, 0, 0, 12.0, 0, 0])
    np.testing.assert_array_equal(sat, [True, False, False, False, True, False, False])


def test_scale_into_limits_is_the_same_for_the_usual_and_the_other_shapes():
    """The list check of the usual (7,) case and numpy's check of any other shape agree."""
    tau_max = np.full(7, 87.0)
    assert scale_into_limits(np.full(7, 5.0), np.zeros(7), tau_max)[1] == 1.0
    assert scale_into_limits(np.full(7, 500.0), np.zeros(7), tau_max)[1] == pytest.approx(0.174)
    assert scale_into_limits(np.full((1, 7), 500.0), np.zeros(7), tau_max)[1] == \
        pytest.approx(0.174)
    assert scale_into_limits(np.full(7, 500.0), np.zeros(7), 87.0)[1] == pytest.approx(0.174)
