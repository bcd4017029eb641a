"""Reading an experiment's bag: runs split at the reproduction's markers (labels and events
kept), series in robot time from the header stamps, a restarted simulator's older session
dropped, a bag without markers one run (bags written here, no master)."""
import json

import numpy as np
import rosbag
import rospy
from geometry_msgs.msg import WrenchStamped
from std_msgs.msg import String

from panda_sim.experiments.plan import APPLIED, EVENTS, RUN_MARKER, TIP_STATE
from panda_sim.msg import EndPointState
from panda_sim.ros.experiment_bags import read_runs, wait_for_closed_bag


def _tip(t_s, z_m):
    msg = EndPointState()
    msg.header.stamp = rospy.Time.from_sec(t_s)
    T = np.eye(4)
    T[:3, 3] = [0.3, 0.0, z_m]
    msg.O_T_EE = T.flatten(order="F").tolist()
    msg.O_F_ext_hat_K.wrench.force.z = -z_m
    return msg


def _write(path, items):
    with rosbag.Bag(str(path), "w") as bag:
        for i, (topic, msg) in enumerate(items):
            bag.write(topic, msg, rospy.Time(100 + i))


def _marker(**m):
    return RUN_MARKER, String(json.dumps(m))


def test_runs_are_split_at_the_markers(tmp_path):
    applied = WrenchStamped()
    applied.header.stamp = rospy.Time.from_sec(1.5)
    applied.wrench.force.z = -5.0
    _write(tmp_path / "a.bag", [
        _marker(event="start", label="stiffness", seed=3),
        (TIP_STATE, _tip(1.0, 0.5)), (TIP_STATE, _tip(2.0, 0.49)), (APPLIED, applied),
        _marker(event="window", onset_s=1.5), (EVENTS, String("push")),
        _marker(event="end"),
        _marker(event="start", label="path"), (TIP_STATE, _tip(0.5, 0.6)),
        _marker(event="end")])
    first, second = read_runs(str(tmp_path / "a.bag"))
    assert (first.label, first.meta["seed"], second.label) == ("stiffness", 3, "path")
    np.testing.assert_array_equal(first.tip_t, [1.0, 2.0])
    np.testing.assert_allclose(first.tip_position_m[:, 2], [0.5, 0.49])
    np.testing.assert_allclose(first.tip_force_n[:, 2], [-0.5, -0.49])
    np.testing.assert_array_equal(first.applied_force_n, [[0.0, 0.0, -5.0]])
    assert first.markers_of("window") == [{"event": "window", "onset_s": 1.5}]
    assert first.events == ["push"] and second.events == []
    assert second.tip_t.tolist() == [0.5] and first.path_m.shape == (0, 3)


def test_a_bag_without_markers_is_one_run_of_its_last_session(tmp_path):
    # robot time jumps back by more than 0.5 s: the simulator restarted
    _write(tmp_path / "b.bag", [(TIP_STATE, _tip(t, 0.5)) for t in (5.0, 6.0, 1.0, 2.0)])
    (run,) = read_runs(str(tmp_path / "b.bag"), default_label="main job")
    assert run.label == "main job" and run.tip_t.tolist() == [1.0, 2.0]
    assert run.goal_t.size == 0 and run.effort_nm.shape == (0, 7)


def test_a_bag_still_being_written_is_not_closed(tmp_path):
    path = str(tmp_path / "c.bag")
    open(path + ".active", "w").close()
    assert wait_for_closed_bag(path, timeout_s=0.2) is False
    _write(tmp_path / "c.bag", [])
    (tmp_path / "c.bag.active").unlink()
    assert wait_for_closed_bag(path, timeout_s=0.2) is True
