"""What the simulator's ROS objects share: the world's lock, its clock, its error reporter.

The simulator node makes one :class:`SimContext` and hands it to every per-robot interface
(:mod:`panda_sim.ros.robot_interface` and the servers it starts), which need nothing else of
the node.
"""
import threading
import time
from dataclasses import dataclass

import rospy

from panda_sim.model.throttle import ThrottledReporter
from panda_sim.sim.loop_stats import LoopStats


class SimClock:
    """The simulated world's time as ROS sees it.

    :param world: the :class:`~panda_sim.sim.world.SimWorld` (its ``sim_time_s``).
    :param use_sim_time: ``/use_sim_time``: stamps are simulated time (and ``/clock`` is it).
    """

    def __init__(self, world, use_sim_time):
        self.world = world
        self.use_sim_time = bool(use_sim_time)
        self._pacer = None                 # real time, running: its clock stamps states
        self._ros_minus_monotonic_s = 0.0  # ROS time minus the monotonic clock

    @property
    def sim_time_s(self):
        return self.world.sim_time_s

    def follow(self, pacer):
        """Real time: stamp states with the wall time ``pacer`` (a started
        :class:`~panda_sim.sim.realtime_pacer.RealtimePacer`) says their instant was due;
        None (paused, lockstep): stamp them now."""
        self._ros_minus_monotonic_s = rospy.Time.now().to_sec() - time.monotonic()
        self._pacer = pacer

    def stamp(self):
        """The ROS time of the newest state: simulated time with /use_sim_time; in real time
        the wall time its instant was due; else now."""
        if self.use_sim_time:
            return rospy.Time.from_sec(self.sim_time_s)
        if self._pacer is not None:
            return rospy.Time.from_sec(self._pacer.wall_time_of_last_step()
                                       + self._ros_minus_monotonic_s)
        return rospy.Time.now()

    def to_sim_s(self, stamp):
        """A request's ROS time as simulated seconds (0 stays 0: now)."""
        if stamp.is_zero():
            return 0.0
        if self.use_sim_time:
            return stamp.to_sec()
        return self.sim_time_s + (stamp - rospy.Time.now()).to_sec()

    def wall_age_s(self, stamp):
        """How old a command's stamp is in wall time (s); None under simulated time or for a
        zero stamp."""
        if self.use_sim_time or stamp.is_zero():
            return None
        return (rospy.Time.now() - stamp).to_sec()

    def stamp_age_s(self, stamp, now_s, wall_age_s):
        """A stamp's age on the clock it was taken from (s): simulated time under
        /use_sim_time, else the wall age measured on arrival."""
        return now_s - stamp.to_sec() if self.use_sim_time else wall_age_s


class Rejections:
    """Rejected inputs, logged throttled per kind and counted (for the diagnostics)."""

    def __init__(self, period_s=2.0):
        self._reporter = ThrottledReporter(period_s=period_s)

    def reject(self, kind, message):
        suppressed = self._reporter.report(kind, time.monotonic())
        if suppressed is not None:
            more = f" ({suppressed} more of this kind since the last report)" if suppressed else ""
            rospy.logerr("panda_sim: rejected %s: %s%s", kind, message, more)

    def counts(self):
        """kind -> rejections so far."""
        return self._reporter.counts_snapshot()


@dataclass
class SimContext:
    """``lock``: the world's lock (a condition, notified when a command arrived: lockstep
    waits on it); ``clock``: :class:`SimClock`; ``rejections``: :class:`Rejections`;
    ``stats``: the loop's :class:`~panda_sim.sim.loop_stats.LoopStats` (command latencies)."""

    lock: threading.Condition
    clock: SimClock
    rejections: Rejections
    stats: LoopStats

    def reject(self, kind, message):
        self.rejections.reject(kind, message)
