"""The simulated Panda's controller box: what the real robot does between FCI and the motors.

Per 1 ms step, :class:`SimulatedRobot` decides the joint torques from the last command, the
command timeout, the hold and the reflexes, then shapes them as the drives would:

* TORQUE_MODE efforts are added to the robot's own gravity compensation (as on the real
  Panda: a client sending tau = J^T F with F = 0 holds still);
* before the first command and whenever commands stop for ``command_timeout_s`` (counted in
  simulated time from when a command was received), the arm holds the pose where the hold
  began with a stiff joint spring-damper;
* a joint position or velocity limit crossing is a reflex: the arm is braked and held where it
  is, ``robot_mode`` becomes REFLEX, the error flag is set and commands are ignored until
  :meth:`clear_reflex`;
* the total torque (gravity share included) is clipped to the Panda's limits and its rate to
  1000 Nm/s.

``lift_limits_unphysical=True`` switches off the torque clip, the rate limit and the reflexes:
this is not a Panda any more; it exists only to reproduce the thesis, which ran without them.

No ROS here; the physics backend is any object with the :class:`~panda_sim.pybullet_arm.PyBulletArm`
methods used below.
"""
from dataclasses import dataclass, field

import numpy as np

from panda_sim.joint_command import TORQUE_MODE, ParsedCommand
from panda_sim.panda_model import N_JOINTS, PANDA_LIMITS
from panda_sim.torque_shaping import shape_torque

ROBOT_MODE_OTHER, ROBOT_MODE_IDLE, ROBOT_MODE_MOVE = 0, 1, 2
ROBOT_MODE_GUIDING, ROBOT_MODE_REFLEX, ROBOT_MODE_USER_STOPPED = 3, 4, 5

#: Error flags this simulator sets (names of franka_msgs/Errors fields).
ERROR_JOINT_POSITION = "joint_position_limits_violation"
ERROR_JOINT_VELOCITY = "joint_velocity_violation"
ERROR_JOINT_REFLEX = "joint_reflex"


def _default_hold_stiffness():
    # franka_ros joint_impedance_example_controller's stiffness (Nm/rad)
    return np.array([600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0])


def _default_hold_damping():
    # critically damped-ish at 1 kHz for the Panda's joint inertias (Nm s/rad)
    return np.array([50.0, 50.0, 50.0, 40.0, 15.0, 10.0, 4.0])


@dataclass
class RobotParams:
    """Behaviour of the simulated controller box. Defaults are the real Panda's."""

    command_timeout_s: float = 0.2
    hold_stiffness_nmprad: np.ndarray = field(default_factory=_default_hold_stiffness)
    hold_damping_nmsprad: np.ndarray = field(default_factory=_default_hold_damping)
    lift_limits_unphysical: bool = False


@dataclass
class RobotStatus:
    """What the robot reports besides its joint state."""

    robot_mode: int = ROBOT_MODE_IDLE
    errors: set = field(default_factory=set)
    last_motion_errors: set = field(default_factory=set)
    tau_applied_nm: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    tau_commanded_nm: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    dtau_nmps: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    gravity_nm: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    q_d_rad: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    dq_d_radps: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    torque_saturated: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS, bool))
    commanding: bool = False


class SimulatedRobot:
    """Command handling, hold, reflexes and drive limits around a physics arm."""

    def __init__(self, arm, dt_s, params=None, limits=PANDA_LIMITS):
        self.arm = arm
        self.dt_s = float(dt_s)
        self.params = params or RobotParams()
        self.limits = limits
        self.status = RobotStatus()
        self._command = None
        self._command_received_s = -np.inf
        self._hold_q = None
        self.reset(arm.joint_state()[0])

    # -- inputs --------------------------------------------------------------------------
    def reset(self, q_rad):
        """Teleport to ``q_rad`` at rest, drop the command, clear reflexes, hold there."""
        q = np.asarray(q_rad, dtype=float)
        self.arm.reset(q)
        self._command = None
        self._command_received_s = -np.inf
        self._hold_q = q.copy()
        g = self.arm.gravity_nm(q)
        self.status = RobotStatus(tau_applied_nm=g.copy(), gravity_nm=g, q_d_rad=q.copy())

    def set_command(self, command: ParsedCommand, now_s):
        """Take a validated command, received at simulated time ``now_s``."""
        self._command = command
        self._command_received_s = float(now_s)

    def set_command_timeout(self, timeout_s):
        self.params.command_timeout_s = float(np.clip(timeout_s, 0.0, 1.0))

    def clear_reflex(self):
        """Error recovery: leave REFLEX, hold the current pose, wait for new commands."""
        if self.status.robot_mode != ROBOT_MODE_REFLEX:
            return False
        self.status.last_motion_errors = set(self.status.errors)
        self.status.errors = set()
        self.status.robot_mode = ROBOT_MODE_IDLE
        self._command = None
        self._hold_q = self.arm.joint_state()[0]
        return True

    def command_is_fresh(self, now_s):
        return (self._command is not None
                and now_s - self._command_received_s <= self.params.command_timeout_s)

    # -- one step ------------------------------------------------------------------------
    def compute_torques(self, now_s):
        """Decide and apply this step's joint torques; call before the physics step."""
        q, dq = self.arm.joint_state()
        g = self.arm.gravity_nm(q)
        st = self.status
        st.gravity_nm = g
        reflex = st.robot_mode == ROBOT_MODE_REFLEX
        if not reflex and self.command_is_fresh(now_s):
            user = self._command.effort if self._command.mode == TORQUE_MODE else np.zeros(N_JOINTS)
            st.tau_commanded_nm = user
            st.q_d_rad, st.dq_d_radps = q, dq
            st.robot_mode = ROBOT_MODE_MOVE
            st.commanding = True
            self._hold_q = None
            request = g + user
        else:
            if self._hold_q is None:
                self._hold_q = q.copy()
            if not reflex:
                st.robot_mode = ROBOT_MODE_IDLE
            st.commanding = False
            st.tau_commanded_nm = np.zeros(N_JOINTS)
            st.q_d_rad, st.dq_d_radps = self._hold_q, np.zeros(N_JOINTS)
            request = g + self.params.hold_stiffness_nmprad * (self._hold_q - q) \
                - self.params.hold_damping_nmsprad * dq
        if self.params.lift_limits_unphysical:
            tau, saturated = request, np.zeros(N_JOINTS, bool)
        else:
            tau, saturated = shape_torque(request, st.tau_applied_nm, self.limits.tau_max_nm,
                                          self.limits.dtau_max_nmps, self.dt_s)
        st.dtau_nmps = (tau - st.tau_applied_nm) / self.dt_s
        st.tau_applied_nm = tau
        st.torque_saturated = saturated
        self.arm.apply_joint_torques(tau)
        return tau

    def check_limits(self):
        """After the physics step: a limit crossing starts a reflex. Returns new errors."""
        if self.params.lift_limits_unphysical or self.status.robot_mode == ROBOT_MODE_REFLEX:
            return set()
        q, dq = self.arm.joint_state()
        errors = set()
        if np.any(q < self.limits.q_min_rad) or np.any(q > self.limits.q_max_rad):
            errors.add(ERROR_JOINT_POSITION)
        if np.any(np.abs(dq) > self.limits.dq_max_radps):
            errors.add(ERROR_JOINT_VELOCITY)
        if errors:
            errors.add(ERROR_JOINT_REFLEX)
            self.status.errors |= errors
            self.status.robot_mode = ROBOT_MODE_REFLEX
            self.status.commanding = False
            self._command = None
            self._hold_q = q.copy()  # brake: hold where the reflex fired
        return errors
