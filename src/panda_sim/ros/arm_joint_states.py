"""The arm's joint positions and velocities for the controller node, from
``<ns>/custom_franka_state_controller/joint_states`` (RobotState carries no q, dq), in
:data:`~panda_sim.model.panda_model.ARM_JOINT_NAMES` order: a name matches bare or under a
prefix (``robot1/panda_joint1``).
"""
import numpy as np
import rospy
from sensor_msgs.msg import JointState

from panda_sim.model import interface_names as names
from panda_sim.model.interface_names import in_namespace
from panda_sim.model.panda_model import ARM_JOINT_NAMES


class ArmJointStates:
    """``latest``: ``(q, dq)`` of the newest message, or None (none yet, or :meth:`forget`).
    A message without the arm's joints is reported through ``report(kind, message)``."""

    def __init__(self, namespace, report):
        self.latest = None
        self._report = report
        self._index = None
        self._count = 0
        rospy.Subscriber(in_namespace(namespace, names.STATE_JOINT_STATES), JointState,
                         self._on_joints, queue_size=1, tcp_nodelay=True)

    def forget(self):
        """No joints until the next message (a restarted robot's arrive on another topic)."""
        self.latest = None

    def _on_joints(self, msg):
        try:
            if self._index is None or len(msg.name) != self._count:
                self._count = len(msg.name)
                received = list(msg.name)
                self._index = [next(i for i, m in enumerate(received)
                                    if m == n or m.endswith("/" + n))
                               for n in ARM_JOINT_NAMES]
            idx = self._index
            self.latest = (np.array([msg.position[i] for i in idx]),
                           np.array([msg.velocity[i] for i in idx]))
        except (StopIteration, IndexError):
            self._index = None
            self._report("joint_states", "joint_states without the arm's joints "
                         f"{ARM_JOINT_NAMES}: {list(msg.name)}; no null-space posture term")
