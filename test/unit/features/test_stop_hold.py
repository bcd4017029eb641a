"""Unit tests of panda_sim.features.stop_hold: the safety stop's pose hold (pure numpy).

The plant is a rigid body whose Jacobian maps six joints one to one onto the task space
(``J = [I 0]``, ``M = m I``): the Cartesian inertia is ``m I`` (less its 1e-3 regularisation), so the hold's figures follow
from its gains (module docstring): a push ramping at ``r`` N/s lags by ``r / (m Ki)``, nothing
is left in steady state.
"""
import math

import numpy as np
import pytest

from panda_sim.features.stop_hold import PoseHold, PoseHoldGains
from panda_sim.model.operational_space import cartesian_inertia

J = np.hstack([np.eye(6), np.zeros((6, 1))])
START = np.array([0.31, 0.0, 0.59])


def rotation_z(angle_rad):
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class Body:
    """A 6-DoF body of mass ``m`` (and inertia ``m`` about every axis), 1 kHz, with the
    controller's command applied one sample late (the node answers the previous state)."""

    def __init__(self, mass_kg=4.3):
        self.m = mass_kg
        self.x = START.copy()
        self.v = np.zeros(3)
        self.angle_z = 0.0
        self.w_z = 0.0
        self.t = 0.0
        self._late = np.zeros(6)

    def T(self):
        T = np.eye(4)
        T[:3, :3] = rotation_z(self.angle_z)
        T[:3, 3] = self.x
        return T

    def twist(self):
        return np.concatenate([self.v, [0.0, 0.0, self.w_z]])

    def step(self, wrench, force_n, moment_z_nm=0.0, dt=1e-3):
        applied, self._late = self._late, np.asarray(wrench, dtype=float)
        self.v = self.v + (applied[:3] + force_n) / self.m * dt
        self.x = self.x + self.v * dt
        self.w_z += (applied[5] + moment_z_nm) / self.m * dt
        self.angle_z += self.w_z * dt
        self.t += dt


def hold_under(body, hold, force_at, seconds, moment_at=lambda t: 0.0):
    xs, angles = [], []
    for _ in range(int(round(seconds * 1000))):
        w = hold.wrench(body.t, body.T(), body.twist(), J, body.m * np.eye(7))
        body.step(w, force_at(body.t), moment_at(body.t))
        xs.append(body.x.copy())
        angles.append(body.angle_z)
    return np.array(xs), np.array(angles)


def ramp(peak_n, ramp_s, axis=1):
    def force(t):
        f = np.zeros(3)
        f[axis] = peak_n * min(t / ramp_s, 1.0)
        return f
    return force


def test_a_push_ramped_to_100_n_moves_the_held_pose_by_millimetres_and_not_for_good():
    # 100 N in 0.2 s (500 N/s) on the neutral pose's 4.3 kg along y: the ramp's lag
    # r / (m Ki) = 500 / (4.3 * 48000) = 2.4 mm, then the integral takes it back to zero
    body, hold = Body(4.3), PoseHold()
    hold.latch(body.T())
    xs, _ = hold_under(body, hold, ramp(100.0, 0.2), 1.5)
    deflection = np.linalg.norm(xs - START, axis=1)
    assert deflection.max() < 3e-3
    assert deflection.max() > 1.5e-3                 # the lag is there: the test can fail
    assert deflection[-1] < 1e-4                     # still pushed with 100 N: back on the pose
    np.testing.assert_allclose(hold.position_m, START)


def test_an_arm_caught_at_speed_brakes_along_the_curve_with_a_bounded_force():
    # latched at 0.5 m/s: it comes to rest v0^2 / (2 a_stop) = 0.25 / 20 = 12.5 mm further
    # on, pulled with about m a_stop = 43 N, not with the damping kick m Kd v0 = 215 N
    body, hold = Body(4.3), PoseHold()
    body.v = np.array([0.0, 0.5, 0.0])
    forces = []
    for _ in range(1500):
        w = hold.wrench(body.t, body.T(), body.twist(), J, body.m * np.eye(7))
        forces.append(np.linalg.norm(w[:3]))
        body.step(w, np.zeros(3))
    rest = START + [0.0, 0.0125, 0.0]
    np.testing.assert_allclose(hold.position_m, rest, atol=1e-12)
    assert np.linalg.norm(body.x - rest) < 1e-4 and np.linalg.norm(body.v) < 1e-3
    assert max(forces) < 60.0


def test_the_spring_alone_would_yield_centimetres():
    # without the integral the same push leaves f / (m Kp) = 100 / (4.3 * 3200) = 7.3 mm
    body = Body(4.3)
    hold = PoseHold(PoseHoldGains(ki_per_s3=0.0))
    xs, _ = hold_under(body, hold, ramp(100.0, 0.2), 1.0)
    assert np.linalg.norm(xs[-1] - START) == pytest.approx(100.0 / (4.3 * 3200.0), rel=0.02)


def test_the_orientation_is_held_too():
    body, hold = Body(0.1), PoseHold()
    q0 = hold.wrench(0.0, body.T(), body.twist(), J, body.m * np.eye(7))   # latches
    np.testing.assert_allclose(q0, np.zeros(6), atol=1e-12)
    _, angles = hold_under(body, hold, lambda t: np.zeros(3), 1.5,
                           moment_at=lambda t: 2.0 * min(t / 0.2, 1.0))
    assert abs(angles).max() < 0.02                  # rad, with 2 Nm on 0.1 kg m^2
    assert abs(angles[-1]) < 1e-4


def test_the_integral_is_bounded_when_a_push_beats_the_hold():
    # the drives give way (here: nothing stops the body) -- the integral's share stays
    # within max_integral_mps2 times the mass
    gains = PoseHoldGains()
    body, hold = Body(4.3), PoseHold(gains)
    hold.latch(body.T())
    for _ in range(300):
        body.x = body.x + np.array([0.0, 1e-3, 0.0])      # carried away 1 mm per ms
        w = hold.wrench(body.t, body.T(), np.zeros(6), J, body.m * np.eye(7))
        body.t += 1e-3
    mass_kg = cartesian_inertia(J, body.m * np.eye(7))[0][1, 1]   # m, regularised
    spring = mass_kg * gains.kp_per_s2 * (START[1] - body.x[1])
    integral_share = w[1] - spring
    assert abs(integral_share) == pytest.approx(mass_kg * gains.max_integral_mps2, rel=1e-9)


def test_latch_release_and_the_first_call():
    hold = PoseHold()
    assert not hold.latched and hold.position_m is None
    body = Body()
    hold.wrench(0.0, body.T(), body.twist(), J, np.eye(7))
    assert hold.latched
    np.testing.assert_allclose(hold.position_m, START)
    hold.release()
    assert not hold.latched
    body.x = START + 0.1
    hold.wrench(1.0, body.T(), body.twist(), J, np.eye(7))      # a new stop latches anew
    np.testing.assert_allclose(hold.position_m, START + 0.1)


@pytest.mark.parametrize("what", ["T", "twist", "jacobian", "mass", "time"])
def test_a_bad_measurement_raises_and_changes_nothing(what):
    body, hold = Body(), PoseHold()
    hold.latch(body.T())
    args = dict(time_s=0.0, T_base_ee_4x4=body.T(), twist_6=np.zeros(6), jacobian_6x7=J,
                mass_matrix_7x7=np.eye(7))
    key = {"T": "T_base_ee_4x4", "twist": "twist_6", "jacobian": "jacobian_6x7",
           "mass": "mass_matrix_7x7", "time": "time_s"}[what]
    value = np.array(args[key], dtype=float)
    value.flat[0] = math.nan
    args[key] = float(value) if what == "time" else value
    integral_before = hold._integral.copy()
    with pytest.raises(ValueError):
        hold.wrench(**args)
    np.testing.assert_array_equal(hold._integral, integral_before)
    np.testing.assert_allclose(hold.position_m, START)


def test_unstable_gains_are_refused():
    with pytest.raises(ValueError, match="unstable"):
        PoseHoldGains(kp_per_s2=100.0, kd_per_s=10.0, ki_per_s3=1000.0)
    with pytest.raises(ValueError):
        PoseHoldGains(kp_per_s2=-1.0)
    with pytest.raises(ValueError):
        PoseHold(gains="stiff")


def test_a_hold_latched_under_a_push_resists_it_from_its_first_wrench():
    # bumpless: latched with the -80 N the previous law was resisting an 80 N push with, the
    # first wrench is -80 N (the arm at rest on its pose: no error, no braking), and the held
    # push moves the body by a fraction of a millimetre (the one sample the body is pushed
    # before the first wrench applies)
    body, hold = Body(4.3), PoseHold()
    push = np.array([0.0, 80.0, 0.0])
    first = hold.wrench(body.t, body.T(), body.twist(), J, body.m * np.eye(7), -push)
    np.testing.assert_allclose(first, np.concatenate([-push, np.zeros(3)]), atol=1e-9)
    xs, _ = hold_under(body, hold, lambda t: push, 0.5)
    assert np.abs(xs - START).max() < 3e-4
    # without the measured force the same push carries it off by millimetres first
    body, hold = Body(4.3), PoseHold()
    hold.latch(body.T())
    xs, _ = hold_under(body, hold, lambda t: push, 0.5)
    assert np.abs(xs - START).max() > 1e-3


@pytest.mark.parametrize("force, inertia", [
    ([0.0, math.nan, 0.0], np.eye(6)),           # a non-finite force
    ([0.0, 1.0], np.eye(6)),                     # a malformed one
    ([0.0, 80.0, 0.0], np.full((6, 6), math.nan)),   # a non-finite inertia
    ([0.0, 80.0, 0.0], None),                    # a force without an inertia
])
@pytest.mark.parametrize("ki_per_s3", [48000.0, 0.0])
def test_a_bad_initial_force_at_the_latch_is_refused_and_changes_nothing(force, inertia,
                                                                         ki_per_s3):
    gains = PoseHoldGains(ki_per_s3=ki_per_s3)
    hold, body = PoseHold(gains), Body()
    hold.latch(body.T())
    before = (hold.position_m.copy(), hold.orientation_wxyz, hold._integral.copy())
    moved = body.T()
    moved[:3, 3] += 0.1
    with pytest.raises(ValueError):
        hold.latch(moved, None, force, inertia)
    np.testing.assert_array_equal(hold.position_m, before[0])
    assert hold.orientation_wxyz == before[1]
    np.testing.assert_array_equal(hold._integral, before[2])
    # through wrench() on an unlatched hold: nothing is latched
    fresh = PoseHold(gains)
    with pytest.raises(ValueError):
        fresh.wrench(0.0, body.T(), body.twist(), J, body.m * np.eye(7), [math.nan, 0.0, 0.0])
    assert not fresh.latched
