#!/usr/bin/env python3
"""A client that behaves like the thesis's starting script (appendix A.1), for panda_simulator.

What it does, as the thesis's script does:

* subscribes to ``<ns>/custom_franka_state_controller/robot_state`` (Jacobian ``O_Jac_EE`` and
  twist ``O_dP_EE``) and ``.../tip_state`` (pose ``O_T_EE``), queue_size 1, tcp_nodelay; the
  types are imported from ``franka_core_msgs``;
* waits for both, takes the current pose as its goal, and from then on publishes a
  TORQUE_MODE ``JointCommand`` (names panda_joint1..7, header stamp left at 0) at 100 Hz on
  ``<ns>/motion_controller/arm/joint_commands`` with tau = J^T F, F the task-space PD of
  :mod:`thesis_law` (gains 50/25 and 10/1);
* serves an interactive marker ("basic_control" server) and takes the marker's pose as its new
  goal, position and orientation, when a feedback with event MOUSE_UP arrives;
* its control loop runs "while error > 5 mm: command, sleep" inside an endless outer loop that
  resets the error, so in the thesis's script the commands never stop. ``stop_when_reached``
  makes it really stop commanding while |e_pos| + |e_ori| < 5 mm (what the script's inner loop
  seems to intend); the arm is then held by the simulator after its command timeout.

Usable as a library (the test process owns the node) or as a script:
``python3 test/integration/thesis_a1_client.py [--stop-when-reached]`` beside a running
``roslaunch panda_sim sim.launch``.
"""
import argparse
import threading

import numpy as np
import rospy
from franka_core_msgs.msg import EndPointState, JointCommand, RobotState
from geometry_msgs.msg import Pose
from interactive_markers.interactive_marker_server import InteractiveMarkerServer
from visualization_msgs.msg import (InteractiveMarker, InteractiveMarkerControl,
                                    InteractiveMarkerFeedback, Marker)

import thesis_law as law

MARKER_SERVER = "basic_control"
MARKER_NAME = "thesis_goal"


class ThesisA1Client:
    """The A.1 script as an object: ``start()``, then goals by marker feedback, ``stop()``."""

    node_name = "ts_control_sim_only"

    def __init__(self, namespace="panda_simulator", stop_when_reached=False):
        ns = "/" + namespace.strip("/") + "/"
        self.stop_when_reached = bool(stop_when_reached)
        self._lock = threading.Lock()
        self._jacobian = None        # (6, 7)
        self._twist = None           # (6,) linear, angular
        self._T_base_ee = None       # (4, 4)
        self.goal_position_m = None
        self.goal_R = None
        self.error = float("inf")    # the script's |e_pos| + |e_ori| at the last sample
        self.commands_sent = 0
        self.robot_modes_seen = set()
        self.robot_mode = None       # of the last robot_state
        self.errors_seen = set()     # names of franka_msgs/Errors flags seen set
        self._stop = threading.Event()
        self._thread = None
        self._server = None
        self._state_sub = rospy.Subscriber(
            ns + "custom_franka_state_controller/robot_state", RobotState, self._on_robot_state,
            queue_size=1, tcp_nodelay=True)
        self._tip_sub = rospy.Subscriber(
            ns + "custom_franka_state_controller/tip_state", EndPointState, self._on_tip_state,
            queue_size=1, tcp_nodelay=True)
        self._pub = rospy.Publisher(ns + "motion_controller/arm/joint_commands", JointCommand,
                                    queue_size=1, tcp_nodelay=True)
        self._command = JointCommand(mode=JointCommand.TORQUE_MODE, names=list(law.JOINT_NAMES))

    # -- state callbacks -----------------------------------------------------------------
    def _on_robot_state(self, msg):
        J = law.matrix_from_column_major(msg.O_Jac_EE, 6, 7)
        twist = np.asarray(msg.O_dP_EE, dtype=float)
        flags = {f for f in msg.current_errors.__slots__ if getattr(msg.current_errors, f)}
        with self._lock:
            self._jacobian, self._twist = J, twist
            self.robot_modes_seen.add(msg.robot_mode)
            self.robot_mode = msg.robot_mode
            self.errors_seen |= flags

    def _on_tip_state(self, msg):
        T = law.matrix_from_column_major(msg.O_T_EE, 4, 4)
        with self._lock:
            self._T_base_ee = T

    def pose(self):
        """The last tip_state pose (4x4, base frame) or None."""
        with self._lock:
            return None if self._T_base_ee is None else self._T_base_ee.copy()

    def wait_for_states(self, timeout_s=60.0):
        deadline = rospy.get_time() + timeout_s
        while not rospy.is_shutdown():
            with self._lock:
                ready = self._jacobian is not None and self._T_base_ee is not None
            if ready:
                return True
            if rospy.get_time() > deadline:
                return False
            rospy.sleep(0.01)
        return False

    # -- goal ----------------------------------------------------------------------------
    def process_feedback(self, feedback):
        """The marker callback: a MOUSE_UP feedback's pose becomes the goal."""
        if feedback.event_type != InteractiveMarkerFeedback.MOUSE_UP:
            return
        p, q = feedback.pose.position, feedback.pose.orientation
        try:
            R = law.matrix_from_quaternion(q.w, q.x, q.y, q.z)
        except ValueError as exc:
            rospy.logerr_throttle(1.0, f"thesis A.1 client: goal ignored: {exc}")
            return
        self.set_goal([p.x, p.y, p.z], R)

    def set_goal(self, position_m, R):
        with self._lock:
            self.goal_position_m = np.asarray(position_m, dtype=float)
            self.goal_R = np.asarray(R, dtype=float)

    def goal(self):
        """(position, R) to track at this sample; A.3 moves it along its circle."""
        with self._lock:
            return self.goal_position_m, self.goal_R

    # -- the loop ------------------------------------------------------------------------
    def start(self, timeout_s=60.0):
        if not self.wait_for_states(timeout_s):
            raise RuntimeError("thesis A.1 client: no robot_state/tip_state received")
        T = self.pose()
        self.set_goal(T[:3, 3], T[:3, :3])   # the goal starts at the current pose
        self._server = InteractiveMarkerServer(MARKER_SERVER)
        self._server.insert(self._goal_marker(T), self.process_feedback)
        self._server.applyChanges()
        self._stop.clear()
        self._thread = threading.Thread(target=self._control_loop, daemon=True)
        self._thread.start()

    def stop(self):
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        if self._server is not None:
            self._server.clear()
            self._server.applyChanges()

    def shutdown(self):
        self.stop()
        for handle in (self._state_sub, self._tip_sub, self._pub):
            handle.unregister()

    def step(self):
        """One sample of the law: returns the command sent, or None (reached and stopping)."""
        with self._lock:
            J, twist, T = self._jacobian, self._twist, self._T_base_ee
        p_goal, R_goal = self.goal()
        tau, self.error = law.pd_torque(T, twist, J, p_goal, R_goal)
        if self.stop_when_reached and self.error <= law.REACHED_ERROR:
            return None
        self._command.effort = tau.tolist()   # header.stamp stays 0, as in the thesis
        self._pub.publish(self._command)
        self.commands_sent += 1
        return self._command

    def _control_loop(self):
        rate = rospy.Rate(law.RATE_HZ)
        while not (self._stop.is_set() or rospy.is_shutdown()):
            self.step()
            try:
                rate.sleep()
            except rospy.ROSInterruptException:
                break

    @staticmethod
    def _goal_marker(T):
        marker = InteractiveMarker(name=MARKER_NAME, description="goal", scale=0.2)
        marker.header.frame_id = "panda_link0"
        marker.pose = pose_from_matrix(T)
        sphere = Marker(type=Marker.SPHERE)
        sphere.scale.x = sphere.scale.y = sphere.scale.z = 0.05
        sphere.color.r, sphere.color.a = 1.0, 0.6
        handle = InteractiveMarkerControl(interaction_mode=InteractiveMarkerControl.MOVE_ROTATE_3D,
                                          always_visible=True)
        handle.markers.append(sphere)
        marker.controls.append(handle)
        return marker


def pose_from_matrix(T):
    """geometry_msgs/Pose of a 4x4 pose."""
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in T[:3, 3])
    v = law.quaternion_vector_from_matrix(T[:3, :3])
    w = float(np.sqrt(max(0.0, 1.0 - float(v @ v))))
    pose.orientation.x, pose.orientation.y, pose.orientation.z = (float(c) for c in v)
    pose.orientation.w = w
    return pose


def main(client_class=ThesisA1Client):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--namespace", default="panda_simulator")
    parser.add_argument("--stop-when-reached", action="store_true")
    args = parser.parse_args(rospy.myargv()[1:])
    rospy.init_node(client_class.node_name)
    client = client_class(args.namespace, stop_when_reached=args.stop_when_reached)
    rospy.on_shutdown(client.stop)
    client.start()
    rospy.loginfo("thesis client running; drag the 'basic_control' marker in RViz")
    rospy.spin()


if __name__ == "__main__":
    main()
