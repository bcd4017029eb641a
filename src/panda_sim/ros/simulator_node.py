"""The simulator node: a PyBullet Panda on panda_simulator's topics.

Topics (relative to the node's namespace; ``<ns>`` is ``~robot_namespace``, default
``panda_simulator``):

* publishes ``<ns>/custom_franka_state_controller/robot_state`` (RobotState),
  ``<ns>/custom_franka_state_controller/tip_state`` (EndPointState), ``joint_states`` and
  ``<ns>/custom_franka_state_controller/joint_states`` (JointState), latched
  ``<ns>/joint_limits`` (JointLimits), and ``/clock`` when ``/use_sim_time`` is true;
* subscribes ``<ns>/motion_controller/arm/joint_commands`` (JointCommand) and
  ``<ns>/motion_controller/arm/joint_command_timeout`` (std_msgs/Float64);
* services ``<ns>/pause``, ``<ns>/resume`` (std_srvs/Trigger), ``<ns>/step``
  (StepSimulation, while paused) and ``<ns>/reset`` (ResetArm).

Pacing: in real time the loop follows wall time with :class:`RealtimePacer` and catches up
after stalls. In lockstep (``~lockstep``) it publishes a state, waits for a command received
after it (at most ``~lockstep_timeout_s`` of wall time, and not at all while no controller is
connected), then steps; so closed-loop runs are deterministic and as fast as the machine.
"""
import threading
import time

import numpy as np
import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import WrenchStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import Trigger, TriggerResponse

from panda_sim.body_wrench import BodyNames, WrenchSchedule
from panda_sim.joint_command import CommandRejection, parse_joint_command
from panda_sim.loop_stats import LoopStats
from panda_sim.msg import EndPointState, JointCommand, JointLimits, RobotState
from panda_sim.panda_model import NEUTRAL_Q_RAD, PANDA_LIMITS
from panda_sim.pybullet_arm import PyBulletWorld
from panda_sim.realtime_pacer import RealtimePacer
from panda_sim.ros.params import get_private
from panda_sim.ros.state_messages import StateMessageBuilder, joint_limits_message
from panda_sim.sim_config import SIM_DEFAULTS as DEFAULTS
from panda_sim.simulated_robot import RobotParams, SimulatedRobot
from panda_sim.srv import (ApplyBodyWrench, ApplyBodyWrenchResponse, BodyRequest,
                           BodyRequestResponse, ResetArm, ResetArmResponse, StepSimulation,
                           StepSimulationResponse)
from panda_sim.throttle import ThrottledReporter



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


class SimulatorNode:
    """Wires one simulated Panda to ROS."""

    def __init__(self):
        p = {k: get_private(k, v) for k, v in DEFAULTS.items()}
        if p["ee_frame"] not in ("hand", "tcp"):
            raise ValueError(f"~ee_frame must be 'hand' or 'tcp', got {p['ee_frame']!r}")
        err = validate_joint_positions(p["initial_joint_positions"])
        if err:
            raise ValueError("~initial_joint_positions: " + err)
        self.p = p
        self.dt_s = 1.0 / p["physics_rate_hz"]
        self.publish_every = max(1, int(round(p["physics_rate_hz"] / p["publish_rate_hz"])))
        self.use_sim_time = bool(rospy.get_param("/use_sim_time", False))
        self.world = PyBulletWorld(time_step_s=self.dt_s, gui=p["gui"])
        ee_tcp = p["ee_frame"] == "tcp"
        self.arm = self.world.add_arm(finger_opening_m=p["finger_opening_m"], ee_tcp=ee_tcp)
        params = RobotParams(command_timeout_s=p["command_timeout_s"],
                             hold_stiffness_nmprad=np.asarray(p["hold_stiffness_nmprad"], float),
                             hold_damping_nmsprad=np.asarray(p["hold_damping_nmsprad"], float),
                             lift_limits_unphysical=p["lift_limits_unphysical"])
        if params.lift_limits_unphysical:
            rospy.logwarn("~lift_limits_unphysical is true: torque limits, torque-rate limit and "
                          "reflexes are OFF. This is not a Panda any more.")
        self.robot = SimulatedRobot(self.arm, self.dt_s, params)
        self.robot.reset(p["initial_joint_positions"])
        self.builder = StateMessageBuilder(ee_tcp, p["finger_opening_m"])
        lumped = self.arm.lumped_bodies()
        self.wrenches = WrenchSchedule(BodyNames(lumped, model_name="panda"))
        self._body_links = {b: [self.arm.link_ids[n] for n, bb in lumped.items() if bb == b]
                            for b in set(lumped.values())}
        self.applied_wrench_o = np.zeros(6)  # ground truth, about the EE point, base frame
        self.step_count = 0
        self.lock = threading.RLock()
        self.new_command = threading.Condition(self.lock)
        self.commands_since_state = 0  # commands received since the last state was published
        self.controller_quiet = False  # lockstep: a connected controller stopped answering
        self.paused = p["start_paused"]
        self.reporter = ThrottledReporter(period_s=2.0)
        self.stats = LoopStats(late_threshold_s=1e-3)
        self.stats.start(time.monotonic(), 0.0)
        self._next_diagnostics_s = time.monotonic() + p["diagnostics_period_s"]
        self._pacer_dropped_steps = 0

        ns = p["robot_namespace"].rstrip("/") + "/"
        state_ns = ns + "custom_franka_state_controller/"
        self.pub_robot = rospy.Publisher(state_ns + "robot_state", RobotState, queue_size=1,
                                         tcp_nodelay=True)
        self.pub_tip = rospy.Publisher(state_ns + "tip_state", EndPointState, queue_size=1,
                                       tcp_nodelay=True)
        self.pub_js = rospy.Publisher("joint_states", JointState, queue_size=1, tcp_nodelay=True)
        self.pub_js_twin = rospy.Publisher(state_ns + "joint_states", JointState, queue_size=1,
                                           tcp_nodelay=True)
        self.pub_limits = rospy.Publisher(ns + "joint_limits", JointLimits, queue_size=1,
                                          latch=True)
        self.pub_limits.publish(joint_limits_message())
        self.pub_clock = rospy.Publisher("/clock", Clock, queue_size=1, tcp_nodelay=True) \
            if self.use_sim_time else None
        self.clock_msg = Clock()
        self.pub_diag = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=2)
        self.sub_cmd = rospy.Subscriber(ns + "motion_controller/arm/joint_commands", JointCommand,
                                        self._on_command, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber(ns + "motion_controller/arm/joint_command_timeout", Float64,
                         self._on_timeout, queue_size=1)
        rospy.Service(ns + "pause", Trigger, self._srv_pause)
        rospy.Service(ns + "resume", Trigger, self._srv_resume)
        rospy.Service(ns + "step", StepSimulation, self._srv_step)
        rospy.Service(ns + "reset", ResetArm, self._srv_reset)
        self.pub_truth = rospy.Publisher(ns + "applied_wrench", WrenchStamped, queue_size=1)
        self.truth_msg = WrenchStamped()
        self.truth_msg.header.frame_id = "panda_link0"
        rospy.Service("/gazebo/apply_body_wrench", ApplyBodyWrench, self._srv_apply_wrench)
        rospy.Service("/gazebo/clear_body_wrenches", BodyRequest, self._srv_clear_wrenches)
        rospy.loginfo("panda_sim: %s, %s Hz physics, %s Hz state, EE frame %s%s",
                      "lockstep" if p["lockstep"] else f"real time x{p['real_time_factor']}",
                      p["physics_rate_hz"], p["physics_rate_hz"] / self.publish_every,
                      p["ee_frame"], ", paused" if self.paused else "")

    # -- time ------------------------------------------------------------------------------
    @property
    def sim_time_s(self):
        return self.step_count * self.dt_s

    def _stamp(self):
        if self.use_sim_time:
            return rospy.Time.from_sec(self.sim_time_s)
        return rospy.Time.now()

    # -- callbacks -------------------------------------------------------------------------
    def _reject(self, kind, message):
        suppressed = self.reporter.report(kind, time.monotonic())
        if suppressed is not None:
            more = f" ({suppressed} more of this kind since the last report)" if suppressed else ""
            rospy.logerr("panda_sim: rejected %s: %s%s", kind, message, more)

    def _on_command(self, msg):
        if msg.header.stamp and not self.use_sim_time:
            # a client that echoes the state's stamp lets us time the state-to-command loop
            self.stats.command_latency((rospy.Time.now() - msg.header.stamp).to_sec())
        parsed = parse_joint_command(msg.mode, msg.names, msg.position, msg.velocity, msg.effort)
        if isinstance(parsed, CommandRejection):
            self._reject("joint_command/" + parsed.kind, "JointCommand: " + parsed.message
                         + "; the arm keeps doing what it did")
            return
        with self.lock:
            self.robot.set_command(parsed, self.sim_time_s)
            self.commands_since_state += 1
            self.controller_quiet = False
            self.new_command.notify_all()

    def _on_timeout(self, msg):
        if not np.isfinite(msg.data):
            self._reject("joint_command_timeout", f"timeout must be finite, got {msg.data}")
            return
        with self.lock:
            self.robot.set_command_timeout(msg.data)

    def _srv_pause(self, _req):
        with self.lock:
            self.paused = True
            self.new_command.notify_all()
        return TriggerResponse(success=True, message=f"paused at t={self.sim_time_s:.3f} s")

    def _srv_resume(self, _req):
        with self.lock:
            self.paused = False
            self.pacer_restart = True
        return TriggerResponse(success=True, message=f"resumed at t={self.sim_time_s:.3f} s")

    def _srv_step(self, req):
        with self.lock:
            if not self.paused:
                return StepSimulationResponse(False, "pause the simulation before stepping",
                                              self.sim_time_s)
            for _ in range(req.steps):
                self._step_once(publish=(self.step_count + 1) % self.publish_every == 0)
            self._publish_state()
            return StepSimulationResponse(True, f"stepped {req.steps}", self.sim_time_s)

    def _srv_reset(self, req):
        q = list(req.joint_positions) or NEUTRAL_Q_RAD.tolist()
        err = validate_joint_positions(q)
        if err:
            self._reject("reset", err + "; the arm was not reset")
            return ResetArmResponse(False, err)
        with self.lock:
            self.robot.reset(q)
            self._publish_state()
        return ResetArmResponse(True, f"reset to {np.round(q, 4).tolist()}")

    def _ros_time_to_sim_s(self, stamp):
        """A request's ROS time as simulated seconds (0 stays 0: now)."""
        if stamp.is_zero():
            return 0.0
        if self.use_sim_time:
            return stamp.to_sec()
        return self.sim_time_s + (stamp - rospy.Time.now()).to_sec()

    def _srv_apply_wrench(self, req):
        w = req.wrench
        with self.lock:
            res = self.wrenches.apply(
                req.body_name, req.reference_frame,
                (req.reference_point.x, req.reference_point.y, req.reference_point.z),
                (w.force.x, w.force.y, w.force.z), (w.torque.x, w.torque.y, w.torque.z),
                self._ros_time_to_sim_s(req.start_time), req.duration.to_sec(), self.sim_time_s,
                self._body_rotation)
        if not res.success:
            self._reject("apply_body_wrench", res.status_message)
        return ApplyBodyWrenchResponse(res.success, res.status_message)

    def _srv_clear_wrenches(self, req):
        with self.lock:
            n = self.wrenches.clear(req.body_name)
        if n is None:
            self._reject("clear_body_wrenches", f"body [{req.body_name}] does not exist")
        return BodyRequestResponse()

    def _body_rotation(self, body):
        return self.arm.link_pose(body)[:3, :3]

    def _apply_wrenches(self):
        active = self.wrenches.active(self.sim_time_s, self.dt_s)
        truth = np.zeros(6)
        if active:
            p_ee = self.arm.T_base_ee()[:3, 3] + self.arm.base_position_m
            for body, (force, torque) in active.items():
                com = self.arm.apply_body_wrench(self.arm.link_ids[body], self._body_links[body],
                                                 force, torque)
                truth[:3] += force
                truth[3:] += torque + np.cross(com - p_ee, force)
        self.applied_wrench_o = truth

    # -- stepping --------------------------------------------------------------------------
    def _step_once(self, publish):
        self.robot.compute_torques(self.sim_time_s)
        self._apply_wrenches()
        self.world.step()
        self.step_count += 1
        errors = self.robot.check_limits()
        if errors:
            rospy.logerr("panda_sim: reflex at t=%.3f s: %s; the arm is braked and held",
                         self.sim_time_s, ", ".join(sorted(errors)))
        if self.pub_clock is not None:
            self.clock_msg.clock = rospy.Time.from_sec(self.sim_time_s)
            self.pub_clock.publish(self.clock_msg)
        if publish:
            self._publish_state()
        now = time.monotonic()
        if now >= self._next_diagnostics_s:
            self._next_diagnostics_s = now + self.p["diagnostics_period_s"]
            self._publish_diagnostics(now)

    def _publish_diagnostics(self, wall_s):
        figures = self.stats.take(wall_s, self.sim_time_s)
        figures["sim_time_s"] = self.sim_time_s
        figures["dropped_steps_total"] = self._pacer_dropped_steps
        figures["robot_mode"] = self.robot.status.robot_mode
        figures["lockstep_controller_quiet"] = self.controller_quiet
        for kind, n in self.reporter.counts.items():
            figures["rejected/" + kind] = n
        level = DiagnosticStatus.OK
        message = "running"
        if figures["late_commands"]:
            level, message = DiagnosticStatus.WARN, f"{figures['late_commands']} late commands (> 1 ms)"
        if self.robot.status.robot_mode == 4:
            level, message = DiagnosticStatus.ERROR, "reflex: " + ", ".join(sorted(self.robot.status.errors))
        status = DiagnosticStatus(level=level, name="panda_sim: simulator", message=message,
                                  hardware_id=self.p["robot_namespace"],
                                  values=[KeyValue(k, f"{v:.6g}" if isinstance(v, float) else str(v))
                                          for k, v in figures.items()])
        arr = DiagnosticArray(status=[status])
        arr.header.stamp = self._stamp()
        self.pub_diag.publish(arr)

    def _publish_state(self):
        q, dq = self.arm.joint_state()
        J = self.arm.ee_jacobian(q)
        M = self.arm.mass_matrix(q)
        c = self.arm.inverse_dynamics(q, dq, np.zeros(7)) - self.robot.status.gravity_nm
        rs, tip, js = self.builder.fill(self._stamp(), self.sim_time_s, q, dq, self.robot.status,
                                        self.arm.T_base_ee(), J, M, c)
        self.commands_since_state = 0
        self.stats.state_published()
        self.pub_robot.publish(rs)
        self.pub_tip.publish(tip)
        self.pub_js.publish(js)
        self.pub_js_twin.publish(js)
        self.truth_msg.header.stamp = rs.header.stamp
        t = self.truth_msg.wrench
        t.force.x, t.force.y, t.force.z = self.applied_wrench_o[:3]
        t.torque.x, t.torque.y, t.torque.z = self.applied_wrench_o[3:]
        self.pub_truth.publish(self.truth_msg)

    def spin(self):
        if self.pub_clock is not None:
            self.clock_msg.clock = rospy.Time.from_sec(0.0)
            self.pub_clock.publish(self.clock_msg)
        with self.lock:
            self._publish_state()
        if self.p["lockstep"]:
            self._spin_lockstep()
        else:
            self._spin_realtime()
        self.world.close()

    def _spin_lockstep(self):
        timeout_s = self.p["lockstep_timeout_s"]
        while not rospy.is_shutdown():
            with self.lock:
                if self.paused:
                    self.new_command.wait(0.01)
                    continue
                if self.sub_cmd.get_num_connections() > 0 and not self.controller_quiet:
                    deadline = time.monotonic() + timeout_s
                    while (self.commands_since_state == 0 and not self.paused
                           and not rospy.is_shutdown()):
                        remaining = deadline - time.monotonic()
                        if remaining <= 0:
                            self.controller_quiet = True
                            rospy.loginfo("panda_sim: no command within %.3f s of a state; "
                                          "stepping without waiting until commands resume",
                                          timeout_s)
                            break
                        self.new_command.wait(remaining)
                if self.paused:
                    continue
                for i in range(self.publish_every):
                    self._step_once(publish=i == self.publish_every - 1)

    def _spin_realtime(self):
        pacer = RealtimePacer(self.dt_s, self.p["real_time_factor"], self.p["max_catch_up_s"])
        pacer.start(time.monotonic())
        self.pacer_restart = False
        self.pacer = pacer
        while not rospy.is_shutdown():
            with self.lock:
                if self.paused:
                    due = 0
                else:
                    if self.pacer_restart:
                        pacer.start(time.monotonic())
                        self.pacer_restart = False
                    due = pacer.due_steps(time.monotonic())
                    self._pacer_dropped_steps = pacer.dropped_steps
                if due:
                    before = self.step_count
                    for i in range(due):
                        self._step_once(publish=False)
                    pacer.stepped(due)
                    if self.step_count // self.publish_every > before // self.publish_every:
                        self._publish_state()
            if not due:
                wait = pacer.wall_time_of_next_step() - time.monotonic() if not self.paused else 0.01
                if wait > 0:
                    time.sleep(min(wait, 0.01))


def main():
    rospy.init_node("panda_simulator")
    try:
        node = SimulatorNode()
    except ValueError as e:
        rospy.logfatal("panda_sim: %s", e)
        raise SystemExit(2)
    node.spin()
