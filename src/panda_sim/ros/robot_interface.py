"""One simulated Panda's ROS interface: its topics, its command input, its services.

The simulator node (:mod:`panda_sim.ros.simulator_node`) owns the world and the loop; it holds
one :class:`RobotInterface` per arm. With a single robot at the root namespace, names are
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

from panda_sim.sim.command_watchdog import ERROR_COMMUNICATION, CommandWatchdog
from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.sim.joint_command import CommandRejection, parse_joint_command
from panda_sim.msg import (EndPointState, ErrorRecoveryAction, ErrorRecoveryResult, JointCommand,
                           JointLimits, RobotState)
from panda_sim.model.panda_model import NEUTRAL_Q_RAD, PANDA_LIMITS
from panda_sim.ros.controller_manager_services import ControllerManagerServices
from panda_sim.ros.state_messages import StateMessageBuilder, joint_limits_message
from panda_sim.ros.trajectory_action import TrajectoryActionServer
from panda_sim.model import robot_modes
from panda_sim.srv import (ResetArm, ResetArmResponse, SetForceTorqueCollisionBehavior,
                           SetForceTorqueCollisionBehaviorResponse)

#: franka_control's service that sets the contact and collision thresholds, under the name
#: franka_ros_interface looks it up by (also in simulation; taken at any time), relative to the
#: robot's root namespace; franka_ros's own is :mod:`panda_sim.ros.franka_ros_interface`'s
COLLISION_BEHAVIOR_SERVICES = ("franka_ros_interface/franka_control/"
                               "set_force_torque_collision_behavior",)


def validate_joint_positions(q):
    """Return an error message for a bad joint-position vector, or None."""
    q = np.asarray(q, dtype=float).ravel()
    if q.shape != (7,):
        return f"expected 7 joint positions, got {q.shape[0]}"
    if not np.all(np.isfinite(q)):
        return f"joint positions must be finite, got {q.tolist()}"
    bad = np.nonzero((q < PANDA_LIMITS.q_min_rad) | (q > PANDA_LIMITS.q_max_rad))[0]
    if bad.size:
        return ("joint positions outside the Panda's limits at "
                + ", ".join(f"panda_joint{i + 1}={q[i]:.4f} not in "
                            f"[{PANDA_LIMITS.q_min_rad[i]}, {PANDA_LIMITS.q_max_rad[i]}]"
                            for i in bad))
    return None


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

    :param node: the owning simulator node (lock, clock, throttled reporting, lockstep
        bookkeeping).
    :param name: robot name ("" for the single robot at the root namespace).
    """

    def __init__(self, node, name, sim_arm, robot_namespace, ee_tcp, finger_opening_m,
                 initial_q, watchdog_params=None):
        self.node = node
        self.name = name
        #: the simulated arm (plant, model, controller box, estimator: :mod:`panda_sim.sim.world`)
        self.sim = sim_arm
        self.arm = sim_arm.arm
        self.robot = sim_arm.robot
        self.lumped = sim_arm.lumped
        self.prefix = f"{name}/" if name else ""
        self.model_name = name or "panda"
        sim_arm.reset(initial_q)
        self.builder = StateMessageBuilder(ee_tcp, finger_opening_m, prefix=self.prefix)
        # the command stream: which state a command answers, old stamps, the success rate
        self.watchdog = CommandWatchdog(watchdog_params)
        self.commands_since_state = 0  # lockstep: commands received since the last state
        self.controller_quiet = False  # lockstep: a connected controller stopped answering

        root = f"/{name}/" if name else "/"
        ns = root + robot_namespace.strip("/") + "/"
        self.ns = ns
        state_ns = ns + "custom_franka_state_controller/"
        self.pub_robot = state_topic_publisher(state_ns + "robot_state", RobotState)
        self.pub_tip = state_topic_publisher(state_ns + "tip_state", EndPointState)
        self.pub_js = state_topic_publisher(root + "joint_states", JointState)
        self.pub_js_twin = state_topic_publisher(state_ns + "joint_states", JointState)
        self.pub_limits = rospy.Publisher(ns + "joint_limits", JointLimits, queue_size=1,
                                          latch=True)
        self.pub_limits.publish(joint_limits_message(self.prefix))
        self.pub_truth = state_topic_publisher(ns + "applied_wrench", WrenchStamped)
        self.truth_msg = WrenchStamped()
        self.truth_msg.header.frame_id = self.prefix + "panda_link0"
        self.sub_cmd = rospy.Subscriber(ns + "motion_controller/arm/joint_commands", JointCommand,
                                        self._on_command, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber(ns + "motion_controller/arm/joint_command_timeout", Float64,
                         self._on_timeout, queue_size=1)
        rospy.Subscriber(ns + "arm/set_speed_ratio", Float64, self._on_speed_ratio, queue_size=1)
        if name:  # a per-robot e-stop besides the world's /sim_estop
            rospy.Subscriber(root + "sim_estop", Bool, lambda m: self.set_user_stop(
                bool(m.data), source=root + "sim_estop"), queue_size=1)
        rospy.Service(ns + "reset", ResetArm, self._srv_reset)
        # franka_control's error recovery: an empty goal clears a reflex. Served at the root
        # (franka_ros) and in the robot namespace (franka_ros_interface's RobotEnable, which
        # publishes raw goals with empty ids at 100 Hz: each is a goal of its own, answered at
        # once, so none waits behind or replaces another)
        self.recovery_servers = []
        for action_ns in (root + "franka_control/error_recovery",
                          ns + "franka_control/error_recovery"):
            server = actionlib.ActionServer(action_ns, ErrorRecoveryAction, self._on_recovery,
                                            auto_start=False)
            server.start()
            self.recovery_servers.append(server)
        for service in COLLISION_BEHAVIOR_SERVICES:
            rospy.Service(root + service, SetForceTorqueCollisionBehavior,
                          self._srv_collision_behavior)
        self.controller_manager = ControllerManagerServices(self, root)
        self.franka = None   # franka_ros's interface (set by the simulator node), or None
        self.trajectory_server = TrajectoryActionServer(self, root)

    # -- inputs ----------------------------------------------------------------------------
    def _on_command(self, msg):
        node = self.node
        if msg.header.stamp and not node.use_sim_time:
            # a client that echoes the state's stamp lets us time the state-to-command loop
            node.stats.command_latency((rospy.Time.now() - msg.header.stamp).to_sec())
        names = msg.names
        if self.prefix:  # accept 'robot1/panda_joint1' and plain 'panda_joint1'
            names = [n[len(self.prefix):] if n.startswith(self.prefix) else n for n in names]
        parsed = parse_joint_command(msg.mode, names, msg.position, msg.velocity, msg.effort)
        if isinstance(parsed, CommandRejection):
            node.reject("joint_command/" + parsed.kind, f"{self.ns} JointCommand: "
                        + parsed.message + "; the arm keeps doing what it did")
            return
        stamp = msg.header.stamp
        wall_age_s = None if node.use_sim_time or stamp.is_zero() else \
            (rospy.Time.now() - stamp).to_sec()
        with node.lock:
            if not self.controller_manager.accepts(parsed.mode):
                node.reject("joint_command/controller_stopped", f"{self.ns} JointCommand: its "
                            "controller was stopped by switch_controller; start it again")
                return
            now = node.sim_time_s
            state_s = None
            if self.robot.status.robot_mode not in robot_modes.STOPPED:
                p = self.robot.params
                verdict = self.watchdog.command_received(
                    stamp.to_nsec(), now,
                    now - stamp.to_sec() if node.use_sim_time else wall_age_s,
                    max(p.command_timeout_s, p.command_stale_s))
                if verdict.reflex:
                    self.robot.trigger_reflex({ERROR_COMMUNICATION})
                    rospy.logerr("panda_sim: %scommunication reflex at t=%.3f s: %s; the arm is "
                                 "braked and held; clear with franka_control/error_recovery",
                                 self.prefix, now, verdict.message)
                    return
                if not verdict.accept:
                    node.reject("joint_command/" + verdict.kind, f"{self.ns} JointCommand: "
                                + verdict.message + "; the arm keeps doing what it did")
                    return
                state_s = verdict.state_time_s
            try:
                self.robot.set_command(parsed, now, state_time_s=state_s)
            except ValueError as e:
                node.reject("joint_command/invalid", f"{self.ns} JointCommand: {e}")
                return
            self.commands_since_state += 1
            self.controller_quiet = False
            node.new_command.notify_all()

    def _on_timeout(self, msg):
        if not np.isfinite(msg.data):
            self.node.reject("joint_command_timeout", f"timeout must be finite, got {msg.data}")
            return
        with self.node.lock:
            self.robot.set_command_timeout(msg.data)

    def _on_speed_ratio(self, msg):
        with self.node.lock:
            try:
                ratio = self.robot.set_speed_ratio(msg.data)
            except ValueError as e:
                self.node.reject("set_speed_ratio", f"{self.ns}arm/set_speed_ratio: {e}")
                return
        rospy.loginfo("panda_sim: %sposition-mode speed ratio %.3f", self.prefix, ratio)

    def set_user_stop(self, active, source):
        with self.node.lock:
            changed = self.robot.set_user_stop(active)
        if changed:
            rospy.logwarn("panda_sim: %s%s by %s", self.prefix,
                          "USER STOP: arm braked and held" if active else "user stop released",
                          source)

    def hold_here(self):
        """Drop the command and hold the current pose (a stopped motion controller); call
        under the node's lock."""
        self.robot.hold_here()

    def _srv_reset(self, req):
        q = list(req.joint_positions) or NEUTRAL_Q_RAD.tolist()
        err = validate_joint_positions(q)
        if err:
            self.node.reject("reset", err + "; the arm was not reset")
            return ResetArmResponse(False, err)
        with self.node.lock:
            self.sim.reset(q)
            self.publish_state(self.node.stamp())
        return ResetArmResponse(True, f"reset to {np.round(q, 4).tolist()}")

    def _srv_collision_behavior(self, req):
        """franka_control's set_force_torque_collision_behavior: lower thresholds are the
        contact flags', upper the collision flags' (and the collision reflex's, where it is
        on). A request that is not 7 and 6 finite values >= 0 with lower <= upper is refused
        and changes nothing."""
        with self.node.lock:
            try:
                thresholds = ContactThresholds.from_collision_behavior(
                    req, collision_reflex=self.sim.contact_thresholds.collision_reflex)
            except ValueError as e:
                error = str(e)
            else:
                self.sim.set_contact_thresholds(thresholds)
                error = ""
        if error:
            self.node.reject("set_force_torque_collision_behavior",
                             f"{self.prefix}set_force_torque_collision_behavior: {error}; the "
                             "thresholds are unchanged")
            return SetForceTorqueCollisionBehaviorResponse(False, error)
        rospy.loginfo("panda_sim: %scontact thresholds %s Nm / %s, collision thresholds %s Nm / "
                      "%s (N, Nm)", self.prefix, thresholds.joint_contact_nm.tolist(),
                      thresholds.cartesian_contact.tolist(), thresholds.joint_collision_nm.tolist(),
                      thresholds.cartesian_collision.tolist())
        return SetForceTorqueCollisionBehaviorResponse(True, "")

    def _on_recovery(self, goal_handle):
        goal_handle.set_accepted()
        with self.node.lock:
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
            self.node.reject("force_estimate", f"{self.prefix}estimator refused a sample: "
                             + events.estimator_error)
        if events.collision_errors:
            rospy.logerr("panda_sim: %scollision reflex at t=%.3f s (estimated wrench %s N); "
                         "the arm is braked and held; clear with franka_control/error_recovery",
                         self.prefix, self.node.sim_time_s,
                         np.round(self.sim.estimate.wrench_o[:3], 1).tolist())
        if events.reflex_errors:
            q, dq = self.sim.terms.q_rad, self.sim.terms.dq_radps
            lim = self.robot.limits
            bad = [f"panda_joint{i + 1} (q {q[i]:.3f} rad, dq {dq[i]:.3f} rad/s)"
                   for i in range(7) if abs(dq[i]) > lim.dq_max_radps[i]
                   or not lim.q_min_rad[i] <= q[i] <= lim.q_max_rad[i]]
            rospy.logerr("panda_sim: %sreflex at t=%.3f s: %s at %s; the arm is braked and "
                         "held", self.prefix, self.node.sim_time_s,
                         ", ".join(sorted(events.reflex_errors)), ", ".join(bad))

    def publish_state(self, stamp):
        """Publish this state now (on the loop, under the node's lock): RobotState,
        EndPointState, both JointStates and the ground-truth wrench, all of one instant."""
        robot, sim = self.robot, self.sim
        now = self.node.sim_time_s
        self.commands_since_state = 0
        if robot.status.robot_mode in robot_modes.STOPPED or \
                not robot.command_is_fresh(now):
            self.watchdog.end_stream()
        self.watchdog.state_published(stamp.to_nsec(), now)
        est = sim.estimate
        rs, tip, js = self.builder.fill(stamp, now, sim.terms, robot.status,
                                        est.tau_ext_filtered_nm, est.wrench_o, est.wrench_k,
                                        sim.contact, self.arm.finger_q_m, self.arm.finger_dq_mps,
                                        sim.T_base_ee_d)
        self.pub_robot.publish(rs)
        self.pub_tip.publish(tip)
        self.pub_js.publish(js)
        self.pub_js_twin.publish(js)
        self.truth_msg.header.stamp = stamp
        t = self.truth_msg.wrench
        applied = sim.applied_wrench_o
        t.force.x, t.force.y, t.force.z = applied[:3]
        t.torque.x, t.torque.y, t.torque.z = applied[3:]
        self.pub_truth.publish(self.truth_msg)
        if self.franka is not None:
            self.franka.publish(stamp, now)
