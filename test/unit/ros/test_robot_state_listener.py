"""Listening to a robot's state: robot_state and tip_state of the same stamp paired into one
snapshot (column-major arrays read back as matrices), a pair of different cycles never mixed
(subscribers stubbed: no master)."""
import numpy as np
import pytest
import rospy

from panda_sim.model.interface_names import ROBOT_STATE, TIP_STATE, in_namespace
from panda_sim.msg import EndPointState, RobotState
from panda_sim.ros import robot_state_listener as rsl

T = np.arange(16.0).reshape(4, 4)
J = np.arange(42.0).reshape(6, 7)
M = np.arange(49.0).reshape(7, 7)


def _robot(stamp):
    msg = RobotState()
    msg.header.stamp = stamp
    msg.time = stamp.to_sec()
    msg.O_Jac_EE = J.flatten(order="F").tolist()
    msg.mass_matrix = M.flatten(order="F").tolist()
    msg.O_dP_EE = [0.1, 0.2, 0.3, 0.0, 0.0, 0.0]
    msg.gravity = [1.0] * 7
    msg.coriolis = [2.0] * 7
    msg.robot_mode = 2
    return msg


def _tip(stamp):
    msg = EndPointState()
    msg.header.stamp = stamp
    msg.O_T_EE = T.flatten(order="F").tolist()
    msg.O_F_ext_hat_K.wrench.force.z = -5.0
    msg.O_F_ext_hat_K.wrench.torque.x = 0.5
    return msg


def test_a_snapshot_reads_the_column_major_arrays_back_as_matrices():
    snap = rsl.snapshot_from_messages(_robot(rospy.Time(2)), _tip(rospy.Time(2)))
    np.testing.assert_array_equal(snap.T_base_ee, T)
    np.testing.assert_array_equal(snap.jacobian, J)
    np.testing.assert_array_equal(snap.mass_matrix, M)
    np.testing.assert_array_equal(snap.position_m, T[:3, 3])
    np.testing.assert_array_equal(snap.wrench_ext_o, [0.0, 0.0, -5.0, 0.5, 0.0, 0.0])
    assert (snap.time_s, snap.robot_mode, snap.stamp) == (2.0, 2, rospy.Time(2))


@pytest.fixture
def subscribed(monkeypatch):
    subs = {}

    class Subscriber:
        def __init__(self, name, kind, callback, **_kw):
            subs[name] = (kind, callback)

        def unregister(self):
            pass
    monkeypatch.setattr(rsl.rospy, "Subscriber", Subscriber)
    return subs


def test_the_two_topics_are_paired_by_stamp(subscribed):
    snaps = []
    listener = rsl.RobotStateListener(snaps.append, robot_namespace="panda_simulator")
    robot_cb = subscribed[in_namespace("panda_simulator", ROBOT_STATE)][1]
    tip_cb = subscribed[in_namespace("panda_simulator", TIP_STATE)][1]
    robot_cb(_robot(rospy.Time(1)))
    tip_cb(_tip(rospy.Time(2)))          # another cycle's tip: no snapshot
    assert snaps == []
    robot_cb(_robot(rospy.Time(2)))      # now both of cycle 2
    assert [s.stamp for s in snaps] == [rospy.Time(2)] and listener.latest is snaps[0]
    tip_cb(_tip(rospy.Time(2)))          # the pair was used up: a lone tip waits
    assert len(snaps) == 1
    listener.unregister()
