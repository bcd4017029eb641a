"""Property tests (hypothesis) of the library against hostile input: whatever arrives, the
parsers refuse with ValueError or a rejection, and what they let through is finite and within
its limits. (Other modules' own property tests: test_compliance, test_workspace,
test_pose_math.)"""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from panda_sim.sim.body_wrench import (MAX_FORCE_N, MAX_SCHEDULED, MAX_TORQUE_NM, BodyNames,
                                       WrenchSchedule)
from panda_sim.features.compliance import ComplianceController, ComplianceParams
from panda_sim.sim.joint_command import (ALL_MODES, CommandRejection, ParsedCommand,
                                         parse_joint_command)
from panda_sim.model.panda_model import ARM_JOINT_NAMES, PANDA_LIMITS
from panda_sim.model.pose_math import (as_unit_quaternion, quatdiff_in_euler,
                                       quaternion_from_rotation_matrix,
                                       rotation_matrix_from_quaternion)
from panda_sim.features.controller.controller_config import (SANE_MAXIMA, TUNING_DEFAULTS,
                                                             config_from_params,
                                                             resolve_tuning_values,
                                                             tuning_from_values)
from panda_sim.model.torque_shaping import shape_torque
from panda_sim.features.workspace import WallParams, WorkspaceGuard
from panda_sim.features.workspace_regions import (MAX_COORDINATE_M, BoxRegion, CylinderRegion,
                                                  SphereRegion)

PROPS = settings(max_examples=60, deadline=None)
any_float = st.floats(allow_nan=True, allow_infinity=True)
wild_float = st.one_of(any_float, st.sampled_from([0.0, -0.0, 1e308, -1e308, 5e-324]))
names = st.lists(st.one_of(st.sampled_from(ARM_JOINT_NAMES), st.text(max_size=12)),
                 max_size=10)
arrays = st.lists(wild_float, max_size=10)


# -- JointCommand parsing ---------------------------------------------------------------------

@PROPS
@given(mode=st.one_of(st.integers(-2**40, 2**40), st.sampled_from(ALL_MODES)), names=names,
       position=arrays, velocity=arrays, effort=arrays)
def test_joint_command_parsing_refuses_or_returns_finite_complete_arrays(mode, names, position,
                                                                         velocity, effort):
    out = parse_joint_command(mode, names, position, velocity, effort)
    if isinstance(out, CommandRejection):
        assert out.kind and out.message
        return
    assert isinstance(out, ParsedCommand) and out.mode == mode
    for field in ("position", "velocity", "effort"):
        a = getattr(out, field)
        if a is not None:
            assert a.shape == (7,) and np.all(np.isfinite(a))
    if out.position is not None:
        assert np.all((out.position >= PANDA_LIMITS.q_min_rad)
                      & (out.position <= PANDA_LIMITS.q_max_rad))


@PROPS
@given(perm=st.permutations(range(7)), effort=st.lists(wild_float, min_size=7, max_size=7))
def test_a_torque_command_in_any_order_is_taken_exactly_when_finite(perm, effort):
    out = parse_joint_command(3, [ARM_JOINT_NAMES[i] for i in perm], effort=effort)
    if all(math.isfinite(e) for e in effort):
        assert isinstance(out, ParsedCommand)
        for k, i in enumerate(perm):
            assert out.effort[i] == effort[k]
    else:
        assert isinstance(out, CommandRejection) and out.kind == "not_finite"


@PROPS
@given(mode=st.one_of(st.integers(0, 9), st.text(max_size=3), st.none(), st.floats()),
       values=st.one_of(st.lists(st.one_of(st.integers(-10**400, 10**400), st.text(max_size=3),
                                           st.none(), st.lists(st.floats(), max_size=2)),
                                 min_size=7, max_size=7),
                        st.text(max_size=7), st.none(), st.integers()))
def test_joint_command_parsing_never_raises_whatever_python_passes(mode, values):
    # a ROS message carries ints and floats only; from Python anything is refused, not raised
    out = parse_joint_command(mode, ARM_JOINT_NAMES, position=values, velocity=values,
                              effort=values)
    assert isinstance(out, (ParsedCommand, CommandRejection))
    if isinstance(out, ParsedCommand):
        assert all(np.all(np.isfinite(a)) for a in (out.position, out.velocity, out.effort)
                   if a is not None)


# -- the drives -------------------------------------------------------------------------------

@PROPS
@given(request=st.lists(wild_float.filter(lambda v: not math.isnan(v)), min_size=7, max_size=7),
       previous=st.lists(st.floats(-87.0, 87.0), min_size=7, max_size=7))
def test_shaped_torque_stays_within_the_limits_and_the_rate(request, previous):
    previous = np.minimum(np.abs(previous), PANDA_LIMITS.tau_max_nm) * np.sign(previous)
    tau, saturated = shape_torque(request, previous, PANDA_LIMITS.tau_max_nm,
                                  PANDA_LIMITS.dtau_max_nmps, 1e-3)
    assert np.all(np.isfinite(tau))
    assert np.all(np.abs(tau) <= PANDA_LIMITS.tau_max_nm)
    assert np.all(np.abs(tau - previous) <= PANDA_LIMITS.dtau_max_nmps * 1e-3 + 1e-9)
    np.testing.assert_array_equal(saturated, tau != np.asarray(request))


# -- the workspace guard ----------------------------------------------------------------------

REGIONS = [SphereRegion([0.3, 0.0, 0.5], 0.5), BoxRegion([0.2, -0.3, 0.2], [0.6, 0.3, 0.8]),
           CylinderRegion([0.3, 0.0, 0.5], 0.3, 0.6)]
extreme = st.floats(-1e150, 1e150, allow_nan=False)


@PROPS
@given(i=st.integers(0, len(REGIONS) - 1), p=st.lists(wild_float, min_size=3, max_size=3))
def test_a_filtered_goal_is_inside_the_region_or_refused(i, p):
    guard = WorkspaceGuard(REGIONS[i], "enforce")
    try:
        goal = guard.filter_goal(p)
    except ValueError:   # NaN/inf, or not a physical position
        assert not all(abs(v) <= MAX_COORDINATE_M for v in p)
        return
    assert np.all(np.isfinite(goal))
    assert REGIONS[i].contains(goal, tol=1e-9)


@PROPS
@given(i=st.integers(0, len(REGIONS) - 1), p=st.lists(extreme, min_size=3, max_size=3),
       v=st.lists(st.floats(-100, 100), min_size=3, max_size=3),
       w=st.lists(st.floats(-1e6, 1e6), min_size=6, max_size=6))
def test_the_wall_never_outputs_non_finite_wrenches(i, p, v, w):
    guard = WorkspaceGuard(REGIONS[i], "enforce", WallParams(stiffness_npm=1e4))
    try:
        out = guard.correct_wrench(p, v, w)
    except ValueError:
        assert not all(abs(c) <= MAX_COORDINATE_M for c in p)
        return
    assert out.shape == (6,) and np.all(np.isfinite(out))


# -- compliance -------------------------------------------------------------------------------

samples = st.lists(st.tuples(st.floats(-0.01, 0.2), st.lists(wild_float, min_size=3, max_size=3),
                             st.lists(wild_float, min_size=3, max_size=3),
                             st.lists(wild_float, min_size=3, max_size=3)),
                   min_size=1, max_size=20)


@settings(max_examples=30, deadline=None)
@given(samples, st.sampled_from(["damped", "thesis_text", "appendix_code"]))
def test_compliance_never_outputs_non_finite_whatever_it_is_fed(seq, profile):
    home = np.array([0.3, 0.0, 0.5])
    ctrl = ComplianceController(getattr(ComplianceParams, profile)(), home)
    t = 0.0
    for dt, force, position, velocity in seq:
        t += dt
        out = ctrl.update(t, force, position, velocity, np.zeros(6))
        assert np.all(np.isfinite(out.wrench_6)), (out.mode, out.wrench_6)


# -- pose math --------------------------------------------------------------------------------

quat4 = st.lists(wild_float, min_size=4, max_size=4)


@PROPS
@given(quat4)
def test_unit_quaternion_refuses_or_normalises(wxyz):
    try:
        q = as_unit_quaternion(np.quaternion(*wxyz))
    except ValueError:
        return
    assert all(math.isfinite(v) for v in (q.w, q.x, q.y, q.z))
    assert abs(q.norm() - 1.0) < 1e-9
    R = rotation_matrix_from_quaternion(q)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-9)
    back = quaternion_from_rotation_matrix(R)
    assert min(abs((back - q).norm()), abs((back + q).norm())) < 1e-6
    d = quatdiff_in_euler(q, q)
    np.testing.assert_allclose(d, 0.0, atol=1e-9)


# -- live tuning (dynamic_reconfigure's values) -----------------------------------------------

CFG = config_from_params({"law": "compliance"})
GOOD = resolve_tuning_values({}, "damped")
tunable = sorted(n for n in TUNING_DEFAULTS if n in GOOD)


@PROPS
@given(name=st.sampled_from(tunable), value=wild_float)
def test_tuning_never_takes_a_non_finite_negative_or_insane_value(name, value):
    try:
        tuning = tuning_from_values({**GOOD, name: value}, CFG)
    except ValueError as exc:
        assert str(exc)
        return
    v = tuning.values[name]
    assert math.isfinite(v)
    if name in SANE_MAXIMA:
        assert v <= SANE_MAXIMA[name]
    if name != "k_smoothen":
        assert v >= 0.0
    else:
        assert abs(v) <= 1.0
    ff = tuning.compliance.force_filter
    assert ff.drift_threshold_n < ff.minimum_force_n < ff.security_threshold_n


# -- Gazebo-style wrench requests -------------------------------------------------------------

@PROPS
@given(force=st.lists(wild_float, min_size=3, max_size=3),
       torque=st.lists(wild_float, min_size=3, max_size=3),
       point=st.lists(wild_float, min_size=3, max_size=3),
       start=wild_float, duration=wild_float,
       body=st.sampled_from(["panda::panda_link7", "panda_hand", "panda::nothing", "", "::"]))
def test_a_wrench_request_is_refused_or_bounded_and_finite(force, torque, point, start,
                                                           duration, body):
    s = WrenchSchedule(BodyNames({"panda_link7": "panda_link7", "panda_hand": "panda_link7"}))
    res = s.apply(body, "", point, force, torque, start, duration, 1.0, lambda b: np.eye(3))
    assert res.status_message
    if not res.success or res.wrench is None:
        assert len(s) == 0
        return
    w = res.wrench
    assert np.all(np.isfinite(w.force_n)) and np.all(np.isfinite(w.torque_nm))
    assert np.linalg.norm(w.force_n) <= MAX_FORCE_N
    assert np.linalg.norm(w.torque_nm) <= MAX_TORQUE_NM
    for f, t in s.active(w.start_s, 1e-3).values():
        assert np.all(np.isfinite(f)) and np.all(np.isfinite(t))


def test_a_flood_of_until_cleared_wrenches_is_bounded():
    s = WrenchSchedule(BodyNames({"panda_link7": "panda_link7"}))
    results = [s.apply("panda_link7", "", (0, 0, 0), (1.0, 0, 0), (0, 0, 0), 0.0, -1.0, 0.0,
                       lambda b: np.eye(3)) for _ in range(MAX_SCHEDULED + 10)]
    assert all(r.success for r in results[:MAX_SCHEDULED])
    assert not any(r.success for r in results[MAX_SCHEDULED:])
    assert "clear_body_wrenches" in results[-1].status_message
    assert len(s) == MAX_SCHEDULED
    assert s.clear("panda_link7") == MAX_SCHEDULED
    assert s.apply("panda_link7", "", (0, 0, 0), (1.0, 0, 0), (0, 0, 0), 0.0, -1.0, 0.0,
                   lambda b: np.eye(3)).success


@pytest.mark.parametrize("force,point,ok", [((MAX_FORCE_N, 0, 0), (0, 0, 0), True),
                                            ((MAX_FORCE_N * 1.001, 0, 0), (0, 0, 0), False),
                                            ((100.0, 0, 0), (0, 20.0, 0), False),  # 2000 Nm
                                            ((100.0, 0, 0), (0, 5.0, 0), True)])
def test_wrench_bounds_include_the_reference_points_moment(force, point, ok):
    s = WrenchSchedule(BodyNames({"panda_link7": "panda_link7"}))
    res = s.apply("panda_link7", "", point, force, (0, 0, 0), 0.0, 1.0, 0.0, lambda b: np.eye(3))
    assert res.success is ok, res.status_message


# -- counting rejections from several callback threads ------------------------------------------

def test_throttled_reporter_counts_every_report_from_many_threads():
    import threading

    from panda_sim.model.throttle import ThrottledReporter
    r = ThrottledReporter(period_s=2.0)
    errors = []

    def flood(kind):
        for i in range(2000):
            r.report(kind, i * 1e-4)

    def read():   # the simulator's diagnostics iterate the counts while callbacks add kinds
        try:
            for _ in range(300):
                sum(r.counts_snapshot().values())
        except RuntimeError as exc:
            errors.append(exc)
    threads = [threading.Thread(target=flood, args=(f"k{i % 3}/{i}",)) for i in range(8)]
    threads += [threading.Thread(target=read) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert sum(r.counts_snapshot().values()) == 8 * 2000
