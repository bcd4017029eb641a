"""One simulated Panda's ROS interface: its topics, its command input, its services.

The simulator node (:mod:`panda_sim.ros.simulator_node`) owns the world and the loop; it holds
one :class:`RobotInterface` per arm and hands each the shared
:class:`~panda_sim.ros.sim_context.SimContext`; the decision on a command is the simulated
arm's (:meth:`~panda_sim.sim.world.SimulatedArm.take_command`). With a single robot at the root namespace, names are
panda_simulator's (``/panda_simulator/...``, ``/joint_states``, frames ``panda_link0`` ...);
a robot named ``robot1`` lives under ``/robot1/`` with frames and joints prefixed ``robot1/``.
"""
import warnings

import actionlib
import numpy as np
import rospy
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64

from panda_sim.model.interface_names import RobotNames
from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.msg import (EndPointState, ErrorRecoveryAction, ErrorRecoveryResult, JointCommand,
                           JointLimits, RobotState)
from panda_sim.ros.controller_manager_services import ControllerManagerServices
from panda_sim.ros.franka_ros_interface import FrankaRosInterface
from panda_sim.ros.gripper_actions import GripperActionServers
from panda_sim.ros.state_messages import StateMessageBuilder, joint_limits_message
from panda_sim.ros.trajectory_action import TrajectoryActionServer
from panda_sim.sim.command_watchdog import LATE_ANSWER
from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.sim.joint_command import CommandRejection, parse_joint_command
from panda_sim.sim.simulator_setup import validate_joint_positions
from panda_sim.srv import (ResetArm, ResetArmResponse, SetForceTorqueCollisionBehavior,
                           SetForceTorqueCollisionBehaviorResponse)


def state_topic_publisher(topic, data_class):
    """A publisher of the 1 kHz state topics: synchronous (no rospy queue), written by the
    simulator's loop right after the step that made the state.

    rospy's queued publishers hand each message to a writer thread per subscriber and yield the
    GIL on every publish (``time.sleep(0)`` in ``QueuedConnection.write_data``); at 1 kHz those
    handoffs cost more than the message, and a thread that publishes for the loop builds a
    backlog whenever it is short of the GIL. Written directly, a state goes into each
    subscriber's TCP buffer as soon as it exists (loopback: megabytes, seconds of states), in
    order and complete, so a recorder loses nothing; a subscriber that stopped reading
    altogether for that long would stall the loop (the simulator then catches up).
    """
    with warnings.catch_warnings():  # rospy warns about queue_size=None: that is the point
        warnings.simplefilter("ignore")
        return rospy.Publisher(topic, data_class, queue_size=None, tcp_nodelay=True)


class RobotInterface:
    """Topics and services of one arm.

    :param context: the simulator's :class:`~panda_sim.ros.sim_context.SimContext` (lock,
        clock, rejections, loop statistics).
    :param name: robot name ("" for the single robot at the root namespace).
    :param sim_arm: its :class:`~panda_sim.sim.world.SimulatedArm`, at its start pose.
    :param setup: the :class:`~panda_sim.sim.simulator_setup.SimulatorSetup` (namespace, EE
        frame, fingers, gripper rate).
    """

    def __init__(self, context, name, sim_arm, setup):
        self.context = context
        self.name = name
        #: the simulated arm (plant, model, controller box, watchdog, estimator)
        self.sim = sim_arm
        self.arm = sim_arm.arm
        self.robot = sim_arm.robot
        self.prefix = f"{name}/" if name else ""
        self.model_name = name or "panda"
        self.builder = StateMessageBuilder(setup.ee_tcp, setup.finger_opening_m,
                                           prefix=self.prefix)
        self.commands_since_state = 0  # lockstep: commands received since the last state
        self.controller_quiet = False  # lockstep: a connected controller stopped answering

        names = RobotNames(name, setup.robot_namespace)
        self.ns = names.ns
        self.pub_robot = state_topic_publisher(names.robot_state, RobotState)
        self.pub_tip = state_topic_publisher(names.tip_state, EndPointState)
        self.pub_js = state_topic_publisher(names.joint_states, JointState)
        self.pub_js_twin = state_topic_publisher(names.state_joint_states, JointState)
        # robot_state_publisher's input: TF (RViz) needs no 1 kHz, /joint_states keeps it
        self.pub_tf_js = state_topic_publisher(names.tf_joint_states, JointState)
        self._tf_period_s = 1.0 / setup.tf_joint_states_rate_hz
        self._tf_due_s = 0.0
        self.pub_limits = rospy.Publisher(names.joint_limits, JointLimits, queue_size=1,
                                          latch=True)
        self.pub_limits.publish(joint_limits_message(self.prefix))
        self.pub_truth = state_topic_publisher(names.applied_wrench, WrenchStamped)
        self.truth_msg = WrenchStamped()
        self.truth_msg.header.frame_id = self.prefix + "panda_link0"
        self.sub_cmd = rospy.Subscriber(names.joint_commands, JointCommand,
                                        self._on_command, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber(names.joint_command_timeout, Float64, self._on_timeout, queue_size=1)
        rospy.Subscriber(names.set_speed_ratio, Float64, self._on_speed_ratio, queue_size=1)
        if name:  # a per-robot e-stop besides the world's /sim_estop
            rospy.Subscriber(names.robot_estop, Bool, lambda m: self.set_user_stop(
                bool(m.data), source=names.robot_estop), queue_size=1)
        rospy.Service(names.reset_arm, ResetArm, self._srv_reset)
        # franka_control's error recovery: an empty goal clears a reflex. Served at the root
        # (franka_ros) and in the robot namespace (franka_ros_interface's RobotEnable, which
        # publishes raw goals with empty ids at 100 Hz: each is a goal of its own, answered at
        # once, so none waits behind or replaces another)
        self.recovery_servers = []
        for action_ns in names.error_recovery:
            server = actionlib.ActionServer(action_ns, ErrorRecoveryAction, self._on_recovery,
                                            auto_start=False)
            server.start()
            self.recovery_servers.append(server)
        for service in names.collision_behavior:
            rospy.Service(service, SetForceTorqueCollisionBehavior, self._srv_collision_behavior)
        self.controller_manager = ControllerManagerServices(context, sim_arm, names, self.prefix)
        self.trajectory_server = TrajectoryActionServer(context, sim_arm, names, self.prefix)
        self.gripper_servers = GripperActionServers(context, sim_arm, names, self.prefix,
                                                    setup.gripper_publish_rate_hz)
        #: franka_ros's topics and franka_control's services
        self.franka = FrankaRosInterface(context, sim_arm, names, self.prefix,
                                         self.controller_manager, setup)

    # -- inputs ----------------------------------------------------------------------------
    def _on_command(self, msg):
        context, clock = self.context, self.context.clock
        stamp = msg.header.stamp
        wall_age_s = clock.wall_age_s(stamp)
        if wall_age_s is not None:
            # a client that echoes the state's stamp lets us time the state-to-command loop
            context.stats.command_latency(wall_age_s)
        names = msg.names
        if self.prefix:  # accept 'robot1/panda_joint1' and plain 'panda_joint1'
            names = [n[len(self.prefix):] if n.startswith(self.prefix) else n for n in names]
        parsed = parse_joint_command(msg.mode, names, msg.position, msg.velocity, msg.effort)
        if isinstance(parsed, CommandRejection):
            context.reject("joint_command/" + parsed.kind, f"{self.ns} JointCommand: "
                           + parsed.message + "; the arm keeps doing what it did")
            return
        with context.lock:
            if not self.controller_manager.accepts(parsed.mode):
                context.reject("joint_command/controller_stopped", f"{self.ns} JointCommand: its "
                               "controller was stopped by switch_controller; start it again")
                return
            now = clock.sim_time_s
            try:
                verdict, reflex = self.sim.take_command(
                    parsed, now, stamp.to_nsec(), clock.stamp_age_s(stamp, now, wall_age_s))
            except ValueError as e:
                context.reject("joint_command/invalid", f"{self.ns} JointCommand: {e}")
                return
            if not verdict.accept:
                context.reject("joint_command/" + verdict.kind, f"{self.ns} JointCommand: "
                               + verdict.message + "; the arm keeps doing what it did")
                if verdict.kind != LATE_ANSWER:   # a late answer still answers (lockstep)
                    return
            if reflex:
                rospy.logerr("panda_sim: %sreflex at t=%.3f s: %s; the arm is braked and held; "
                             "clear with franka_control/error_recovery", self.prefix, now, reflex)
            self.commands_since_state += 1
            self.controller_quiet = False
            context.lock.notify_all()

    def _on_timeout(self, msg):
        if not np.isfinite(msg.data):
            self.context.reject("joint_command_timeout",
                                f"timeout must be finite, got {msg.data}")
            return
        with self.context.lock:
            self.robot.set_command_timeout(msg.data)

    def _on_speed_ratio(self, msg):
        with self.context.lock:
            try:
                ratio = self.robot.set_speed_ratio(msg.data)
            except ValueError as e:
                self.context.reject("set_speed_ratio", f"{self.ns}arm/set_speed_ratio: {e}")
                return
        rospy.loginfo("panda_sim: %sposition-mode speed ratio %.3f", self.prefix, ratio)

    def set_user_stop(self, active, source):
        with self.context.lock:
            changed = self.robot.set_user_stop(active)
        if changed:
            rospy.logwarn("panda_sim: %s%s by %s", self.prefix,
                          "USER STOP: arm braked and held" if active else "user stop released",
                          source)

    def _srv_reset(self, req):
        q = list(req.joint_positions) or NEUTRAL_Q_RAD.tolist()
        err = validate_joint_positions(q)
        if err:
            self.context.reject("reset", err + "; the arm was not reset")
            return ResetArmResponse(False, err)
        with self.context.lock:
            self.sim.reset(q)
            self.publish_state(self.context.clock.stamp())
        return ResetArmResponse(True, f"reset to {np.round(q, 4).tolist()}")

    def _srv_collision_behavior(self, req):
        """franka_control's set_force_torque_collision_behavior: lower thresholds are the
        contact flags', upper the collision flags' (and the collision reflex's, where it is
        on). A request that is not 7 and 6 finite values >= 0 with lower <= upper is refused
        and changes nothing."""
        with self.context.lock:
            try:
                thresholds = ContactThresholds.from_collision_behavior(
                    req, collision_reflex=self.sim.contact_thresholds.collision_reflex)
            except ValueError as e:
                error = str(e)
            else:
                self.sim.set_contact_thresholds(thresholds)
                error = ""
        if error:
            self.context.reject("set_force_torque_collision_behavior",
                                f"{self.prefix}set_force_torque_collision_behavior: {error}; "
                                "the thresholds are unchanged")
            return SetForceTorqueCollisionBehaviorResponse(False, error)
        rospy.loginfo("panda_sim: %scontact thresholds %s Nm / %s, collision thresholds %s Nm / "
                      "%s (N, Nm)", self.prefix, thresholds.joint_contact_nm.tolist(),
                      thresholds.cartesian_contact.tolist(), thresholds.joint_collision_nm.tolist(),
                      thresholds.cartesian_collision.tolist())
        return SetForceTorqueCollisionBehaviorResponse(True, "")

    def _on_recovery(self, goal_handle):
        goal_handle.set_accepted()
        with self.context.lock:
            cleared = self.robot.clear_reflex()
            errors = sorted(self.robot.status.last_motion_errors) if cleared else []
        if cleared:
            rospy.loginfo("panda_sim: %serror recovery: cleared %s; holding the current pose",
                          self.prefix, ", ".join(errors))
        goal_handle.set_succeeded(ErrorRecoveryResult(), "cleared " + ", ".join(errors)
                                  if cleared else "no error to clear")

    # -- lockstep --------------------------------------------------------------------------
    def waits_for_command(self):
        """Lockstep: does this robot have a controller whose command we wait for?"""
        return (self.sub_cmd.get_num_connections() > 0 and not self.controller_quiet
                and self.commands_since_state == 0)

    # -- per step --------------------------------------------------------------------------
    def report(self, events):
        """Log what one step of this arm produced (:class:`~panda_sim.sim.world.StepEvents`)."""
        if events.estimator_error:
            self.context.reject("force_estimate", f"{self.prefix}estimator refused a sample: "
                                + events.estimator_error)
        if events.collision_errors:
            rospy.logerr("panda_sim: %scollision reflex at t=%.3f s (estimated wrench %s N); "
                         "the arm is braked and held; clear with franka_control/error_recovery",
                         self.prefix, self.context.clock.sim_time_s,
                         np.round(self.sim.estimate.wrench_o[:3], 1).tolist())
        if events.reflex_errors:
            q, dq = self.sim.terms.q_rad, self.sim.terms.dq_radps
            lim = self.robot.limits
            bad = [f"panda_joint{i + 1} (q {q[i]:.3f} rad, dq {dq[i]:.3f} rad/s)"
                   for i in range(7) if abs(dq[i]) > lim.dq_max_radps[i]
                   or not lim.q_min_rad[i] <= q[i] <= lim.q_max_rad[i]]
            rospy.logerr("panda_sim: %sreflex at t=%.3f s: %s at %s; the arm is braked and "
                         "held", self.prefix, self.context.clock.sim_time_s,
                         ", ".join(sorted(events.reflex_errors)), ", ".join(bad))

    def publish_state(self, stamp):
        """Publish this state now (on the loop, under the world's lock), all of one instant:
        RobotState, EndPointState, both JointStates and the ground-truth wrench, each built
        only when its topic has a subscriber; the JointState also on ``tf_joint_states``
        when that stream's period has passed (in simulated time)."""
        robot, sim = self.robot, self.sim
        now = self.context.clock.sim_time_s
        self.commands_since_state = 0
        reflex = sim.state_published(stamp.to_nsec(), now)
        if reflex:
            rospy.logerr("panda_sim: %scommunication reflex at t=%.3f s: %s; the arm is braked "
                         "and held; clear with franka_control/error_recovery", self.prefix, now,
                         reflex)
        builder, terms = self.builder, sim.terms
        if self.pub_robot.get_num_connections():
            est = sim.estimate
            self.pub_robot.publish(builder.fill_robot_state(
                stamp, now, terms, robot.status, est.tau_ext_filtered_nm, sim.contact,
                sim.T_base_ee_d))
        if self.pub_tip.get_num_connections():
            est = sim.estimate
            self.pub_tip.publish(builder.fill_tip_state(stamp, terms, est.wrench_o,
                                                        est.wrench_k))
        js_pubs = [p for p in (self.pub_js, self.pub_js_twin) if p.get_num_connections()]
        if now >= self._tf_due_s - 1e-9:
            self._tf_due_s = max(self._tf_due_s + self._tf_period_s, now + 0.5 * self._tf_period_s)
            if self.pub_tf_js.get_num_connections():
                js_pubs.append(self.pub_tf_js)
        if js_pubs:
            js = builder.fill_joint_state(stamp, terms, robot.status, self.arm.finger_q_m,
                                          self.arm.finger_dq_mps)
            for p in js_pubs:
                p.publish(js)
        if self.pub_truth.get_num_connections():
            self.truth_msg.header.stamp = stamp
            t = self.truth_msg.wrench
            applied = sim.applied_wrench_o
            t.force.x, t.force.y, t.force.z = applied[:3]
            t.torque.x, t.torque.y, t.torque.z = applied[3:]
            self.pub_truth.publish(self.truth_msg)
        self.franka.publish(stamp, now)
