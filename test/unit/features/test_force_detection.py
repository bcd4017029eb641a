"""Unit tests of panda_sim.features.force_detection (thesis 4.3.1, Algorithm 1).

Expected values are computed by hand from the thesis's rules and numbers (Fig. 4.9).
"""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from panda_sim.features.force_detection import (ForceFilter, ForceFilterParams, ThresholdNorm,
                                                dominant_axis_filter, force_magnitude_n)

finite_n = st.floats(min_value=-500.0, max_value=500.0, allow_nan=False, allow_infinity=False)
forces = st.lists(finite_n, min_size=3, max_size=3).map(np.array)
fractions = st.floats(min_value=0.0, max_value=1.0)


# -- dominant-axis filter: hand-computed cases -----------------------------------------

def test_small_cross_component_is_dropped():
    # 0.3 * 40 = 12 N; 5 N is below it.
    np.testing.assert_array_equal(dominant_axis_filter([40.0, 5.0, 0.0], 0.3), [40.0, 0.0, 0.0])


def test_thesis_200n_push_on_z_cross_talk():
    # Fig. 4.9, -200 N on z reads (21.6, 51.1, -181.7). 30 %: 54.5 N, y (51.1) dropped;
    # 20 %: 36.3 N, y kept; x (21.6) dropped by both.
    measured = [21.59944005, 51.14536835, -181.70944067]
    np.testing.assert_array_equal(dominant_axis_filter(measured, 0.3), [0.0, 0.0, -181.70944067])
    np.testing.assert_array_equal(dominant_axis_filter(measured, 0.2),
                                  [0.0, 51.14536835, -181.70944067])


def test_thesis_200n_push_on_y_cross_talk():
    # Fig. 4.9, 200 N on y reads (-5.0, 188.0, -38.5): 20 % is 37.6 N so the spurious z
    # survives the text's fraction; 30 % (56.4 N) drops it.
    measured = [-5.01089668, 187.9990661, -38.49547131]
    np.testing.assert_array_equal(dominant_axis_filter(measured, 0.2),
                                  [0.0, 187.9990661, -38.49547131])
    np.testing.assert_array_equal(dominant_axis_filter(measured, 0.3), [0.0, 187.9990661, 0.0])


def test_negative_dominant_and_negative_kept_components():
    # max |f| = 30 (negative x); 0.3 * 30 = 9: 10 and -9.5 kept. With 1/3: 10 kept
    # (equality keeps), -9.5 dropped.
    np.testing.assert_array_equal(dominant_axis_filter([-30.0, 10.0, -9.5], 0.3),
                                  [-30.0, 10.0, -9.5])
    np.testing.assert_array_equal(dominant_axis_filter([-30.0, 10.0, -9.5], 1.0 / 3.0),
                                  [-30.0, 10.0, 0.0])


def test_ties_for_the_largest_component_keep_all_of_them():
    np.testing.assert_array_equal(dominant_axis_filter([20.0, -20.0, 1.0], 0.3),
                                  [20.0, -20.0, 0.0])


def test_zero_force_filters_to_zero():
    np.testing.assert_array_equal(dominant_axis_filter([0.0, 0.0, 0.0], 0.3), [0.0, 0.0, 0.0])


@pytest.mark.parametrize("bad", [[1.0, 2.0], [1.0, 2.0, 3.0, 4.0], [[1.0, 2.0, 3.0]]])
def test_filter_rejects_wrong_shape(bad):
    with pytest.raises(ValueError):
        dominant_axis_filter(bad, 0.3)


@pytest.mark.parametrize("fraction", [-0.1, 1.1])
def test_filter_rejects_fraction_outside_unit_interval(fraction):
    with pytest.raises(ValueError):
        dominant_axis_filter([1.0, 2.0, 3.0], fraction)


# -- dominant-axis filter: properties --------------------------------------------------

@settings(max_examples=200, deadline=None)
@given(forces, fractions)
def test_filter_never_keeps_a_component_it_should_drop(force, fraction):
    out = dominant_axis_filter(force, fraction)
    largest = np.max(np.abs(force))
    for i in range(3):
        if abs(force[i]) >= fraction * largest:
            assert out[i] == force[i]
        else:
            assert out[i] == 0.0
    if largest > 0.0:
        assert abs(out[int(np.argmax(np.abs(force)))]) == largest


@settings(max_examples=100, deadline=None)
@given(forces, fractions)
def test_filter_is_idempotent_and_odd(force, fraction):
    once = dominant_axis_filter(force, fraction)
    np.testing.assert_array_equal(dominant_axis_filter(once, fraction), once)
    np.testing.assert_array_equal(dominant_axis_filter(-force, fraction), -once)
    assert np.linalg.norm(once) <= np.linalg.norm(force) + 1e-12


# -- magnitudes ---------------------------------------------------------------------------

def test_magnitude_norms():
    assert force_magnitude_n([3.0, -4.0, 0.0], ThresholdNorm.EUCLIDEAN) == pytest.approx(5.0)
    assert force_magnitude_n([3.0, -4.0, 0.0], ThresholdNorm.MAX_COMPONENT) == 4.0
    assert force_magnitude_n([-30.0, 0.0, 0.0], "max_component") == 30.0


def test_diagonal_push_counts_with_euclidean_norm_only():
    # 25 N at 45 degrees in x-y: components 17.68 N each, below 20 N.
    diagonal = [25.0 / math.sqrt(2.0), 25.0 / math.sqrt(2.0), 0.0]
    text = ForceFilter(ForceFilterParams(detection_delay_s=0.0))
    code = ForceFilter(ForceFilterParams(detection_delay_s=0.0,
                                         threshold_norm=ThresholdNorm.MAX_COMPONENT))
    assert text.update(0.0, diagonal).persisted
    assert not code.update(0.0, diagonal).persisted


# -- the detection delay ------------------------------------------------------------------

def test_force_counts_only_after_the_delay():
    f = ForceFilter(ForceFilterParams(detection_delay_s=0.3))
    seen = {}
    for k in range(0, 161):  # 100 Hz, 40 N from t = 1.0 s
        t = k * 0.01
        r = f.update(t, [40.0, 0.0, 0.0] if t >= 1.0 - 1e-12 else [0.0, 0.0, 0.0])
        seen[k] = r
    assert not seen[99].above_minimum
    assert seen[100].above_minimum and not seen[100].persisted
    assert not seen[129].persisted
    np.testing.assert_array_equal(seen[129].filtered_force_n, [0.0, 0.0, 0.0])
    assert seen[130].persisted
    assert seen[130].held_s == pytest.approx(0.3)
    np.testing.assert_array_equal(seen[130].filtered_force_n, [40.0, 0.0, 0.0])
    assert seen[160].persisted


def test_a_dip_below_the_minimum_restarts_the_delay():
    f = ForceFilter(ForceFilterParams(detection_delay_s=0.3))
    f.update(0.0, [30.0, 0.0, 0.0])
    f.update(0.2, [30.0, 0.0, 0.0])
    dip = f.update(0.25, [19.0, 0.0, 0.0])
    assert not dip.above_minimum and dip.below_minimum_s == 0.0
    assert not f.update(0.5, [30.0, 0.0, 0.0]).persisted  # 0.25 s since the restart
    assert not f.update(0.7, [30.0, 0.0, 0.0]).persisted  # 0.2 s
    assert f.update(0.8, [30.0, 0.0, 0.0]).persisted  # 0.3 s


def test_no_delay_reproduces_the_code():
    f = ForceFilter(ForceFilterParams(detection_delay_s=0.0))
    assert f.update(5.0, [0.0, 0.0, -25.0]).persisted


def test_below_minimum_timer():
    f = ForceFilter()
    f.update(0.0, [40.0, 0.0, 0.0])
    assert f.update(0.1, [3.0, 0.0, 0.0]).below_minimum_s == 0.0
    assert f.update(0.25, [3.0, 0.0, 0.0]).below_minimum_s == pytest.approx(0.15)
    assert f.update(0.3, [40.0, 0.0, 0.0]).below_minimum_s == 0.0


# -- thresholds and negative forces (the thesis's parenthesis bug) ------------------------

@pytest.mark.parametrize("force", [[-40.0, 0.0, 0.0], [0.0, -40.0, 0.0], [0.0, 0.0, -40.0]])
def test_negative_forces_count(force):
    f = ForceFilter(ForceFilterParams(detection_delay_s=0.0))
    r = f.update(0.0, force)
    assert r.above_drift and r.above_minimum and r.persisted
    np.testing.assert_array_equal(r.filtered_force_n, force)


@pytest.mark.parametrize("norm", list(ThresholdNorm))
def test_drift_threshold_sees_negative_components(norm):
    f = ForceFilter(ForceFilterParams(threshold_norm=norm))
    assert not f.update(0.0, [1.9, 0.0, 0.0]).above_drift
    assert f.update(0.01, [-2.5, 0.0, 0.0]).above_drift
    assert f.update(0.02, [0.0, -2.5, 0.0]).above_drift


def test_security_threshold_is_immediate_and_blocks_the_filter():
    f = ForceFilter(ForceFilterParams(detection_delay_s=0.3))
    r = f.update(0.0, [0.0, 0.0, -200.0])
    assert r.above_security and not r.persisted
    np.testing.assert_array_equal(r.filtered_force_n, [0.0, 0.0, 0.0])
    assert not f.update(0.01, [0.0, 0.0, -199.9]).above_security


# -- low-pass -----------------------------------------------------------------------------

def test_lowpass_step_response_matches_the_exponential():
    # y(t) = 10 (1 - exp(-t / tau)) whatever the (irregular) sampling.
    f = ForceFilter(ForceFilterParams(lowpass_time_constant_s=0.1))
    assert f.update(0.0, [0.0, 0.0, 0.0]).detected_force_n[0] == 0.0
    for t in (0.1, 0.2, 0.5):
        r = f.update(t, [10.0, 0.0, 0.0])
        assert r.detected_force_n[0] == pytest.approx(10.0 * (1.0 - math.exp(-t / 0.1)))
        np.testing.assert_array_equal(r.measured_force_n, [10.0, 0.0, 0.0])


def test_lowpass_delays_the_threshold():
    # tau = 0.1 s, 40 N step: above 20 N once 1 - exp(-t/0.1) > 0.5, i.e. t > 0.0693 s.
    f = ForceFilter(ForceFilterParams(lowpass_time_constant_s=0.1, detection_delay_s=0.0))
    f.update(0.0, [0.0, 0.0, 0.0])
    assert not f.update(0.06, [40.0, 0.0, 0.0]).above_minimum
    assert f.update(0.08, [40.0, 0.0, 0.0]).above_minimum


# -- bad input and parameters -------------------------------------------------------------

def test_lowpass_does_not_delay_the_security_threshold():
    # "The security threshold is not delayed": it sees the measured force, not the smoothed
    f = ForceFilter(ForceFilterParams(lowpass_time_constant_s=0.5))
    f.update(0.0, [0.0, 0.0, 0.0])
    r = f.update(0.001, [0.0, 0.0, -250.0])
    assert r.above_security and not r.persisted
    assert r.measured_magnitude_n == 250.0
    assert r.magnitude_n == pytest.approx(250.0 * (1.0 - math.exp(-0.001 / 0.5)))  # 0.5 N
    np.testing.assert_array_equal(r.filtered_force_n, [0.0, 0.0, 0.0])
    # and it clears as soon as the measured force is below again, smoothed force or not
    f2 = ForceFilter(ForceFilterParams(lowpass_time_constant_s=0.5))
    for k in range(3000):
        r = f2.update(k * 1e-3, [0.0, 0.0, 250.0])
    assert r.magnitude_n > 200.0
    r = f2.update(3.0, [0.0, 0.0, 150.0])
    assert not r.above_security and r.magnitude_n > 200.0


@pytest.mark.parametrize("norm", list(ThresholdNorm))
def test_security_uses_the_configured_norm_of_the_measured_force(norm):
    f = ForceFilter(ForceFilterParams(lowpass_time_constant_s=1.0, threshold_norm=norm))
    r = f.update(0.0, [150.0, 150.0, 0.0])  # |f| = 212 N, largest component 150 N
    assert r.above_security == (norm is ThresholdNorm.EUCLIDEAN)


def test_readings_are_read_only():
    r = ForceFilter(ForceFilterParams(detection_delay_s=0.0)).update(0.0, [30.0, 1.0, 0.0])
    for array in (r.measured_force_n, r.detected_force_n, r.filtered_force_n):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 1.0
    source = np.array([30.0, 1.0, 0.0])
    r = ForceFilter().update(0.0, source)
    source[0] = 99.0  # the caller's array is copied
    assert r.measured_force_n[0] == 30.0


@pytest.mark.parametrize("bad", [[np.nan, 0.0, 0.0], [0.0, np.inf, 0.0], [1.0, 2.0]])
def test_bad_force_raises_and_leaves_state_unchanged(bad):
    f = ForceFilter(ForceFilterParams(detection_delay_s=0.3))
    f.update(0.0, [40.0, 0.0, 0.0])
    with pytest.raises(ValueError):
        f.update(0.1, bad)
    assert f.update(0.3, [40.0, 0.0, 0.0]).persisted  # the timer from t = 0 survived


def test_time_going_backwards_raises():
    f = ForceFilter()
    f.update(1.0, [0.0, 0.0, 0.0])
    f.update(1.0, [0.0, 0.0, 0.0])  # equal is allowed
    with pytest.raises(ValueError):
        f.update(0.9, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError):
        f.update(float("nan"), [0.0, 0.0, 0.0])
    f.reset()
    f.update(0.0, [0.0, 0.0, 0.0])  # after a reset any time is accepted


@pytest.mark.parametrize("kwargs", [
    {"drift_threshold_n": 25.0}, {"minimum_force_n": 250.0}, {"keep_fraction": 1.5},
    {"detection_delay_s": -0.1}, {"lowpass_time_constant_s": 0.0},
    {"security_threshold_n": float("inf")}, {"threshold_norm": "manhattan"},
])
def test_invalid_params_are_rejected(kwargs):
    with pytest.raises(ValueError):
        ForceFilterParams(**kwargs)


def test_default_params_are_the_documented_ones():
    p = ForceFilterParams()
    assert (p.detection_delay_s, p.keep_fraction, p.drift_threshold_n, p.minimum_force_n,
            p.security_threshold_n) == (0.3, 0.3, 2.0, 20.0, 200.0)
    assert p.threshold_norm is ThresholdNorm.EUCLIDEAN and p.lowpass_time_constant_s is None


# -- persistence: property against an independent oracle ----------------------------------

@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(min_value=0.0, max_value=0.2),
                          st.floats(min_value=0.0, max_value=60.0)),
                min_size=1, max_size=40))
def test_persisted_iff_above_minimum_since_at_least_the_delay(steps):
    delay_s = 0.3
    f = ForceFilter(ForceFilterParams(detection_delay_s=delay_s))
    t, history = 0.0, []
    for dt, size in steps:
        t += dt
        history.append((t, size))
        r = f.update(t, [0.0, size, 0.0])
        # Oracle: walk back over the current run of samples above 20 N.
        run_start = None
        for ts, s in reversed(history):
            if s > 20.0:
                run_start = ts
            else:
                break
        expected = run_start is not None and t - run_start >= delay_s - 1e-9
        assert r.persisted == expected
        if expected:
            assert r.filtered_force_n[1] == size
        else:
            assert not np.any(r.filtered_force_n)
