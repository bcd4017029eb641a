"""Whether the robot takes the controller's commands, and what the controller does when it is
back (no rospy).

While the robot takes no command (robot_mode REFLEX or USER_STOPPED) the controller's law
still runs (its state machine sees the forces) but nothing is sent. When the robot takes
commands again, or when robot time went back (the simulator restarted), what the controller
does depends on its state:

* a latched safety stop or fault stays latched (``~clear_stop``) and holds the pose the arm is
  in now (:data:`HOLD_HERE`): a reflex moved the arm, and pulling it back to where it was
  pushed away from would be a motion nobody asked for;
* a stop cleared while the robot was stopped returns to its reference (:data:`RETURN`): the
  clear may reach the controller before the state that shows the robot back, and starting over
  there would lose the return the clear asked for;
* otherwise the controller starts over from the current pose (:data:`START_OVER`), so no goal
  from before the stop comes back.
"""
from dataclasses import dataclass
from typing import Optional

from panda_sim.model import robot_modes

__all__ = ["RobotAvailability", "Availability", "HOLD_HERE", "RETURN", "START_OVER"]

#: what to do when the robot is back: keep the latched stop, holding the current pose
HOLD_HERE = "hold_here"
#: ... go on with the return to the reference that a ~clear_stop during the stop asked for
RETURN = "return"
#: ... start over from the current pose
START_OVER = "start_over"

#: how far robot time may step back before it counts as a restart (s)
TIME_BACK_TOLERANCE_S = 1e-6


@dataclass(frozen=True)
class Availability:
    """What one robot state means for the controller.

    :ivar restarted: robot time went back (the simulator restarted): start over first.
    :ivar takes_commands: send this cycle's command.
    :ivar just_stopped: the robot stopped with this state (say so once).
    :ivar back: the robot takes commands again with this state: :data:`HOLD_HERE`,
        :data:`RETURN` or :data:`START_OVER`; None otherwise.
    """

    restarted: bool
    takes_commands: bool
    just_stopped: bool = False
    back: Optional[str] = None


class RobotAvailability:
    """Follows the robot's mode from state to state; see the module docstring."""

    def __init__(self):
        self._last_time_s = None
        self.stopped = False
        self._cleared_while_stopped = False

    def observe(self, time_s, robot_mode, latched):
        """One robot state: its time (s), its robot_mode, and whether the controller is in a
        latched stop (safety stop or fault). Returns an :class:`Availability`."""
        restarted = (self._last_time_s is not None
                     and time_s < self._last_time_s - TIME_BACK_TOLERANCE_S)
        self._last_time_s = float(time_s)
        if robot_mode in robot_modes.STOPPED:
            just = not self.stopped
            self.stopped = True
            return Availability(restarted, False, just_stopped=just)
        if not self.stopped:
            return Availability(restarted, True)
        self.stopped = False
        if latched:
            back = HOLD_HERE
        elif self._cleared_while_stopped:
            back = RETURN
        else:
            back = START_OVER
        self._cleared_while_stopped = False
        return Availability(restarted, True, back=back)

    def stop_cleared(self):
        """A latched stop was cleared (``~clear_stop``): while the robot is stopped, its
        return to the reference goes on when the robot is back."""
        if self.stopped:
            self._cleared_while_stopped = True
