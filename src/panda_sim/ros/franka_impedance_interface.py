"""franka_example_controllers' cartesian impedance example controller's interface on the
controller node (``~law:=cartesian_impedance``), with franka_ros's names of both generations:

* goals: ``/equilibrium_pose`` (0.7.1) and
  ``/cartesian_impedance_example_controller/equilibrium_pose`` (0.8 and later), PoseStamped in
  any frame tf2 knows, transformed into the base frame at the message's stamp (0: the latest);
  an unknown frame or a transform too old is refused with a throttled error, the last goal
  kept;
* gains: the dynamic_reconfigure server ``/dynamic_reconfigure_compliance_param_node``
  (translational_stiffness, rotational_stiffness, nullspace_stiffness, franka's defaults and
  ranges);
* the law: :class:`~panda_sim.features.cartesian_impedance.CartesianImpedanceLaw`, one tick per
  robot state, started at the current pose, as franka's controller is when it starts: while
  the controller manager reports ``cartesian_impedance_example_controller`` stopped (asked at
  :data:`CONTROLLER_POLL_HZ` of wall time: switched off, a reflex) its equilibrium follows the arm, so that
  it starts again where the arm is.

:class:`GoalFrames` is the tf2 lookup the node's marker feedback uses too.
"""
import threading
import time

import numpy as np
import rospy
import tf2_geometry_msgs  # noqa: F401  (registers PoseStamped with tf2)
import tf2_ros
from dynamic_reconfigure.server import Server as ReconfigureServer
from geometry_msgs.msg import PoseStamped

from panda_sim.cfg import compliance_paramConfig
from panda_sim.model import interface_names as names
from panda_sim.model.interface_names import RobotNames
from panda_sim.srv import ListControllers
from panda_sim.features.cartesian_impedance import CartesianImpedanceLaw, compliance_values

#: how long a goal waits for its transform (s)
TRANSFORM_TIMEOUT_S = 0.05
#: how often the controller manager is asked whether the controller runs (Hz of wall time)
CONTROLLER_POLL_HZ = 5.0


class GoalFrames:
    """Poses in any frame tf2 knows, as poses in ``base_frame``."""

    def __init__(self, base_frame):
        self.base_frame = base_frame
        self.buffer = tf2_ros.Buffer()
        self.listener = tf2_ros.TransformListener(self.buffer)

    def to_base(self, header, pose):
        """(position, np.quaternion) of ``pose`` (stamped by ``header``) in the base frame;
        ValueError with tf2's reason when the frame is unknown or the transform too old."""
        frame = header.frame_id.lstrip("/")
        if frame in ("", self.base_frame):
            p, q = pose.position, pose.orientation
        else:
            msg = PoseStamped(header=header, pose=pose)
            msg.header.frame_id = frame
            try:
                out = self.buffer.transform(msg, self.base_frame,
                                            rospy.Duration(TRANSFORM_TIMEOUT_S))
            except (tf2_ros.LookupException, tf2_ros.ConnectivityException,
                    tf2_ros.ExtrapolationException, tf2_ros.TransformException) as e:
                raise ValueError(f"no transform from {frame!r} to {self.base_frame!r} at "
                                 f"t={header.stamp.to_sec():.3f} s: {e}") from None
            p, q = out.pose.position, out.pose.orientation
        return [p.x, p.y, p.z], np.quaternion(q.w, q.x, q.y, q.z)


class FrankaImpedanceInterface:
    """:param node: the controller node (its lock, throttled reporting, base frame)."""

    def __init__(self, node):
        self.node = node
        self.frames = GoalFrames(node.config.base_frame)
        self.law = None
        self.compliance = None
        for topic in (names.EQUILIBRIUM_POSE, names.IMPEDANCE_EQUILIBRIUM_POSE):
            rospy.Subscriber(topic, PoseStamped, self._on_pose, queue_size=20,
                             tcp_nodelay=True)
        self.reconfigure = ReconfigureServer(compliance_paramConfig, self._on_compliance,
                                             namespace=names.COMPLIANCE_PARAM_SERVER)
        # stopped by switch_controller: the equilibrium follows the arm, so that a start is
        # franka's starting() (at the current pose) whenever it is noticed
        self.stopped = False
        threading.Thread(target=self._poll_controller, name="controller_poll",
                         daemon=True).start()

    def _poll_controller(self):
        """Ask the controller manager at :data:`CONTROLLER_POLL_HZ` of wall time (one
        persistent connection) whether the controller runs."""
        proxy = None
        while not rospy.is_shutdown():
            time.sleep(1.0 / CONTROLLER_POLL_HZ)
            try:
                proxy = proxy or rospy.ServiceProxy(RobotNames().in_root(names.LIST_CONTROLLERS), ListControllers,
                                                    persistent=True)
                states = {c.name: c.state for c in proxy().controller}
            except (rospy.ServiceException, rospy.ROSException):
                proxy = None   # no controller manager (yet): as if running
                continue
            with self.node.lock:
                self.stopped = states.get(names.CARTESIAN_IMPEDANCE_CONTROLLER, "running") != "running"

    def _on_compliance(self, config, _level):
        try:
            values = compliance_values(config)
        except ValueError as e:   # (dynamic_reconfigure clamps to the ranges; NaN gets here)
            self.node.report("compliance", f"compliance refused, previous gains kept: {e}")
            return self.compliance or config
        with self.node.lock:
            self.compliance = values
            if self.law is not None:
                self.law.set_compliance(values)
        return config

    def _on_pose(self, msg):
        try:
            position, orientation = self.frames.to_base(msg.header, msg.pose)
            with self.node.lock:
                if self.law is None:
                    raise ValueError("no robot state yet")
                self.law.set_target(position, orientation)
        except ValueError as e:
            self.node.report("equilibrium_pose", f"equilibrium pose refused, previous one "
                              f"kept: {e}")

    def restart(self):
        """Start again at the next state's pose (the robot came back after a stop)."""
        self.law = None

    def step(self, snap, joints):
        """This state's torques (call under the node's lock), or None before the joints
        are known."""
        if joints is None:
            return None
        q, dq = joints
        if self.law is None:
            self.law = CartesianImpedanceLaw(snap.T_base_ee, q, self.compliance)
            rospy.loginfo("panda_controller: cartesian impedance started at EE "
                          "[%.4f, %.4f, %.4f] m", *snap.T_base_ee[:3, 3])
        elif self.stopped:
            self.law.start(snap.T_base_ee, q)
        # the damping from the state's own twist (J dq of that instant); q, dq (a topic of
        # their own, possibly a state older) only in the null-space term
        return self.law.step(snap.T_base_ee, snap.jacobian, q, dq, snap.coriolis_nm, snap.twist)
