"""Says so when the robot's states stop (the simulator died or paused) and when they come
back: a daemon thread of the controller node, on the wall clock."""
import threading
import time

import rospy

#: wall seconds without a robot state before the node says it stopped commanding
STATE_SILENCE_S = 1.0


class StateSilenceWatch:
    """Call :meth:`heard` on each robot state; the thread logs a silence and its end."""

    def __init__(self):
        self._last_wall_s = None
        threading.Thread(target=self._watch, name="state_watch", daemon=True).start()

    def heard(self):
        self._last_wall_s = time.monotonic()

    def _watch(self):
        silent = False
        while not rospy.is_shutdown():
            time.sleep(0.25)
            last = self._last_wall_s
            quiet = last is not None and time.monotonic() - last > STATE_SILENCE_S
            if quiet and not silent:
                rospy.logwarn("panda_controller: no robot state for %.1f s: not commanding "
                              "(waiting for the robot)", STATE_SILENCE_S)
            elif silent and not quiet:
                rospy.loginfo("panda_controller: robot states are back")
            silent = quiet
