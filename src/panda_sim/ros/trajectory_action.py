"""``<robot root>/position_joint_trajectory_controller/follow_joint_trajectory``
(control_msgs/FollowJointTrajectoryAction) for one arm. The goal is validated and planned by
:mod:`panda_sim.sim.joint_trajectory` and handed to the controller box, which samples its
reference every physics step; this server only accepts, cancels, publishes feedback and
reports the outcome (checked at :data:`MONITOR_RATE_HZ`)."""
import actionlib
import rospy
from trajectory_msgs.msg import JointTrajectoryPoint

from panda_sim.sim.joint_trajectory import Outcome, start_execution, validate_goal
from panda_sim.msg import (FollowJointTrajectoryAction, FollowJointTrajectoryFeedback,
                           FollowJointTrajectoryResult)
from panda_sim.model.panda_model import ARM_JOINT_NAMES

MONITOR_RATE_HZ = 100.0


class TrajectoryActionServer:
    """:param context: the simulator's :class:`~panda_sim.ros.sim_context.SimContext`;
    :param sim_arm: the arm's :class:`~panda_sim.sim.world.SimulatedArm`;
    :param names: its :class:`~panda_sim.model.interface_names.RobotNames`;
    :param prefix: its joints' prefix ("" or "robot1/")."""

    def __init__(self, context, sim_arm, names, prefix):
        self.context = context
        self.sim = sim_arm
        self.prefix = prefix
        self.active = None   # (goal handle, TrajectoryExecution)
        self.names = [prefix + n for n in ARM_JOINT_NAMES]
        self.server = actionlib.ActionServer(
            names.follow_joint_trajectory, FollowJointTrajectoryAction, self._on_goal,
            self._on_cancel, auto_start=False)
        self.server.start()
        rospy.Timer(rospy.Duration(1.0 / MONITOR_RATE_HZ), self._monitor)

    def _on_goal(self, handle):
        g = handle.get_goal()
        tr = g.trajectory
        goal = validate_goal(tr.joint_names, [p.time_from_start.to_sec() for p in tr.points],
                             [p.positions for p in tr.points], [p.velocities for p in tr.points],
                             [(t.name, t.position) for t in g.path_tolerance],
                             [(t.name, t.position) for t in g.goal_tolerance],
                             g.goal_time_tolerance.to_sec(), prefix=self.prefix)
        context, clock = self.context, self.context.clock
        if not isinstance(goal, Outcome):
            with context.lock:
                now = clock.sim_time_s
                start = None if tr.header.stamp.is_zero() else clock.to_sim_s(tr.header.stamp)
                execution = start_execution(goal, start, now, *self.sim.arm.joint_state())
                if not isinstance(execution, Outcome):
                    previous = self.active
                    handle.set_accepted()
                    self.sim.robot.set_trajectory(execution, now)
                    self.active = (handle, execution)
                    if previous is not None:
                        previous[0].set_canceled(self._result(previous[1].outcome),
                                                 "replaced by a new goal")
                    return
            goal = execution
        context.reject("follow_joint_trajectory", f"trajectory goal rejected: {goal.message}")
        handle.set_rejected(self._result(goal), goal.message)

    def _on_cancel(self, handle):
        with self.context.lock:
            if self.active is None or self.active[0] != handle:
                return
            self.sim.robot.hold_here()
            self.active = None
        handle.set_canceled(FollowJointTrajectoryResult(), "canceled: holding the pose")

    @staticmethod
    def _result(outcome):
        if outcome is None:
            return FollowJointTrajectoryResult()
        return FollowJointTrajectoryResult(error_code=outcome.code, error_string=outcome.message)

    def _monitor(self, _event):
        if self.active is None:   # nothing to watch: leave the world's lock to the loop
            return
        with self.context.lock:
            if self.active is None:
                return
            handle, execution = self.active
            outcome, sample = execution.outcome, execution.last_sample
            if outcome is not None:
                self.active = None
        if outcome is not None:
            if outcome.succeeded:
                handle.set_succeeded(self._result(outcome), outcome.message)
            else:
                rospy.logwarn("panda_sim: %strajectory aborted: %s", self.prefix,
                              outcome.message)
                handle.set_aborted(self._result(outcome), outcome.message)
        elif sample is not None:
            _, q_d, dq_d, q, dq = sample
            fb = FollowJointTrajectoryFeedback(joint_names=self.names)
            fb.header.stamp = rospy.Time.now()
            fb.desired = JointTrajectoryPoint(positions=q_d.tolist(), velocities=dq_d.tolist())
            fb.actual = JointTrajectoryPoint(positions=q.tolist(), velocities=dq.tolist())
            fb.error = JointTrajectoryPoint(positions=(q_d - q).tolist(),
                                            velocities=(dq_d - dq).tolist())
            handle.publish_feedback(fb)
