"""A client that makes the calls franka_ros_interface's (FRI's) ArmInterface and RobotEnable
make, written from ../shared/reference/franka_interface_compat.md ("the sheet"; each call cites
its line), not from FRI's code. Vendor message types only, imported under the names FRI
imports them by."""
import threading
import time

import actionlib
import numpy as np
import rospy
from control_msgs.msg import FollowJointTrajectoryAction, FollowJointTrajectoryGoal
from controller_manager_msgs.srv import ListControllers, LoadController, SwitchController
from franka_core_msgs.msg import EndPointState, JointCommand, RobotState
from franka_msgs.msg import ErrorRecoveryActionGoal
from franka_msgs.srv import SetForceTorqueCollisionBehavior
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectoryPoint

from waiting import wait_for

#: the sheet, l. 33: SwitchController's STRICT
STRICT = 2
#: the sheet, l. 59: the trajectory is done once every joint is this close (rad)
THRESHOLD_RAD = 0.00085
#: the sheet, l. 91-93: looked up by this absolute name, also in simulation
COLLISION_BEHAVIOUR = "/franka_ros_interface/franka_control/set_force_torque_collision_behavior"


class FriLikeArm:
    """ArmInterface's calls: construction, move_to_neutral, move_to_joint_positions,
    set_joint_torques, endpoint_pose, the collision behaviour; :meth:`enable` is
    RobotEnable().enable()."""

    def __init__(self):
        # the sheet, l. 8: /SIMULATOR_ true -> the namespace /panda_simulator
        self.ns = "/panda_simulator" if rospy.get_param("/SIMULATOR_", False) else ""
        # l. 9-15: joint names, the neutral pose and the limits, dicts keyed by joint name
        self.names = rospy.get_param("/robot_config/joint_names")
        self.arm_id = rospy.get_param("/robot_config/arm_id")
        neutral = rospy.get_param("/robot_config/neutral_pose")
        self.neutral = {n: neutral[n] for n in self.names}
        limits = rospy.get_param("/robot_config/joint_config")
        self.v_max = [limits["joint_velocity_limit"][n] for n in self.names]
        # l. 18-21: the controllers' names
        self.controllers = rospy.get_param("/controllers_config")
        # l. 22: with /robot_description_semantic FRI would start MoveIt; without it, it uses
        # the trajectory action
        self.moveit = rospy.has_param("/robot_description_semantic")
        # l. 44-46: FRI's non-motion controllers in simulation
        self.non_motion = {"panda_simulator/" + n for n in (
            "custom_franka_state_controller", "panda_gripper_controller",
            "effort_joint_gravity_controller", "joint_state_controller")}
        self.speed_ratio = 0.15
        self.trajectory = None   # the action client of the last move_to_joint_positions
        self.lock = threading.Lock()
        self.state = None
        self.q = {}
        self.tip = None
        sc = self.ns + "/custom_franka_state_controller/"
        # l. 77: three state topics
        rospy.Subscriber(sc + "robot_state", RobotState, self._on_state, queue_size=1,
                         tcp_nodelay=True)
        rospy.Subscriber(sc + "joint_states", JointState, self._on_joints, queue_size=1,
                         tcp_nodelay=True)
        rospy.Subscriber(sc + "tip_state", EndPointState, self._on_tip, queue_size=1,
                         tcp_nodelay=True)
        # l. 74: one JointCommand object, reused for every command
        self.command = JointCommand()
        self.pub = rospy.Publisher(self.ns + "/motion_controller/arm/joint_commands",
                                   JointCommand, queue_size=1, tcp_nodelay=True)
        # l. 65-66: RobotEnable's raw goals
        self.recovery = rospy.Publisher(self.ns + "/franka_control/error_recovery/goal",
                                        ErrorRecoveryActionGoal, queue_size=10)
        # l. 29: the controller manager
        cm = "/controller_manager/"
        for name in ("list_controllers", "switch_controller", "load_controller"):
            rospy.wait_for_service(cm + name, timeout=30)
        self.list = rospy.ServiceProxy(cm + "list_controllers", ListControllers)
        self.switch = rospy.ServiceProxy(cm + "switch_controller", SwitchController)
        self.load = rospy.ServiceProxy(cm + "load_controller", LoadController)
        # l. 91-93: the collision behaviour service, waited for 1 s at construction; without
        # it the thresholds cannot be changed (None)
        try:
            rospy.wait_for_service(COLLISION_BEHAVIOUR, timeout=1.0)
            self.collision_behaviour = rospy.ServiceProxy(COLLISION_BEHAVIOUR,
                                                          SetForceTorqueCollisionBehavior)
        except rospy.ROSException:
            self.collision_behaviour = None
        if not wait_for(lambda: self.state is not None and self.q and self.tip is not None, 30.0):
            raise RuntimeError("no state on " + sc)
        if not wait_for(lambda: self.pub.get_num_connections() > 0, 30.0):
            raise RuntimeError("nobody subscribes the joint commands")

    # -- state -----------------------------------------------------------------------------
    def _on_state(self, msg):
        with self.lock:
            self.state = msg

    def _on_joints(self, msg):
        with self.lock:
            self.q = {n: p for n, p in zip(msg.name, msg.position) if n in self.names}

    def _on_tip(self, msg):
        with self.lock:
            self.tip = msg

    def robot_state(self):
        with self.lock:
            return self.state

    def joint_angles(self):
        with self.lock:
            return dict(self.q)

    def ordered_angles(self):
        q = self.joint_angles()
        return np.array([q[n] for n in self.names])

    def endpoint_pose(self):
        """The tip's O_T_EE (4x4, column-major in the message)."""
        with self.lock:
            return np.asarray(self.tip.O_T_EE).reshape(4, 4, order="F")

    # -- controllers -----------------------------------------------------------------------
    def running_motion_controllers(self):
        """l. 45-46: any running name outside the non-motion set."""
        return [c.name for c in self.list().controller
                if c.state == "running" and c.name not in self.non_motion]

    def set_motion_controller(self, name):
        """l. 46-48: stop the running motion controller (STRICT, one name per call, 0.5 s
        sleep), check none is running, load if needed, start ``name``. Returns the one that
        was running."""
        running = self.running_motion_controllers()
        for c in running:
            if not self.switch(start_controllers=[], stop_controllers=[c], strictness=STRICT,
                               start_asap=False, timeout=0.0).ok:
                raise RuntimeError("could not stop " + c)
            time.sleep(0.5)
        if self.running_motion_controllers():
            raise RuntimeError("a motion controller still runs after stopping them")
        loaded = {c.name for c in self.list().controller}
        if name not in loaded and not self.load(name).ok:
            raise RuntimeError("could not load " + name)
        if not self.switch(start_controllers=[name], stop_controllers=[], strictness=STRICT,
                           start_asap=False, timeout=0.0).ok:
            raise RuntimeError("could not start " + name)
        return running[0] if running else ""

    # -- motion ----------------------------------------------------------------------------
    def move_to_neutral(self, timeout_s=15.0):
        """move_to_neutral: speed 0.15, to /robot_config/neutral_pose (l. 10)."""
        self.speed_ratio = 0.15
        return self.move_to_joint_positions(self.neutral, timeout_s)

    def move_to_joint_positions(self, positions, timeout_s=10.0):
        """l. 46-48 and 56-59: position controller, two-point goal, poll at 100 Hz, 0.5 s
        sleep. Returns the action's result (None if none came yet: :attr:`trajectory` is its
        action client) and why the poll ended."""
        self.set_motion_controller(self.controllers["position_controller"])
        client = self.trajectory = actionlib.SimpleActionClient(
            "/position_joint_trajectory_controller/follow_joint_trajectory",
            FollowJointTrajectoryAction)
        if not client.wait_for_server(rospy.Duration(3.0)):   # l. 56: 3 s, else FRI exits
            raise RuntimeError("no trajectory action server within 3 s")
        q = self.joint_angles()
        duration_s = max(max(abs(positions[n] - q[n]) / v, 0.5)
                         for n, v in zip(self.names, self.v_max)) / self.speed_ratio   # l. 58
        goal = FollowJointTrajectoryGoal()
        goal.trajectory.joint_names = list(self.names)
        goal.trajectory.points = [   # l. 57-58: now at 1e-4 s, the target at T, velocities 1e-4
            JointTrajectoryPoint(positions=[q[n] for n in self.names], velocities=[1e-4] * 7,
                                 time_from_start=rospy.Duration(1e-4)),
            JointTrajectoryPoint(positions=[positions[n] for n in self.names],
                                 velocities=[1e-4] * 7, time_from_start=rospy.Duration(duration_s))]
        goal.goal_time_tolerance = rospy.Duration(0.1)         # l. 59
        goal.trajectory.header.stamp = rospy.Time.now()        # l. 59
        client.send_goal(goal)

        def done():   # l. 59-60: a result, every joint within the threshold, a collision
            qq = self.joint_angles()
            st = self.robot_state()
            if client.get_result() is not None:
                return "result"
            if all(abs(positions[n] - qq[n]) < THRESHOLD_RAD for n in self.names):
                return "within the threshold"
            if any(st.cartesian_collision) or any(st.joint_collision):
                return "collision"
            return ""

        deadline = time.monotonic() + timeout_s
        rate = rospy.Rate(100)
        why = done()
        while not why and not rospy.is_shutdown():
            if time.monotonic() > deadline:
                why = "timeout"
                break
            rate.sleep()
            why = done()
        time.sleep(0.5)
        return client.get_result(), why

    def set_joint_torques(self, torques):
        """l. 71, 74: the reused message, TORQUE_MODE, stamped with rospy.Time.now()."""
        self.command.names = list(self.names)
        self.command.effort = [torques[n] for n in self.names]
        self.command.mode = JointCommand.TORQUE_MODE
        self.command.header.stamp = rospy.Time.now()
        self.pub.publish(self.command)

    def set_collision_behaviour(self, torque_lower, torque_upper, force_lower, force_upper):
        """l. 94: the lower (contact) and upper (collision) thresholds of the 7 joint torques
        and the 6 Cartesian components. Returns the response (``success``, ``error``)."""
        return self.collision_behaviour(lower_torque_thresholds_nominal=list(torque_lower),
                                        upper_torque_thresholds_nominal=list(torque_upper),
                                        lower_force_thresholds_nominal=list(force_lower),
                                        upper_force_thresholds_nominal=list(force_upper))

    # -- RobotEnable -----------------------------------------------------------------------
    def enable(self, max_s=5.0):
        """l. 65-67: raw goals with empty ids at 100 Hz until robot_mode leaves REFLEX, 5 s at
        most (FRI then raises OSError). Returns how many were sent."""
        sent = 0
        deadline = time.monotonic() + max_s
        while self.robot_state().robot_mode == RobotState.ROBOT_MODE_REFLEX:
            if time.monotonic() > deadline:
                raise OSError("the robot stayed in REFLEX")
            self.recovery.publish(ErrorRecoveryActionGoal())
            sent += 1
            time.sleep(0.01)
        return sent
