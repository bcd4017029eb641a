"""``<robot root>/franka_gripper/``: franka_gripper 0.7.1's ``homing``, ``grasp``, ``move`` and
``stop`` actions, ``gripper_action`` (control_msgs/GripperCommand, as MoveIt uses it) and
``joint_states`` for one arm's hand.

The goals start commands of the hand's core (:class:`~panda_sim.sim.gripper.Gripper`, owned by the
simulated arm), which the simulator's loop advances every physics step; this module only
accepts, cancels and reports the outcome (checked at :data:`MONITOR_RATE_HZ`), as franka_gripper
does: a command that ran to its end succeeds with ``result.success`` telling whether it did what
was asked (a grasp that closed on nothing: false); one that was refused, blocked, stopped or
replaced is aborted with the reason in ``result.error``; a cancelled one is cancelled (the
fingers hold where they are). ``joint_states`` carries panda_finger_joint1/2 at half the width
each (as franka_gripper), their width rates and the finger force. ``gripper_action`` does
what franka_gripper 0.7.1's does (:func:`~panda_sim.sim.gripper.gripper_command_plan`): width
2 x position, out of range aborted, opening a move and closing a grasp (its default speed and
epsilons), succeeded with the width reached when the move or grasp succeeded, else aborted.
"""
import actionlib
import rospy
from sensor_msgs.msg import JointState

from panda_sim.sim.gripper import (GRASP, GRIPPER_ACTION_EPSILON_M, GRIPPER_ACTION_SPEED_MPS,
                                   HOMING, MOVE, STOP, GripperOutcome, gripper_command_plan)
from panda_sim.msg import (GraspAction, GraspResult, GripperCommandAction, GripperCommandResult,
                           HomingAction, HomingResult, MoveAction, MoveResult, StopAction,
                           StopResult)
from panda_sim.model.interface_names import GRIPPER_ACTION
from panda_sim.model.panda_model import FINGER_JOINT_NAMES

MONITOR_RATE_HZ = 100.0
ACTIONS = {HOMING: (HomingAction, HomingResult), GRASP: (GraspAction, GraspResult),
           MOVE: (MoveAction, MoveResult), STOP: (StopAction, StopResult)}


class GripperActionServers:
    """The four actions and the joint states of one robot's hand.

    :param context: the simulator's :class:`~panda_sim.ros.sim_context.SimContext`.
    :param sim_arm: the arm's :class:`~panda_sim.sim.world.SimulatedArm` (its hand).
    :param names: its :class:`~panda_sim.model.interface_names.RobotNames`.
    :param prefix: its joints' prefix ("" or "robot1/").
    :param publish_rate_hz: rate of ``joint_states``.
    """

    def __init__(self, context, sim_arm, names, prefix, publish_rate_hz):
        self.context = context
        self.arm = sim_arm.arm
        self.gripper = sim_arm.gripper
        self.prefix = prefix
        self.active = []   # (kind, goal handle, GripperTask)
        self.servers = {}
        for kind, (action, _result) in ACTIONS.items():
            server = actionlib.ActionServer(
                names.gripper + kind, action, lambda h, k=kind: self._on_goal(k, h), self._on_cancel,
                auto_start=False)
            server.start()
            self.servers[kind] = server
        server = actionlib.ActionServer(names.gripper_action, GripperCommandAction,
                                        self._on_gripper_command, self._on_cancel,
                                        auto_start=False)
        server.start()
        self.servers[GRIPPER_ACTION] = server
        self.js = JointState(name=[prefix + n for n in FINGER_JOINT_NAMES])
        # a queue of a third of a second: a recorder loses none while the writer thread waits
        # for the GIL (bag_no_loss.test)
        self.pub_js = rospy.Publisher(names.gripper_joint_states, JointState, queue_size=10)
        rospy.Timer(rospy.Duration(1.0 / MONITOR_RATE_HZ), self._monitor)
        rospy.Timer(rospy.Duration(1.0 / float(publish_rate_hz)), self._publish_joint_states)

    def _on_goal(self, kind, handle):
        g = handle.get_goal()
        handle.set_accepted()
        context, arm = self.context, self.arm
        with context.lock:
            now, width = context.clock.sim_time_s, arm.finger_width_m
            if kind == MOVE:
                started = self.gripper.move(g.width, g.speed, now, width)
            elif kind == GRASP:
                started = self.gripper.grasp(g.width, g.speed, g.force, g.epsilon.inner,
                                             g.epsilon.outer, now, width)
            elif kind == HOMING:
                started = self.gripper.homing(now, width)
            else:
                started = self.gripper.stop(width)
            if not isinstance(started, GripperOutcome):
                self.active.append((kind, handle, started))
                return
        if not started.success:
            context.reject("franka_gripper/" + kind, started.error)
        self._finish(kind, handle, started)

    def _on_gripper_command(self, handle):
        g = handle.get_goal().command
        handle.set_accepted()
        context, arm = self.context, self.arm
        with context.lock:
            now, width = context.clock.sim_time_s, arm.finger_width_m
            kind, target = gripper_command_plan(g.position, width, self.gripper.params.max_width_m)
            if kind == MOVE:
                started = self.gripper.move(target, GRIPPER_ACTION_SPEED_MPS, now, width)
            elif kind == GRASP:
                started = self.gripper.grasp(target, GRIPPER_ACTION_SPEED_MPS, g.max_effort,
                                             GRIPPER_ACTION_EPSILON_M, GRIPPER_ACTION_EPSILON_M,
                                             now, width)
            else:
                started = GripperOutcome(
                    kind == "done", "" if kind == "done" else
                    f"gripper_action refused: width 2 x {g.position} = {target} m is out of "
                    f"[0, {self.gripper.params.max_width_m}] m", kind == "done", width)
            if not isinstance(started, GripperOutcome):
                self.active.append((GRIPPER_ACTION, handle, started))
                return
        if not started.success:
            context.reject("franka_gripper/" + GRIPPER_ACTION, started.error)
        self._finish(GRIPPER_ACTION, handle, started)

    def _on_cancel(self, handle):
        with self.context.lock:
            for entry in self.active:
                if entry[1] == handle:
                    kind, _, task = entry
                    self.active.remove(entry)
                    if not task.done:
                        self.gripper.stop(self.arm.finger_width_m)
                    break
            else:
                return
        handle.set_canceled(GripperCommandResult() if kind == GRIPPER_ACTION else
                            ACTIONS[kind][1](success=False, error="canceled"),
                            "canceled: the fingers hold where they are")

    def _finish(self, kind, handle, outcome):
        if kind == GRIPPER_ACTION:   # franka_gripper: succeeded only if the command succeeded
            if outcome.success and outcome.completed:
                handle.set_succeeded(GripperCommandResult(position=outcome.width_m,
                                                          reached_goal=True))
            else:
                handle.set_aborted(GripperCommandResult(position=outcome.width_m),
                                   outcome.error)
            return
        result = ACTIONS[kind][1](success=outcome.success, error=outcome.error)
        if outcome.completed:
            handle.set_succeeded(result, outcome.error)
        else:
            handle.set_aborted(result, outcome.error)

    def _monitor(self, _event):
        if not self.active:   # nothing to watch: leave the world's lock to the loop
            return
        with self.context.lock:
            ended = [e for e in self.active if e[2].done]
            for e in ended:
                self.active.remove(e)
        for kind, handle, task in ended:
            if not task.outcome.success:
                rospy.logwarn("panda_sim: %sgripper %s failed: %s", self.prefix, kind,
                              task.outcome.error)
            self._finish(kind, handle, task.outcome)

    def _publish_joint_states(self, _event):
        with self.context.lock:
            arm = self.arm
            width, rate, force = arm.finger_width_m, arm.finger_width_rate_mps, arm.finger_force_n
            stamp = self.context.clock.stamp()
        js = self.js
        js.header.stamp = stamp
        js.position = [0.5 * width] * 2
        js.velocity = [0.5 * rate] * 2
        # the motor drives finger 1 for both (twice the force per finger): half each
        js.effort = [0.5 * force[0]] * 2
        self.pub_js.publish(js)
