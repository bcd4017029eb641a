"""Is a controller's command stream healthy? Old stamps and the command success rate (no ROS).

These are the real FCI's communication rules; the simulator applies them only with
``fci_timing`` (:attr:`WatchdogParams.fci_timing`). Without it every stamp is accepted and there
is no communication reflex (the success rate is still computed, for the diagnostics), and a
TORQUE command's age counts from its reception (:mod:`panda_sim.sim.command_timing`).

The real Panda expects one command per 1 ms cycle, answering the state of that cycle. It reuses
the last command for a missing packet, reports ``control_command_success_rate`` (the share of
the last 100 cycles that were answered) and stops with ``communication_constraints_violation``
when too many are missing. The simulator keeps panda_simulator's command timeout (a controller
that stops sending is held after ``command_timeout_s``), and on top of it
:class:`CommandWatchdog` judges the stream while it flows:

* which state a command answers: a command whose header stamp is one of the last published
  states' answers that state (the controller node echoes the state's stamp); one with stamp 0,
  or an unknown stamp, is taken as answering the newest state when it arrived. The simulator
  measures a TORQUE command's age from that state (``SimulatedRobot``'s stale hold), not from
  its reception (with ``fci_timing``): a torque computed for an old velocity is not replayed as
  if fresh.
* an old stamp: a non-zero stamp older than the command timeout (or the stale window, if longer)
  is refused (``stale_stamp``): the arm keeps doing what it did, as for any refused command.
* the success rate: over the last ``window_states`` published states of a stream (the
  simulator uses 0.5 s of states, longer than the 0.2 s timeout, so that every gap short of
  the timeout lies in the window), the share that got at least one command before the next
  state. A command that arrives while that share is below ``success_rate_min`` (a controller
  at a fraction of the rate, in bursts, or with repeated long gaps) is a communication reflex.
  One gap (a stall of the machine) costs its share of the window and is otherwise covered by
  the stale hold. Only states actually published count, so the simulator's own catch-up after
  a machine stall (many physics steps, one state) is not held against the controller. The rate
  is judged when a command arrives, so a controller that simply stops is not a fault: it times
  out into the hold, as before.

A stream starts with the first accepted command and ends when the command times out, at a
reflex, a reset or a user stop (:meth:`CommandWatchdog.end_stream`).
"""
from collections import OrderedDict, deque
from dataclasses import dataclass

import numpy as np

#: The franka_msgs/Errors flag of a communication reflex.
ERROR_COMMUNICATION = "communication_constraints_violation"


@dataclass
class WatchdogParams:
    """Attributes
    ----------
    success_rate_min : float
        A command arriving while the stream's success rate is below this starts a
        communication reflex, [0, 1]; 0 switches the check off. Default 0.5.
    window_states : int
        States the success rate is taken over (libfranka reports the last 100). Default 500.
    stamp_memory : int
        How many published stamps are remembered to match commands to states. Default 1000.
    fci_timing : bool
        Apply the rules (refuse old stamps, the success-rate reflex). Default False: every
        command is accepted.
    """

    success_rate_min: float = 0.5
    window_states: int = 500
    stamp_memory: int = 1000
    fci_timing: bool = False

    def __post_init__(self):
        if not (np.isfinite(self.success_rate_min) and 0.0 <= self.success_rate_min <= 1.0):
            raise ValueError(f"success_rate_min must be in [0, 1], got {self.success_rate_min!r}")
        if int(self.window_states) < 1 or int(self.stamp_memory) < 1:
            raise ValueError("window_states and stamp_memory must be >= 1, got "
                             f"{self.window_states!r}, {self.stamp_memory!r}")
        self.window_states = int(self.window_states)
        self.stamp_memory = int(self.stamp_memory)


@dataclass(frozen=True)
class CommandVerdict:
    """What to do with an arriving command.

    ``accept``: apply it; ``state_time_s``: the simulated time of the state it answers (its age
    counts from there); ``kind``/``message``: why it was refused (``stale_stamp``) or why it
    starts a reflex (``reflex`` True, ``kind`` ``communication``).
    """

    accept: bool
    state_time_s: float
    reflex: bool = False
    kind: str = ""
    message: str = ""


class CommandWatchdog:
    """Bookkeeping of one robot's command stream; see the module docstring."""

    def __init__(self, params=None):
        self.params = params or WatchdogParams()
        self._stamps = OrderedDict()   # stamp (ns) -> simulated time of that state (s)
        self._latest_state_s = 0.0
        self._window = deque(maxlen=self.params.window_states)
        self._answered = False         # the newest state got a command
        self.streaming = False
        self.refused_stale_stamps = 0
        self.communication_reflexes = 0

    def state_published(self, stamp_ns, sim_time_s):
        """A state with this stamp (ns; any clock) was published at ``sim_time_s``."""
        self._stamps[int(stamp_ns)] = float(sim_time_s)
        while len(self._stamps) > self.params.stamp_memory:
            self._stamps.popitem(last=False)
        if self.streaming:
            self._window.append(self._answered)
        self._answered = False
        self._latest_state_s = float(sim_time_s)

    @property
    def success_rate(self):
        """Share of the window's states that were answered (1.0 before a window is full)."""
        if len(self._window) < self._window.maxlen:
            return 1.0
        return float(sum(self._window)) / len(self._window)

    def end_stream(self):
        """The stream ended (timeout, reflex, reset, user stop): the next command starts anew."""
        self.streaming = False
        self._window.clear()
        self._answered = False

    def command_received(self, stamp_ns, now_s, stamp_age_s, max_age_s):
        """Judge an arriving command.

        :param stamp_ns: its header stamp (ns); 0 = none.
        :param now_s: simulated time now.
        :param stamp_age_s: the stamp's age on the caller's clock (used when the stamp is not a
            published state's), or None.
        :param max_age_s: older non-zero stamps are refused (the command timeout).
        """
        stamp_ns = int(stamp_ns)
        state_s = self._latest_state_s
        if not self.params.fci_timing:
            known = self._stamps.get(stamp_ns) if stamp_ns else None
            self.streaming = True
            self._answered = True
            return CommandVerdict(True, state_s if known is None else known)
        if stamp_ns:
            known = self._stamps.get(stamp_ns)
            age = now_s - known if known is not None else stamp_age_s
            if age is not None and age > max_age_s:
                self.refused_stale_stamps += 1
                return CommandVerdict(False, state_s, kind="stale_stamp", message=(
                    f"its stamp is {age * 1e3:.1f} ms old, older than {max_age_s * 1e3:.1f} ms "
                    "(the command timeout)"))
            if known is not None:
                state_s = known
        p = self.params
        rate = self.success_rate
        if self.streaming and p.success_rate_min > 0.0 and rate < p.success_rate_min:
            self.communication_reflexes += 1
            message = (f"only {rate:.0%} of the last {len(self._window)} states were answered "
                       f"(minimum {p.success_rate_min:.0%})")
            self.end_stream()
            return CommandVerdict(False, state_s, reflex=True, kind="communication",
                                  message=message)
        self.streaming = True
        self._answered = True
        return CommandVerdict(True, state_s)
