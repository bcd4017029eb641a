"""Is a controller's command stream healthy? The cycles it answers, old stamps and the FCI's
communication rules (no ROS).

The real Panda expects one command per 1 ms cycle, answering that cycle's state. frankaemika's
docs state what it does otherwise: a missing command is replaced by the last one received
(requirements.rst, libfranka.rst); consecutive misses stop the robot with
``communication_constraints_violation`` ("more than 20" in requirements.rst, ">= 20 in a row" in
libfranka.rst: implemented here as libfranka.rst says, the 20th missed cycle in a row stops);
``control_command_success_rate`` is the share of the last 100 cycles that got a fresh command.

Here a cycle is a published state. :class:`CommandWatchdog` keeps, for one robot:

* which state a command answers: a command whose header stamp is one of the last published
  states' answers that state (the controller node echoes the state's stamp); one with stamp 0,
  or an unknown stamp, is taken as answering the newest state when it arrived.
* the success rate: the share of the last :data:`SUCCESS_WINDOW_CYCLES` states of a stream that
  got a fresh command (one answering that state) before the next state (1.0 before the window
  is full; reported with any rule set, for the diagnostics).
* an old stamp: a non-zero stamp older than the command timeout is refused (``stale_stamp``):
  the arm keeps doing what it did. The real FCI has no stamps; this keeps a command computed
  from a long-gone state out with either rule set that judges stamps.

The rules depend on :attr:`WatchdogParams.fci_timing`:

* off (panda_simulator's, the default): every stamp is accepted, every command is applied, no
  communication reflex; a TORQUE command's age is judged by the simulated robot
  (:mod:`panda_sim.sim.command_timing`).
* on (the FCI's): old stamps are refused; a command answering an older state than the newest
  (a late packet: its cycle is gone) is not applied and the cycle counts as missed, so the robot
  reuses the last command (``SimulatedRobot`` does not hold a stale torque with these rules);
  the ``missed_cycles_max``-th consecutive missed cycle of a stream is a communication reflex
  (:meth:`CommandWatchdog.state_published` says so). A stream that simply stops is therefore a
  fault, as on the robot.

A stream starts with the first applied command and ends when the command times out, at a
reflex, a reset or a user stop (:meth:`CommandWatchdog.end_stream`).
"""
from collections import OrderedDict, deque
from dataclasses import dataclass

#: The franka_msgs/Errors flag of a communication reflex.
ERROR_COMMUNICATION = "communication_constraints_violation"
#: The verdict's kind for a command that answers an older state than the newest (FCI rules)
LATE_ANSWER = "late_answer"
#: libfranka's control_command_success_rate is over the last 100 cycles.
SUCCESS_WINDOW_CYCLES = 100


@dataclass
class WatchdogParams:
    """Attributes
    ----------
    fci_timing : bool
        The FCI's rules (see the module). Default False: every command is applied.
    missed_cycles_max : int
        With ``fci_timing``: the missed cycle in a row that stops the stream with a
        communication reflex (>= 1). Default 20 (libfranka.rst).
    stamp_memory : int
        How many published stamps are remembered to match commands to states. Default 1000.
    """

    fci_timing: bool = False
    missed_cycles_max: int = 20
    stamp_memory: int = 1000

    def __post_init__(self):
        if int(self.missed_cycles_max) < 1 or int(self.stamp_memory) < 1:
            raise ValueError("missed_cycles_max and stamp_memory must be >= 1, got "
                             f"{self.missed_cycles_max!r}, {self.stamp_memory!r}")
        self.missed_cycles_max = int(self.missed_cycles_max)
        self.stamp_memory = int(self.stamp_memory)


@dataclass(frozen=True)
class CommandVerdict:
    """What to do with an arriving command.

    ``accept``: apply it; ``state_time_s``: the simulated time of the state it answers (its age
    counts from there); ``kind``/``message``: why it is not applied (``stale_stamp``: refused;
    ``late_answer``: with the FCI's rules, it answers an older state than the newest, so its
    cycle is missed and the last command is reused; it still answers, for lockstep).
    """

    accept: bool
    state_time_s: float
    kind: str = ""
    message: str = ""


class CommandWatchdog:
    """Bookkeeping of one robot's command stream; see the module docstring."""

    def __init__(self, params=None):
        self.params = params or WatchdogParams()
        self._stamps = OrderedDict()   # stamp (ns) -> simulated time of that state (s)
        self._latest_stamp = None
        self._latest_state_s = 0.0
        self._window = deque(maxlen=SUCCESS_WINDOW_CYCLES)
        self._answered = False         # the newest state got a fresh command
        self.streaming = False
        self.missed_in_a_row = 0
        self.refused_stale_stamps = 0
        self.late_answers = 0
        self.communication_reflexes = 0

    def state_published(self, stamp_ns, sim_time_s):
        """A state with this stamp (ns; any clock) was published at ``sim_time_s``: the cycle
        before it is over. Returns the message of a communication reflex (the FCI's rules: the
        ``missed_cycles_max``-th missed cycle in a row), else None."""
        reflex = None
        if self.streaming:
            self._window.append(self._answered)
            self.missed_in_a_row = 0 if self._answered else self.missed_in_a_row + 1
            p = self.params
            if p.fci_timing and self.missed_in_a_row >= p.missed_cycles_max:
                self.communication_reflexes += 1
                reflex = (f"{self.missed_in_a_row} cycles in a row without a fresh command "
                          f"(the FCI stops at {p.missed_cycles_max}); success rate "
                          f"{self.success_rate:.0%} over the last {len(self._window)} cycles")
                self.end_stream()
        self._stamps[int(stamp_ns)] = float(sim_time_s)
        while len(self._stamps) > self.params.stamp_memory:
            self._stamps.popitem(last=False)
        self._answered = False
        self._latest_stamp = int(stamp_ns)
        self._latest_state_s = float(sim_time_s)
        return reflex

    @property
    def success_rate(self):
        """Share of the last :data:`SUCCESS_WINDOW_CYCLES` cycles that got a fresh command
        (1.0 before the window is full): libfranka's ``control_command_success_rate``."""
        if len(self._window) < self._window.maxlen:
            return 1.0
        return float(sum(self._window)) / len(self._window)

    def end_stream(self):
        """The stream ended (timeout, reflex, reset, user stop): the next command starts anew."""
        self.streaming = False
        self._window.clear()
        self._answered = False
        self.missed_in_a_row = 0

    def command_received(self, stamp_ns, now_s, stamp_age_s, max_age_s):
        """Judge an arriving command.

        :param stamp_ns: its header stamp (ns); 0 = none.
        :param now_s: simulated time now.
        :param stamp_age_s: the stamp's age on the caller's clock (used when the stamp is not a
            published state's), or None.
        :param max_age_s: older non-zero stamps are refused (the command timeout).
        """
        stamp_ns = int(stamp_ns)
        known = self._stamps.get(stamp_ns) if stamp_ns else None
        state_s = self._latest_state_s if known is None else known
        if not self.params.fci_timing:
            self.streaming = True
            self._answered = True
            return CommandVerdict(True, state_s)
        if stamp_ns:
            age = now_s - known if known is not None else stamp_age_s
            if age is not None and age > max_age_s:
                self.refused_stale_stamps += 1
                return CommandVerdict(False, state_s, kind="stale_stamp", message=(
                    f"its stamp is {age * 1e3:.1f} ms old, older than {max_age_s * 1e3:.1f} ms "
                    "(the command timeout)"))
            if known is not None and stamp_ns != self._latest_stamp:
                self.late_answers += 1
                return CommandVerdict(False, state_s, kind=LATE_ANSWER, message=(
                    f"it answers a state {(self._latest_state_s - known) * 1e3:.1f} ms older "
                    "than the newest: its cycle is missed and the last command reused"))
        self.streaming = True
        self._answered = True
        return CommandVerdict(True, state_s)
