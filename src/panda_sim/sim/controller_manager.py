"""Which controllers a panda_simulator-style controller manager reports, and what a switch does.

panda_sim has one controller box (:mod:`panda_sim.sim.simulated_robot`) whose command mode decides
the motion; the controller manager at ``/controller_manager/`` only reports it the way
panda_simulator does:

* ``joint_state_controller`` running and ``effort_joint_gravity_controller`` stopped, always
  (their states cannot be switched);
* exactly one motion controller running, or none after a switch stopped it:
  the latest of two kinds of event decides which.

  - A command (a JointCommand, or a trajectory goal, which counts as POSITION_MODE): while it
    is fresh, the controller of its mode (POSITION and IMPEDANCE -> position, TORQUE ->
    torque, VELOCITY -> velocity); once it timed out, the default controller.
  - A switch: stopping the running motion controller leaves none running (the caller then
    holds the arm) until the next start or command; starting one makes it the running one.

  Before any event the default controller runs.

No ROS here: :class:`ControllerBook` works on names, modes and simulated seconds.
"""
from dataclasses import dataclass

from panda_sim.sim.joint_command import IMPEDANCE_MODE, POSITION_MODE, TORQUE_MODE, VELOCITY_MODE

RUNNING, STOPPED = "running", "stopped"
#: the ``strictness`` values of controller_manager_msgs/SwitchController
BEST_EFFORT, STRICT = 1, 2
#: panda_simulator's ``/controllers_config`` values, used when that parameter is absent
DEFAULT_CONTROLLERS_CONFIG = {
    "position_controller": "panda_simulator/position_joint_position_controller",
    "torque_controller": "panda_simulator/effort_joint_torque_controller",
    "velocity_controller": "panda_simulator/velocity_joint_velocity_controller",
    "default_controller": "panda_simulator/position_joint_position_controller",
}
JOINT_STATE_CONTROLLER = "panda_simulator/joint_state_controller"
GRAVITY_CONTROLLER = "panda_simulator/effort_joint_gravity_controller"


@dataclass(frozen=True)
class ControllerInfo:
    """One controller as list_controllers reports it."""

    name: str
    state: str
    type: str
    hardware_interface: str
    resources: tuple


class ControllerBook:
    """The controller manager's bookkeeping for one arm.

    :param config: ``/controllers_config`` (position/torque/velocity/default controller names);
        missing keys take panda_simulator's.
    :param joint_names: the joints the motion controllers claim.
    """

    def __init__(self, config=None, joint_names=()):
        cfg = dict(DEFAULT_CONTROLLERS_CONFIG)
        cfg.update({k: v for k, v in (config or {}).items() if k in cfg and isinstance(v, str)})
        self.by_mode = {POSITION_MODE: cfg["position_controller"],
                        IMPEDANCE_MODE: cfg["position_controller"],
                        TORQUE_MODE: cfg["torque_controller"],
                        VELOCITY_MODE: cfg["velocity_controller"]}
        self.default = cfg["default_controller"]
        joints = tuple(joint_names)
        #: name -> (type, hardware interface, claimed joints)
        self.known = {
            cfg["position_controller"]: ("position_controllers/JointPositionController",
                                         "hardware_interface::PositionJointInterface", joints),
            cfg["torque_controller"]: ("effort_controllers/JointEffortController",
                                       "hardware_interface::EffortJointInterface", joints),
            cfg["velocity_controller"]: ("velocity_controllers/JointVelocityController",
                                         "hardware_interface::VelocityJointInterface", joints),
            JOINT_STATE_CONTROLLER: ("joint_state_controller/JointStateController",
                                     "hardware_interface::JointStateInterface", ()),
            GRAVITY_CONTROLLER: ("effort_controllers/JointEffortController",
                                 "hardware_interface::EffortJointInterface", joints),
        }
        self.known.setdefault(self.default, self.known[cfg["position_controller"]])
        self.motion = set(self.by_mode.values()) | {self.default}
        self.loaded = set(self.known)
        self._switch = None   # (simulated time, started name or None for "stopped")
        self.exclusive = {}   # name -> mode: controllers that run only while started
        self._stopped_mode = None   # the mode of the exclusive controller a switch stopped

    def add_exclusive(self, name, ctype, mode):
        """Report ``mode``'s commands as the controller ``name`` (of type ``ctype``), which,
        as a ros_control controller does, runs only while started: once a switch stopped it,
        commands of ``mode`` are refused (:meth:`accepts`) until a switch starts one."""
        self.by_mode[mode] = name
        self.known[name] = (ctype, "hardware_interface::EffortJointInterface",
                            self.known[self.default][2])
        self.motion.add(name)
        self.loaded.add(name)
        self.exclusive[name] = mode

    def accepts(self, command_mode):
        """May a command of this mode drive the arm (no exclusive controller of it stopped)?"""
        return self._stopped_mode is None or command_mode != self._stopped_mode

    # -- queries ---------------------------------------------------------------------------
    def running_motion(self, command_mode, command_received_s, command_fresh):
        """The running motion controller's name, or None.

        :param command_mode: the mode of the arm's last command (None: none since the start or
            since the arm dropped it); a trajectory goal is POSITION_MODE.
        :param command_received_s: when it was received (simulated s).
        :param command_fresh: whether it is still being executed (not timed out).
        """
        command_latest = command_mode is not None and (
            self._switch is None or command_received_s > self._switch[0])
        if command_latest:
            return self.by_mode.get(command_mode, self.default) if command_fresh \
                else self.default
        if self._switch is not None:
            return self._switch[1]
        return self.default

    def controllers(self, running_motion):
        """Every loaded controller (sorted by name) given the running motion controller."""
        out = []
        for name in sorted(self.loaded):
            ctype, interface, joints = self.known[name]
            running = name == JOINT_STATE_CONTROLLER or name == running_motion
            out.append(ControllerInfo(name, RUNNING if running else STOPPED, ctype, interface,
                                      joints))
        return out

    @property
    def types(self):
        """(types, base classes) for list_controller_types."""
        types = sorted({t for t, _, _ in self.known.values()})
        return types, ["controller_interface::ControllerBase"] * len(types)

    # -- changes ---------------------------------------------------------------------------
    def load(self, name):
        """Load a known controller (loading a loaded one succeeds). Returns ok."""
        if name not in self.known:
            return False
        self.loaded.add(name)
        return True

    def unload(self, name, running_motion):
        """Unload a loaded, stopped controller. Returns ok."""
        if name not in self.loaded or name == JOINT_STATE_CONTROLLER or name == running_motion:
            return False
        self.loaded.discard(name)
        return True

    def switch(self, start, stop, strictness, running_motion, now_s):
        """Stop then start controllers at simulated time ``now_s``.

        Only motion controllers can be switched; at most one can be started. With STRICT any
        name that cannot be stopped (not the running motion controller) or started (not
        loaded, not a motion controller) fails the whole switch and changes nothing; with BEST_EFFORT (or any other
        value) those names are skipped. Returns (ok, hold): ``hold`` is True when the running
        motion controller was stopped and none started (the caller holds the arm).
        """
        start = [n for n in start if n]
        stop = [n for n in stop if n]
        strict = strictness == STRICT
        bad_stop = [n for n in stop if n != running_motion]
        bad_start = [n for n in start if n not in self.loaded or n not in self.motion]
        motion_starts = [n for n in start if n not in bad_start]
        if len(set(motion_starts)) > 1:
            bad_start += motion_starts[1:]
            motion_starts = motion_starts[:1]
        if strict and (bad_stop or bad_start):
            return False, False
        stops_running = running_motion is not None and running_motion in stop
        if motion_starts:
            self._switch = (float(now_s), motion_starts[0])
            self._stopped_mode = None
            return True, False
        if stops_running:
            self._switch = (float(now_s), None)
            self._stopped_mode = self.exclusive.get(running_motion)
            return True, True
        return True, False
