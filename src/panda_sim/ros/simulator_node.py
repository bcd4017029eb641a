"""The simulator node: PyBullet Pandas on panda_simulator's topics.

The world is :func:`panda_sim.sim.simulator_setup.simulator_setup`'s, from the node's private
parameters; this node wires it to ROS. Per robot (``~robots``), a
:class:`~panda_sim.ros.robot_interface.RobotInterface` serves panda_simulator's state topics,
command topics and reset, franka_control's error recovery and collision thresholds,
franka_ros's state topics and franka_control services
(:mod:`panda_sim.ros.franka_ros_interface`), the controller manager, the trajectory action and franka_gripper's actions; for the world: ``/clock``
(with ``/use_sim_time``), ``/diagnostics``, ``/sim_estop``, ``~pause``, ``~resume``, ``~step``
(while paused) and Gazebo's wrench services (:mod:`panda_sim.ros.wrench_services`). Every name:
:mod:`panda_sim.model.interface_names`; the list with types: docs/simulator.md.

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

import rospy
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool
from std_srvs.srv import Trigger, TriggerResponse

from panda_sim.model import interface_names as names
from panda_sim.ros.params import read_private
from panda_sim.ros.robot_interface import RobotInterface
from panda_sim.ros.sim_context import Rejections, SimClock, SimContext
from panda_sim.ros.sim_diagnostics import diagnostic_array
from panda_sim.ros.world_markers import ObstacleMarkers, broadcast_bases
from panda_sim.ros.wrench_services import WrenchServices
from panda_sim.sim.loop_stats import LoopStats
from panda_sim.sim.parameters import SIMULATOR_PARAMETERS
from panda_sim.sim.realtime_pacer import RealtimePacer
from panda_sim.sim.simulator_setup import build_world, simulator_setup
from panda_sim.srv import StepSimulation, StepSimulationResponse


class SimulatorNode:
    """The world, its loop and one :class:`RobotInterface` per arm."""

    def __init__(self):
        setup = simulator_setup(read_private(SIMULATOR_PARAMETERS))
        self.setup = setup
        self.pacing = pacing = setup.pacing
        if setup.unphysical:
            rospy.logwarn("~lift_limits_unphysical is true: torque limits, torque-rate limit and "
                          "reflexes are OFF. This is not a Panda any more.")
        self.world = build_world(setup)
        for box in setup.obstacles:
            rospy.loginfo("panda_sim: obstacle %s: box %s m at %s m%s", box.name,
                          list(box.size_m), list(box.position_m),
                          f", {box.mass_kg} kg, friction {box.friction}" if box.dynamic else "")
        self.clock = SimClock(self.world, rospy.get_param("/use_sim_time", False))
        self.context = SimContext(threading.Condition(threading.RLock()), self.clock,
                                  Rejections(period_s=2.0), LoopStats(late_threshold_s=1e-3))
        self.lock = self.context.lock
        self.stats = self.context.stats
        self.stats.start(time.monotonic(), 0.0)
        self.paused = pacing.start_paused
        self.pacer_restart = False
        self._next_diagnostics_s = time.monotonic() + pacing.diagnostics_period_s
        self._dropped_steps = 0

        self.robots = [RobotInterface(self.context, r.name, arm, setup)
                       for r, arm in zip(setup.robots, self.world.arms)]
        self.wrenches = WrenchServices(self.context, [(r.model_name, r.sim) for r in self.robots])
        in_world = len(self.robots) > 1 or bool(self.robots[0].name)
        if in_world:
            self.static_tf = broadcast_bases(self.robots)
        if setup.obstacles:
            self.obstacle_markers = ObstacleMarkers(self.context, self.world,
                                                    "world" if in_world else "panda_link0")
        self.pub_clock = rospy.Publisher(names.CLOCK, Clock, queue_size=1, tcp_nodelay=True) \
            if self.clock.use_sim_time else None
        self.clock_msg = Clock()
        self.pub_diag = rospy.Publisher(names.DIAGNOSTICS, DiagnosticArray, queue_size=2)
        rospy.Subscriber(names.SIM_ESTOP, Bool, self._on_estop, queue_size=1)
        rospy.Service("~" + names.PAUSE, Trigger, self._srv_pause)
        rospy.Service("~" + names.RESUME, Trigger, self._srv_resume)
        rospy.Service("~" + names.STEP, StepSimulation, self._srv_step)
        rate_hz = 1.0 / pacing.dt_s
        rospy.loginfo("panda_sim: %d robot(s) %s, %s plant (seed %d), %s, %s Hz physics, "
                      "%s Hz state, EE frame %s%s",
                      len(self.robots), [r.name or "/" for r in self.robots], setup.plant.name,
                      setup.plant.seed,
                      "lockstep" if pacing.lockstep else f"real time x{pacing.real_time_factor}",
                      rate_hz, rate_hz / pacing.publish_every,
                      "tcp" if setup.ee_tcp else "hand", ", paused" if self.paused else "")

    def _on_estop(self, msg):
        """/sim_estop: brakes and holds every arm (True), releases them (False)."""
        for r in self.robots:
            r.set_user_stop(bool(msg.data), source=names.SIM_ESTOP)

    # -- world services --------------------------------------------------------------------
    def _srv_pause(self, _req):
        with self.lock:
            self.paused = True
            self.clock.follow(None)
            self.lock.notify_all()
        return TriggerResponse(success=True, message=f"paused at t={self.world.sim_time_s:.3f} s")

    def _srv_resume(self, _req):
        with self.lock:
            self.paused = False
            self.pacer_restart = True
        return TriggerResponse(success=True, message=f"resumed at t={self.world.sim_time_s:.3f} s")

    def _srv_step(self, req):
        with self.lock:
            if not self.paused:
                return StepSimulationResponse(False, "pause the simulation before stepping",
                                              self.world.sim_time_s)
            for _ in range(req.steps):
                self._step_once(publish=False)
            self._publish_states()
            return StepSimulationResponse(True, f"stepped {req.steps}", self.world.sim_time_s)

    # -- stepping --------------------------------------------------------------------------
    def _step_once(self, publish):
        world = self.world
        events = world.step(self.wrenches.active(world.sim_time_s, world.dt_s))
        for r, ev in zip(self.robots, events):
            if ev.estimator_error or ev.collision_errors or ev.reflex_errors:
                r.report(ev)
        if self.pub_clock is not None:
            self.clock_msg.clock = rospy.Time.from_sec(world.sim_time_s)
            self.pub_clock.publish(self.clock_msg)
        if publish:
            self._publish_states()
        wall = time.monotonic()
        if wall >= self._next_diagnostics_s:
            self._next_diagnostics_s = wall + self.pacing.diagnostics_period_s
            self._publish_diagnostics(wall)

    def _publish_states(self):
        stamp = self.clock.stamp()
        for r in self.robots:
            r.publish_state(stamp)
        self.stats.state_published()

    def _publish_diagnostics(self, wall_s):
        figures = self.stats.take(wall_s, self.world.sim_time_s)
        figures["sim_time_s"] = self.world.sim_time_s
        figures["dropped_steps_total"] = self._dropped_steps
        for kind, n in self.context.rejections.counts().items():  # callbacks add kinds
            figures["rejected/" + kind] = n
        self.pub_diag.publish(diagnostic_array(figures, self.robots, self.clock.stamp()))

    def spin(self):
        if self.pub_clock is not None:
            self.clock_msg.clock = rospy.Time.from_sec(0.0)
            self.pub_clock.publish(self.clock_msg)
        with self.lock:
            self._publish_states()
        if self.pacing.lockstep:
            self._spin_lockstep()
        else:
            self._spin_realtime()
        self.world.close()

    def _spin_lockstep(self):
        timeout_s, every = self.pacing.lockstep_timeout_s, self.pacing.publish_every
        while not rospy.is_shutdown():
            with self.lock:
                if self.paused:
                    self.lock.wait(0.01)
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
                    self.lock.wait(remaining)
                    waiting = [r for r in waiting if r.waits_for_command()]
                if self.paused:
                    continue
                for i in range(every):
                    self._step_once(publish=i == every - 1)
            # stepping without a controller to wait for never sleeps: hand the GIL to rospy's
            # threads (connections, services) once per state, or they wait for it for seconds
            time.sleep(0)

    def _spin_realtime(self):
        """Step when due, one step per pass: the lock is taken per step and the GIL handed over
        after it, so commands are never kept waiting behind a catch-up batch, and every state
        period publishes."""
        pacing = self.pacing
        pacer = RealtimePacer(pacing.dt_s, pacing.real_time_factor, pacing.max_catch_up_s)
        with self.lock:
            self.clock.follow(None if self.paused else pacer)
            pacer.start(time.monotonic())
        every = pacing.publish_every
        while not rospy.is_shutdown():
            stepped = False
            with self.lock:
                if not self.paused:
                    if self.pacer_restart:
                        self.clock.follow(pacer)
                        pacer.start(time.monotonic())
                        self.pacer_restart = False
                    if pacer.due_steps(time.monotonic()):
                        self._dropped_steps = pacer.dropped_steps
                        pacer.stepped(1)
                        self._step_once(publish=(self.world.step_count + 1) % every == 0)
                        stepped = True
            if stepped:
                # a loop behind real time steps without sleeping; it releases the lock after
                # each step but takes it back before a waiting command callback wakes, so hand
                # the GIL over once per step: otherwise commands wait behind a whole catch-up
                time.sleep(0)
                continue
            wait = 0.01 if self.paused else pacer.wall_time_of_next_step() - time.monotonic()
            if wait > 0:
                time.sleep(min(wait, 0.01))


def main():
    # rospy's receiver and writer threads wait for the GIL while the loop computes: hand it
    # over within 1 ms, not CPython's default 5 ms
    sys.setswitchinterval(1e-3)
    rospy.init_node(names.SIMULATOR_NODE)
    try:
        node = SimulatorNode()
    except ValueError as e:
        rospy.logfatal("panda_sim: %s", e)
        raise SystemExit(2)
    node.spin()
