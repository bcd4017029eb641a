"""The simulator node: PyBullet Pandas on panda_simulator's topics.

Per robot (see :mod:`panda_sim.ros.robot_interface`; ``<ns>`` is ``~robot_namespace``,
default ``panda_simulator``, under ``/<robot>/`` when ``~robots`` names several):

* publishes ``<ns>/custom_franka_state_controller/robot_state`` (RobotState),
  ``<ns>/custom_franka_state_controller/tip_state`` (EndPointState), ``joint_states`` and
  ``<ns>/custom_franka_state_controller/joint_states`` (JointState), latched
  ``<ns>/joint_limits`` (JointLimits), ``<ns>/applied_wrench`` (the ground-truth external
  wrench, for experiments; nothing in the simulator's estimate reads it);
* subscribes ``<ns>/motion_controller/arm/joint_commands`` (JointCommand) and
  ``<ns>/motion_controller/arm/joint_command_timeout`` (std_msgs/Float64);
* service ``<ns>/reset`` (ResetArm);
* service ``/franka_ros_interface/franka_control/set_force_torque_collision_behavior``
  (SetForceTorqueCollisionBehavior: the contact and collision thresholds; under ``/<robot>/``
  with several robots);
* franka_ros 0.7.1's own topics and ``/franka_control/`` services
  (:mod:`panda_sim.ros.franka_ros_interface`);
* the hand: franka_gripper's actions and ``franka_gripper/joint_states``
  (:mod:`panda_sim.ros.gripper_actions`).

For the world: ``/clock`` when ``/use_sim_time`` is true, ``/diagnostics``, the services
``~pause``, ``~resume`` (std_srvs/Trigger), ``~step`` (StepSimulation, while paused) and
Gazebo's ``/gazebo/apply_body_wrench`` and ``/gazebo/clear_body_wrenches``.

Pacing: in real time the loop follows wall time with :class:`RealtimePacer` and catches up
after stalls, one step at a time (commands are taken between any two steps) and publishing
every state of the catch-up in order as soon as it is computed, stamped with the time its
instant was due (not the time it was computed), so subscribers see true stamps and recorders
lose nothing. In lockstep (``~lockstep``) it publishes a state, waits until every robot that has
a controller connected answered with a command (at most ``~lockstep_timeout_s`` of wall time;
a controller that misses it is not waited for again until it sends), then steps; so closed-loop
runs are deterministic and as fast as the machine.
"""
import sys
import threading
import time

import numpy as np
import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import TransformStamped
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool
from std_srvs.srv import Trigger, TriggerResponse
from tf2_ros import StaticTransformBroadcaster
from visualization_msgs.msg import Marker, MarkerArray

from panda_sim.sim.body_wrench import BodyNames, WrenchSchedule
from panda_sim.sim.command_watchdog import WatchdogParams
from panda_sim.sim.contact_monitor import ContactThresholds
from panda_sim.model.dynamics import PandaDynamics
from panda_sim.sim.external_force_estimator import EstimatorParams
from panda_sim.sim.momentum_observer import MomentumObserverParams
from panda_sim.sim.loop_stats import LoopStats
from panda_sim.sim.joint_sensors import JointSensors
from panda_sim.sim.obstacles import obstacles_from_param
from panda_sim.sim.plants import plant_by_name
from panda_sim.sim.realtime_pacer import RealtimePacer
from panda_sim.ros.franka_ros_interface import FrankaRosInterface
from panda_sim.ros.gripper_actions import GripperActionServers
from panda_sim.ros.params import read_private
from panda_sim.ros.robot_interface import RobotInterface, validate_joint_positions
from panda_sim.sim.world import SimWorld
from panda_sim.sim.parameters import SIMULATOR_PARAMETERS
from panda_sim.model import robot_modes
from panda_sim.sim.simulated_robot import RobotParams
from panda_sim.srv import (ApplyBodyWrench, ApplyBodyWrenchResponse, BodyRequest,
                           BodyRequestResponse, StepSimulation, StepSimulationResponse)
from panda_sim.model.throttle import ThrottledReporter


#: The command success rate is taken over this much simulated time of states (s): longer than
#: the command timeout, so that any gap short of it lies within the window.
COMMAND_RATE_WINDOW_S = 0.5
#: ``/panda_sim/obstacles`` is published again at this rate while a dynamic box (an object) is
#: in the world, with the objects' current poses (Hz)
OBJECT_MARKER_RATE_HZ = 10.0


def robots_from_param(value):
    """``~robots``: [] (one robot, root namespace) or a list of {name, base_position}."""
    if not value:
        return [("", (0.0, 0.0, 0.0))]
    out = []
    for i, r in enumerate(value):
        if not isinstance(r, dict) or not isinstance(r.get("name"), str) or not r["name"].strip("/"):
            raise ValueError(f"~robots[{i}] must be a dict with a non-empty 'name', got {r!r}")
        base = r.get("base_position", [0.0, 0.0, 0.0])
        if len(base) != 3 or not np.all(np.isfinite(np.asarray(base, float))):
            raise ValueError(f"~robots[{i}].base_position must be 3 finite numbers, got {base!r}")
        out.append((r["name"].strip("/"), tuple(float(v) for v in base)))
    names = [n for n, _ in out]
    if len(set(names)) != len(names):
        raise ValueError(f"~robots names repeat: {names}")
    return out


class SimulatorNode:
    """The world, its loop and one :class:`RobotInterface` per arm."""

    def __init__(self):
        p = read_private(SIMULATOR_PARAMETERS)
        err = validate_joint_positions(p["initial_joint_positions"])
        if err:
            raise ValueError("~initial_joint_positions: " + err)
        plant = plant_by_name(p["plant"], seed=int(p["plant_seed"]),
                              payload_kg=float(p["plant_payload_kg"]))
        robots = robots_from_param(p["robots"])
        obstacles = obstacles_from_param(p["obstacles"])
        self.p = p
        self.dt_s = 1.0 / p["physics_rate_hz"]
        self.publish_every = max(1, int(round(p["physics_rate_hz"] / p["publish_rate_hz"])))
        self.use_sim_time = bool(rospy.get_param("/use_sim_time", False))
        self.lock = threading.RLock()
        self.new_command = threading.Condition(self.lock)
        self.paused = p["start_paused"]
        self.pacer_restart = False
        self.reporter = ThrottledReporter(period_s=2.0)
        self.stats = LoopStats(late_threshold_s=1e-3)
        self.stats.start(time.monotonic(), 0.0)
        self._next_diagnostics_s = time.monotonic() + p["diagnostics_period_s"]
        self._dropped_steps = 0
        self._pacer = None                 # real time: the pacer, whose clock stamps states
        self._ros_minus_monotonic_s = 0.0  # ROS time minus the monotonic clock

        state_period_s = self.publish_every * self.dt_s
        fci_timing = bool(p["fci_timing"])
        watchdog = WatchdogParams(
            fci_timing=fci_timing, success_rate_min=p["command_success_rate_min"],
            window_states=max(10, int(round(COMMAND_RATE_WINDOW_S / state_period_s))))
        params = dict(command_timeout_s=p["command_timeout_s"], fci_timing=fci_timing,
                      command_hold_periods=float(p["command_hold_periods"]),
                      # one state period (a command answers one state) plus the rest of the
                      # allowance in physics steps: the danger is replaying a torque for tens
                      # of ms, whatever the state rate (5 ms at 1 kHz, 14 ms at 100 Hz)
                      command_stale_s=0.0 if p["command_stale_cycles"] == 0 else
                      state_period_s + max(float(p["command_stale_cycles"]) - 1.0, 0.0) * self.dt_s,
                      hold_stiffness_nmprad=np.asarray(p["hold_stiffness_nmprad"], float),
                      hold_damping_nmsprad=np.asarray(p["hold_damping_nmsprad"], float),
                      hold_integral_gain_nmpradps=np.asarray(p["hold_integral_gain_nmpradps"],
                                                             float),
                      hold_integral_limit_nm=np.asarray(p["hold_integral_limit_nm"], float),
                      hold_integral_speed_radps=float(p["hold_integral_speed_radps"]),
                      hold_integral_decay_s=float(p["hold_integral_decay_s"]),
                      lift_limits_unphysical=p["lift_limits_unphysical"],
                      impedance_stiffness_nmprad=np.asarray(p["impedance_stiffness_nmprad"], float),
                      impedance_damping_nmsprad=np.asarray(p["impedance_damping_nmsprad"], float),
                      impedance_effort_feedforward=p["impedance_effort_feedforward"],
                      speed_ratio=p["speed_ratio"],
                      friction=bool(p["friction"]) or plant.identified_friction,
                      # the plant's sensors unless a noise is asked for explicitly
                      torque_sensor_noise_std_nm=p["torque_sensor_noise_std_nm"]
                      or plant.sensors.torque_noise_std_nm,
                      torque_sensor_bias_nm=plant.sensors.torque_bias_nm)
        if params["lift_limits_unphysical"]:
            rospy.logwarn("~lift_limits_unphysical is true: torque limits, torque-rate limit and "
                          "reflexes are OFF. This is not a Panda any more.")
        self.world = SimWorld(self.dt_s, gui=p["gui"])
        self.obstacle_bodies = []
        for box in obstacles:
            self.obstacle_bodies.append(self.world.physics.add_box(
                box.position_m, box.size_m, box.orientation_xyzw, box.mass_kg, box.friction))
            rospy.loginfo("panda_sim: obstacle %s: box %s m at %s m%s", box.name,
                          list(box.size_m), list(box.position_m),
                          f", {box.mass_kg} kg, friction {box.friction}" if box.dynamic else "")
        self.obstacles = obstacles
        ee_tcp = p["ee_frame"] == "tcp"
        estimator_params = EstimatorParams(
            observer=MomentumObserverParams(gain_per_s=p["observer_gain_per_s"],
                                            filter_time_constant_s=p["observer_filter_s"]),
            time_step_s=self.dt_s, ee_tcp=ee_tcp, finger_opening_m=p["finger_opening_m"],
            force_sign=p["force_sign"], mass_error_fraction=p["estimator_mass_error_fraction"],
            mass_error_pattern=p["estimator_mass_error_pattern"],
            inertials=plant.model_inertials)
        contact = ContactThresholds(
            joint_contact_nm=np.full(7, p["joint_contact_threshold_nm"]),
            joint_collision_nm=np.full(7, p["joint_collision_threshold_nm"]),
            cartesian_contact=np.r_[np.full(3, p["cartesian_contact_threshold_n"]),
                                    np.full(3, p["cartesian_contact_threshold_nm"])],
            cartesian_collision=np.r_[np.full(3, p["cartesian_collision_threshold_n"]),
                                      np.full(3, p["cartesian_collision_threshold_nm"])],
            collision_reflex=p["collision_reflex"]).validated()
        self.robots = []
        lumped = {}   # "model::link" -> "model::body"
        bodies = {}   # "model::body" -> (robot, body link)
        for name, base in robots:
            # the robot's model: the plant's nominal inertials (not its damping or friction)
            model = PandaDynamics(plant.model_inertials, ee_tcp=ee_tcp,
                                  finger_opening_m=p["finger_opening_m"])
            robot_params = RobotParams(**params, torque_sensor_noise_seed=(
                p["torque_sensor_noise_seed"] + len(self.robots)))
            s = plant.sensors
            sensors = JointSensors(s.encoder_resolution_rad, s.velocity_noise_std_radps,
                                   seed=plant.seed + len(self.robots))
            sim_arm = self.world.add_arm(robot_params, estimator_params, contact, model=model,
                                         sensors=sensors,
                                         base_position_m=base, ee_tcp=ee_tcp, plant=plant,
                                         finger_opening_m=p["finger_opening_m"])
            r = RobotInterface(self, name, sim_arm, p["robot_namespace"], ee_tcp,
                               p["finger_opening_m"], p["initial_joint_positions"],
                               watchdog_params=watchdog)
            r.franka = FrankaRosInterface(r, p["franka_state_publish_rate_hz"], p["force_sign"],
                                          p["franka_controller"])
            self.robots.append(r)
            for link, body in r.lumped.items():
                lumped[f"{r.model_name}::{link}"] = f"{r.model_name}::{body}"
                bodies[f"{r.model_name}::{body}"] = (r, body)
        self._lumped = lumped
        self._bodies = bodies
        self.grippers = [GripperActionServers(r, p["gripper_publish_rate_hz"])
                         for r in self.robots]
        self.wrenches = WrenchSchedule(BodyNames(lumped, model_name=None))
        if len(self.robots) > 1 or robots[0][0]:
            self._broadcast_bases()
        if obstacles:
            self._publish_obstacles(frame="world" if len(self.robots) > 1 or robots[0][0]
                                    else "panda_link0")

        self.pub_clock = rospy.Publisher("/clock", Clock, queue_size=1, tcp_nodelay=True) \
            if self.use_sim_time else None
        self.clock_msg = Clock()
        self.pub_diag = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=2)
        rospy.Subscriber("/sim_estop", Bool, self._on_estop, queue_size=1)
        rospy.Service("~pause", Trigger, self._srv_pause)
        rospy.Service("~resume", Trigger, self._srv_resume)
        rospy.Service("~step", StepSimulation, self._srv_step)
        rospy.Service("/gazebo/apply_body_wrench", ApplyBodyWrench, self._srv_apply_wrench)
        rospy.Service("/gazebo/clear_body_wrenches", BodyRequest, self._srv_clear_wrenches)
        rospy.loginfo("panda_sim: %d robot(s) %s, %s, %s Hz physics, %s Hz state, EE frame %s%s",
                      len(self.robots), [r.name or "/" for r in self.robots],
                      "lockstep" if p["lockstep"] else f"real time x{p['real_time_factor']}",
                      p["physics_rate_hz"], p["physics_rate_hz"] / self.publish_every,
                      p["ee_frame"], ", paused" if self.paused else "")

    def _publish_obstacles(self, frame):
        """The obstacles as latched RViz cubes on ``/panda_sim/obstacles`` (objects at their
        current poses, :data:`OBJECT_MARKER_RATE_HZ`)."""
        arr = MarkerArray()
        for i, box in enumerate(self.obstacles):
            m = Marker(type=Marker.CUBE, action=Marker.ADD, ns="obstacles", id=i)
            m.header.frame_id = frame
            m.pose.position.x, m.pose.position.y, m.pose.position.z = box.position_m
            o = m.pose.orientation
            o.x, o.y, o.z, o.w = box.orientation_xyzw
            m.scale.x, m.scale.y, m.scale.z = box.size_m
            m.color.r, m.color.g, m.color.b, m.color.a = 0.6, 0.45, 0.3, 0.8
            m.text = box.name
            arr.markers.append(m)
        self.pub_obstacles = rospy.Publisher("/panda_sim/obstacles", MarkerArray, queue_size=1,
                                             latch=True)
        self.pub_obstacles.publish(arr)
        if any(box.dynamic for box in self.obstacles):   # objects move: their poses again
            self._obstacle_markers = arr
            rospy.Timer(rospy.Duration(1.0 / OBJECT_MARKER_RATE_HZ), self._republish_objects)

    def _republish_objects(self, _event):
        with self.lock:
            poses = [self.world.physics.body_pose(b) if box.dynamic else None
                     for box, b in zip(self.obstacles, self.obstacle_bodies)]
            stamp = self.stamp()
        for m, pose in zip(self._obstacle_markers.markers, poses):
            m.header.stamp = stamp
            if pose is not None:
                (m.pose.position.x, m.pose.position.y, m.pose.position.z), q = pose
                m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, \
                    m.pose.orientation.w = q
        self.pub_obstacles.publish(self._obstacle_markers)

    def _broadcast_bases(self):
        self._static_tf = StaticTransformBroadcaster()
        transforms = []
        for r in self.robots:
            t = TransformStamped()
            t.header.frame_id = "world"
            t.child_frame_id = r.prefix + "panda_link0"
            t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = \
                r.arm.base_position_m
            t.transform.rotation.w = 1.0
            transforms.append(t)
        self._static_tf.sendTransform(transforms)

    # -- time and reporting ----------------------------------------------------------------
    @property
    def sim_time_s(self):
        return self.world.sim_time_s

    @property
    def step_count(self):
        return self.world.step_count

    def stamp(self):
        """The ROS time of the newest state: simulated time with /use_sim_time; in real time
        the wall time its instant was due (see :meth:`_spin_realtime`); else now."""
        if self.use_sim_time:
            return rospy.Time.from_sec(self.sim_time_s)
        if self._pacer is not None and not self.paused:
            return rospy.Time.from_sec(self._pacer.wall_time_of_last_step()
                                       + self._ros_minus_monotonic_s)
        return rospy.Time.now()

    def reject(self, kind, message):
        """Log a rejected input, throttled per kind."""
        suppressed = self.reporter.report(kind, time.monotonic())
        if suppressed is not None:
            more = f" ({suppressed} more of this kind since the last report)" if suppressed else ""
            rospy.logerr("panda_sim: rejected %s: %s%s", kind, message, more)

    def _on_estop(self, msg):
        """/sim_estop: brakes and holds every arm (True), releases them (False)."""
        for r in self.robots:
            r.set_user_stop(bool(msg.data), source="/sim_estop")

    # -- world services --------------------------------------------------------------------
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
                self._step_once(publish=False)
            self._publish_states()
            return StepSimulationResponse(True, f"stepped {req.steps}", self.sim_time_s)

    def _ros_time_to_sim_s(self, stamp):
        """A request's ROS time as simulated seconds (0 stays 0: now)."""
        if stamp.is_zero():
            return 0.0
        if self.use_sim_time:
            return stamp.to_sec()
        return self.sim_time_s + (stamp - rospy.Time.now()).to_sec()

    def _resolve_body(self, name):
        """A Gazebo body name as ``model::link``; a bare link name means the first robot."""
        if "::" not in name:
            name = f"{self.robots[0].model_name}::{name}"
        return name if name in self._lumped else None

    def _body_rotation(self, key):
        robot, body = self._bodies[self._lumped.get(key, key)]
        return robot.arm.link_pose(body)[:3, :3]

    def _srv_apply_wrench(self, req):
        w = req.wrench
        body = self._resolve_body(req.body_name) or req.body_name
        frame = req.reference_frame
        if frame and frame not in ("world", "map"):
            frame = self._resolve_body(frame) or frame
        with self.lock:
            res = self.wrenches.apply(
                body, frame,
                (req.reference_point.x, req.reference_point.y, req.reference_point.z),
                (w.force.x, w.force.y, w.force.z), (w.torque.x, w.torque.y, w.torque.z),
                self._ros_time_to_sim_s(req.start_time), req.duration.to_sec(), self.sim_time_s,
                self._body_rotation)
        if not res.success:
            self.reject("apply_body_wrench", res.status_message)
        return ApplyBodyWrenchResponse(res.success, res.status_message)

    def _srv_clear_wrenches(self, req):
        body = self._resolve_body(req.body_name)
        with self.lock:
            n = self.wrenches.clear(body) if body else None
        if n is None:
            self.reject("clear_body_wrenches", f"body [{req.body_name}] does not exist")
        return BodyRequestResponse()

    # -- stepping --------------------------------------------------------------------------
    def _step_once(self, publish):
        active = self.wrenches.active(self.sim_time_s, self.dt_s)
        wrenches = None
        if active:
            wrenches = {r.sim: {self._bodies[k][1]: fw for k, fw in active.items()
                                if self._bodies[k][0] is r} for r in self.robots}
        events = self.world.step(wrenches)
        for r, ev in zip(self.robots, events):
            if ev.estimator_error or ev.collision_errors or ev.reflex_errors:
                r.report(ev)
        if self.pub_clock is not None:
            self.clock_msg.clock = rospy.Time.from_sec(self.sim_time_s)
            self.pub_clock.publish(self.clock_msg)
        if publish:
            self._publish_states()
        wall = time.monotonic()
        if wall >= self._next_diagnostics_s:
            self._next_diagnostics_s = wall + self.p["diagnostics_period_s"]
            self._publish_diagnostics(wall)

    def _publish_states(self):
        stamp = self.stamp()
        for r in self.robots:
            r.publish_state(stamp)
        self.stats.state_published()

    def _publish_diagnostics(self, wall_s):
        figures = self.stats.take(wall_s, self.sim_time_s)
        figures["sim_time_s"] = self.sim_time_s
        figures["dropped_steps_total"] = self._dropped_steps
        for kind, n in self.reporter.counts_snapshot().items():  # callbacks add kinds
            figures["rejected/" + kind] = n
        statuses = []
        for r in self.robots:
            st = r.robot.status
            wd = r.watchdog
            values = dict(figures, robot_mode=st.robot_mode,
                          lockstep_controller_quiet=r.controller_quiet,
                          command_success_rate=wd.success_rate,
                          stale_command_holds_total=st.stale_holds,
                          stale_command_steps_total=st.stale_steps,
                          stale_stamp_commands_total=wd.refused_stale_stamps,
                          command_period_s=r.robot.command_period_s or 0.0,
                          torque_hold_s=r.robot.torque_hold_s,
                          communication_reflexes_total=wd.communication_reflexes)
            level, message = DiagnosticStatus.OK, "running"
            if figures["late_commands"]:
                level, message = DiagnosticStatus.WARN, f"{figures['late_commands']} late commands (> 1 ms)"
            if st.command_stale:
                level, message = DiagnosticStatus.WARN, "stale command: holding"
            if st.robot_mode == robot_modes.REFLEX:
                level, message = DiagnosticStatus.ERROR, "reflex: " + ", ".join(sorted(st.errors))
            statuses.append(DiagnosticStatus(
                level=level, name="panda_sim: simulator" + (f" {r.name}" if r.name else ""),
                message=message, hardware_id=r.ns,
                values=[KeyValue(k, f"{v:.6g}" if isinstance(v, float) else str(v))
                        for k, v in values.items()]))
        arr = DiagnosticArray(status=statuses)
        arr.header.stamp = self.stamp()
        self.pub_diag.publish(arr)

    def spin(self):
        if self.pub_clock is not None:
            self.clock_msg.clock = rospy.Time.from_sec(0.0)
            self.pub_clock.publish(self.clock_msg)
        with self.lock:
            self._publish_states()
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
                deadline = time.monotonic() + timeout_s
                waiting = [r for r in self.robots if r.waits_for_command()]
                while waiting and not self.paused and not rospy.is_shutdown():
                    remaining = deadline - time.monotonic()
                    if remaining <= 0:
                        for r in waiting:
                            r.controller_quiet = True
                            rospy.loginfo("panda_sim: %sno command within %.3f s of a state; "
                                          "stepping without waiting until commands resume",
                                          r.prefix, timeout_s)
                        break
                    self.new_command.wait(remaining)
                    waiting = [r for r in waiting if r.waits_for_command()]
                if self.paused:
                    continue
                for i in range(self.publish_every):
                    self._step_once(publish=i == self.publish_every - 1)
            # stepping without a controller to wait for never sleeps: hand the GIL to rospy's
            # threads (connections, services) once per state, or they wait for it for seconds
            time.sleep(0)

    def _spin_realtime(self):
        """Step when due, one step per pass: the lock is taken per step, so commands are
        never kept waiting behind a catch-up batch, and every state period publishes."""
        pacer = RealtimePacer(self.dt_s, self.p["real_time_factor"], self.p["max_catch_up_s"])
        self._ros_minus_monotonic_s = rospy.Time.now().to_sec() - time.monotonic()
        pacer.start(time.monotonic())
        self._pacer = pacer
        every = self.publish_every
        while not rospy.is_shutdown():
            stepped = False
            with self.lock:
                if not self.paused:
                    if self.pacer_restart:
                        self._ros_minus_monotonic_s = rospy.Time.now().to_sec() - time.monotonic()
                        pacer.start(time.monotonic())
                        self.pacer_restart = False
                    if pacer.due_steps(time.monotonic()):
                        self._dropped_steps = pacer.dropped_steps
                        pacer.stepped(1)
                        self._step_once(publish=(self.step_count + 1) % every == 0)
                        stepped = True
            if stepped:  # (CPython hands the GIL to rospy's threads every switch interval)
                continue
            wait = 0.01 if self.paused else pacer.wall_time_of_next_step() - time.monotonic()
            if wait > 0:
                time.sleep(min(wait, 0.01))


def main():
    # rospy's receiver and writer threads wait for the GIL while the loop computes: hand it
    # over within 1 ms, not CPython's default 5 ms
    sys.setswitchinterval(1e-3)
    rospy.init_node("panda_simulator")
    try:
        node = SimulatorNode()
    except ValueError as e:
        rospy.logfatal("panda_sim: %s", e)
        raise SystemExit(2)
    node.spin()
