"""franka_ros's view of the simulated robot (panda_sim.sim.franka_state): frames, wrench sign and
point, the load in the robot's model (a matching set_load lowers the at-rest residual), the
joint position loop's stiffness, and the FrankaState fields of one instant."""
from types import SimpleNamespace

import numpy as np
import pytest

from panda_sim.model.dynamics import PandaDynamics
from panda_sim.model.kinematics import T_base_flange, T_flange_hand
from panda_sim.model.panda_model import IDENTIFIED_INERTIALS, NEUTRAL_Q_RAD
from panda_sim.sim import franka_state as fs
from panda_sim.sim.contact_monitor import ContactThresholds, contact_flags
from panda_sim.model.force_sign import ENVIRONMENT_ON_ROBOT, ROBOT_ON_ENVIRONMENT
from panda_sim.sim.external_force_estimator import EstimatorParams
from panda_sim.sim.plants import PlantSpec, with_payload
from panda_sim.sim.simulated_robot import RobotParams, RobotStatus
from panda_sim.sim.world import SimWorld


def test_default_F_T_EE_is_frankas_hand_tcp():
    T = fs.DEFAULT_F_T_EE
    assert T[2, 3] == pytest.approx(0.1034)
    assert np.arctan2(T[1, 0], T[0, 0]) == pytest.approx(-np.pi / 4)


def test_not_idle_error_is_libfrankas_string():
    assert fs.not_idle_error("set_load") == (
        "libfranka: Set Load command rejected: command not possible in the current mode!")
    assert set(fs.IDLE_ONLY_COMMANDS) == {
        "set_joint_impedance", "set_cartesian_impedance", "set_EE_frame", "set_K_frame",
        "set_force_torque_collision_behavior", "set_full_collision_behavior", "set_load"}


def test_transform_from_column_major_round_trips_and_refuses_non_transforms():
    T = T_flange_hand(tcp=True)
    assert np.allclose(fs.transform_from_column_major(fs.column_major(T), "F_T_EE"), T)
    with pytest.raises(ValueError, match="F_T_EE must be a homogeneous transform"):
        fs.transform_from_column_major([0.0] * 15, "F_T_EE")
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(ValueError, match="EE_T_K must be a homogeneous transform"):
        fs.transform_from_column_major(fs.column_major(bad), "EE_T_K")


def test_load_from_request_validates():
    load = fs.Load.from_request(0.5, [0, 0, 0.05], fs.column_major(np.diag([1e-3, 2e-3, 3e-3])))
    assert load.mass_kg == 0.5 and np.allclose(np.diag(load.inertia_kgm2), [1e-3, 2e-3, 3e-3])
    for args, match in (((-1.0, [0] * 3, [0] * 9), "mass"), ((1.0, [0] * 2, [0] * 9), "center"),
                        ((1.0, [0] * 3, [0, 1] + [0] * 7), "symmetric")):
        with pytest.raises(ValueError, match=match):
            fs.Load.from_request(*args)


def test_combined_inertia_is_the_parallel_axis_sum():
    m, c, inertia = fs.combined_inertia([(1.0, [0, 0, 0], np.zeros((3, 3))),
                                         (1.0, [0, 0, 2.0], np.zeros((3, 3)))])
    assert m == 2.0 and np.allclose(c, [0, 0, 1.0])
    assert np.allclose(inertia, np.diag([2.0, 2.0, 0.0]))


def test_libfranka_sign_whatever_force_sign():
    assert fs.libfranka_sign(ENVIRONMENT_ON_ROBOT) == -1.0
    assert fs.libfranka_sign(ROBOT_ON_ENVIRONMENT) == 1.0


def test_franka_wrenches_move_the_moment_to_K_and_rotate_into_K():
    T_O_K = np.eye(4)
    T_O_K[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]   # 90 deg about z
    T_O_K[:3, 3] = [0, 0, 0.1]
    w = np.r_[1.0, 0, 0, 0, 0, 0]   # 1 N along x at the origin
    o, k = fs.franka_wrenches(w, np.zeros(3), T_O_K, -1.0)
    # libfranka's sign: -1 N along x; about K (0.1 m above): (0 - p_K) x f = (0,0,-0.1) x (-1,0,0)
    assert np.allclose(o, [-1, 0, 0, 0, 0.1, 0])
    assert np.allclose(k, [0, 1, 0, 0.1, 0, 0])


def _terms_at(q, model):
    return model.evaluate(q, np.zeros(7))


def test_state_fields_put_O_T_EE_at_F_T_EE_whatever_the_simulators_hand_frame():
    q = NEUTRAL_Q_RAD
    expected = T_base_flange(q) @ fs.DEFAULT_F_T_EE
    for tcp in (False, True):
        model = PandaDynamics(ee_tcp=tcp)
        terms = _terms_at(q, model)
        est = SimpleNamespace(wrench_o=np.r_[0, 0, -10.0, 0, 0, 0],
                              tau_ext_filtered_nm=np.ones(7))
        status = RobotStatus(q_d_rad=q.copy(), dq_d_radps=np.zeros(7))
        contact = contact_flags(np.zeros(7), np.zeros(6), ContactThresholds().validated())
        hand = (0.73, np.zeros(3), np.eye(3) * 1e-3)
        f = fs.franka_state_fields(1.5, terms, status, T_flange_hand(tcp), terms.T_base_ee,
                                   est, contact, fs.FrankaFrames(), hand,
                                   ENVIRONMENT_ON_ROBOT, 0.9)
        O_T_EE = np.reshape(f["O_T_EE"], (4, 4), order="F")
        assert np.allclose(O_T_EE, expected, atol=1e-6)
        assert np.allclose(np.reshape(f["O_T_EE_d"], (4, 4), order="F"), expected, atol=1e-6)
        # -10 N along z pushing on the robot reads +10 N in libfranka's sign
        assert f["O_F_ext_hat_K"][2] == pytest.approx(10.0)
        assert f["tau_ext_hat_filtered"] == [-1.0] * 7
        assert f["time"] == 1.5 and f["control_command_success_rate"] == 0.9
        assert f["m_total"] == pytest.approx(0.73) and f["m_load"] == 0.0


def test_set_load_changes_the_models_gravity_and_zero_removes_it():
    q = NEUTRAL_Q_RAD
    carried = PandaDynamics(with_payload(IDENTIFIED_INERTIALS, 1.0))   # 0.1 m along z
    model = PandaDynamics()
    plain = model.gravity_nm(q)
    model.set_load(1.0, [0, 0, 0.1], np.zeros((3, 3)))
    assert np.allclose(model.gravity_nm(q), carried.gravity_nm(q), atol=1e-9)
    model.set_load(0.0, [0, 0, 0], np.zeros((3, 3)))
    assert np.allclose(model.gravity_nm(q), plain, atol=1e-12)


def _residual_at_rest(set_load):
    """|F| of the estimate after 1 s at rest, the plant carrying 1 kg the model is told of
    (or not)."""
    plant = PlantSpec("loaded", with_payload(IDENTIFIED_INERTIALS, 1.0), IDENTIFIED_INERTIALS)
    world = SimWorld(1e-3)
    try:
        arm = world.add_arm(RobotParams(), EstimatorParams(inertials=plant.model_inertials),
                            ContactThresholds().validated(),
                            model=PandaDynamics(plant.model_inertials), plant=plant)
        arm.reset(NEUTRAL_Q_RAD)
        if set_load:
            arm.set_load(1.0, [0, 0, 0.1], np.zeros((3, 3)))
        for _ in range(1000):
            world.step()
        return float(np.linalg.norm(arm.estimate.wrench_o[:3]))
    finally:
        world.close()


def test_a_matching_set_load_lowers_the_at_rest_residual():
    without, with_load = _residual_at_rest(False), _residual_at_rest(True)
    assert without > 5.0            # about the payload's weight, 9.8 N
    assert with_load < 0.2 * without


def test_set_position_loop_stiffness_changes_the_hold_and_refuses_bad_values():
    world = SimWorld(1e-3)
    try:
        arm = world.add_arm(RobotParams(), EstimatorParams(), ContactThresholds().validated())
        robot = arm.robot
        robot.set_position_loop_stiffness(np.full(7, 100.0))
        assert np.all(robot.params.hold_stiffness_nmprad == 100.0)
        with pytest.raises(ValueError, match="joint_stiffness"):
            robot.set_position_loop_stiffness([1.0] * 6)
        assert np.all(robot.params.hold_stiffness_nmprad == 100.0)
    finally:
        world.close()
