"""The simulated world without ROS: arms (plant, model, controller box, force estimator) and
one physics step.

:class:`SimulatedArm` is one Panda as the simulator runs it: the PyBullet arm (the plant), the
robot's model of it (:class:`~panda_sim.model.dynamics.PandaDynamics`), its controller box
(:class:`~panda_sim.sim.simulated_robot.SimulatedRobot`), its command watchdog
(:class:`~panda_sim.sim.command_watchdog.CommandWatchdog`: :meth:`SimulatedArm.take_command` is
the whole decision on an arriving command), its force estimator and its hand
(:class:`~panda_sim.sim.gripper.Gripper`). :class:`SimWorld` steps them all: per step, each arm
decides its torques and updates its estimate from the state observed after the previous step
(read once, model evaluated once), its gripper advances its command and drives the fingers,
Gazebo-style body wrenches are applied, PyBullet steps, and each arm observes its new state and
checks its limits.

The desired end-effector pose of the published state (RobotState's ``O_T_EE_d``,
:attr:`SimulatedArm.T_base_ee_d`) is the robot's model's forward kinematics of the joint
positions the step's command asks for (``RobotStatus.q_ee_d_rad``), evaluated when a state
asks for it and only when those positions changed: once per POSITION or IMPEDANCE command,
once per hold, once per published state while a trajectory or a velocity is followed; in
TORQUE_MODE it is the measured pose, with no kinematics of its own.

The simulator node (:mod:`panda_sim.ros.simulator_node`) wires this to ROS; benchmarks and
tests run it in-process.
"""
from dataclasses import dataclass, field

import numpy as np

from panda_sim.model import robot_modes
from panda_sim.sim.command_watchdog import ERROR_COMMUNICATION, CommandVerdict, CommandWatchdog
from panda_sim.sim.contact_monitor import contact_flags
from panda_sim.model.dynamics import PandaDynamics
from panda_sim.sim.external_force_estimator import ExternalForceEstimator
from panda_sim.sim.gripper import Gripper
from panda_sim.sim.joint_sensors import JointSensors
from panda_sim.sim.pybullet_arm import PyBulletWorld
from panda_sim.sim.simulated_robot import SimulatedRobot


@dataclass
class StepEvents:
    """What one arm's step produced besides its torques, for the caller to report.

    ``reflex_errors``: new errors of a limit crossing found after the step;
    ``collision_errors``: new errors of a collision reflex (estimate beyond the collision
    thresholds, with ``collision_reflex`` on); ``estimator_error``: why the estimator refused
    the sample ("" if it did not).
    """

    reflex_errors: set = field(default_factory=set)
    collision_errors: set = field(default_factory=set)
    estimator_error: str = ""


class SimulatedArm:
    """One simulated Panda: plant, model, controller box, estimator.

    :param arm: the plant (a :class:`~panda_sim.sim.pybullet_arm.PyBulletArm`).
    :param dt_s: the physics step.
    :param robot_params: :class:`~panda_sim.sim.simulated_robot.RobotParams`.
    :param estimator_params: :class:`~panda_sim.sim.external_force_estimator.EstimatorParams`.
    :param contact_thresholds: :class:`~panda_sim.sim.contact_monitor.ContactThresholds`.
    :param model: the robot's model of the arm (default: the identified Panda).
    :param sensors: what the robot measures of the joints (a
        :class:`~panda_sim.sim.joint_sensors.JointSensors`; default exact).
    :param gripper_params: :class:`~panda_sim.sim.gripper.GripperParams` (default the Franka Hand).
    :param watchdog_params: :class:`~panda_sim.sim.command_watchdog.WatchdogParams`.
    """

    def __init__(self, arm, dt_s, robot_params, estimator_params, contact_thresholds,
                 model=None, sensors=None, gripper_params=None, watchdog_params=None):
        self.arm = arm
        self.sensors = sensors or JointSensors()
        self.model = model or PandaDynamics(ee_tcp=arm.ee_tcp)
        self.robot = SimulatedRobot(arm, dt_s, robot_params, model=self.model)
        #: the command stream: which state a command answers, old stamps, the success rate
        self.watchdog = CommandWatchdog(watchdog_params)
        # the external force as a real Panda knows it: estimated from joint signals with the
        # robot's model, never read back from the applied wrench
        self.estimator = ExternalForceEstimator(estimator_params)
        self.estimate = self.estimator.output
        self.contact_thresholds = contact_thresholds
        self._contact = None
        self.applied_wrench_o = np.zeros(6)  # ground truth, about the EE point, base frame
        lumped = arm.lumped_bodies()
        #: ``{link: body}`` as Gazebo lumps links joined by fixed joints
        self.lumped = lumped
        self.body_links = {b: [arm.link_ids[n] for n, bb in lumped.items() if bb == b]
                           for b in set(lumped.values())}
        self.terms = None
        self._ee_d_key = None   # the joint positions (bytes) the desired EE pose is of
        self._ee_d = None
        self.observe()
        #: the hand: its command, advanced every step from the fingers' measured width
        self.gripper = Gripper(gripper_params, width_m=arm.finger_width_m)
        self._drive_fingers(0.0)

    def reset(self, q_rad):
        """Teleport to ``q_rad`` at rest and hold there; the estimator starts over."""
        self.robot.reset(q_rad)
        self.sensors.reset()
        self.estimator.reset()
        self.estimate = self.estimator.output
        self._contact = None
        self.observe()

    def take_command(self, command, now_s, stamp_ns=0, stamp_age_s=None):
        """An arriving :class:`~panda_sim.sim.joint_command.ParsedCommand`, received at simulated
        time ``now_s``: judged by the watchdog (unless the arm is stopped), then taken by the
        controller box, answering the state the watchdog matched it to.

        :param stamp_ns: its header stamp (ns); 0 = none.
        :param stamp_age_s: the stamp's age on the caller's clock, or None.
        :returns: ``(verdict, reflex)``: the
            :class:`~panda_sim.sim.command_watchdog.CommandVerdict` (not ``accept``: not applied,
            the arm keeps doing what it did; of kind ``late_answer`` it still answers its state)
            and the errors of a reflex this command set off (a torque discontinuity), "" if none.
        :raises ValueError: a command missing an array its mode needs (``set_command``).
        """
        robot = self.robot
        verdict = CommandVerdict(True, now_s)
        state_s = None
        if robot.status.robot_mode not in robot_modes.STOPPED:
            verdict = self.watchdog.command_received(stamp_ns, now_s, stamp_age_s,
                                                     robot.params.command_timeout_s)
            if not verdict.accept:
                return verdict, ""
            state_s = verdict.state_time_s
        taken = robot.set_command(command, now_s, state_time_s=state_s)
        if not taken and robot.status.robot_mode == robot_modes.REFLEX:
            return verdict, ", ".join(sorted(robot.status.errors))
        return verdict, ""

    def state_published(self, stamp_ns, now_s):
        """A state of this arm with this stamp (ns) was published at simulated time ``now_s``:
        the watchdog's stream ends once the arm is stopped or its command timed out. Returns
        why the watchdog stopped the arm (a communication reflex, now set off), "" if it did
        not."""
        robot = self.robot
        if robot.status.robot_mode in robot_modes.STOPPED or not robot.command_is_fresh(now_s):
            self.watchdog.end_stream()
        reflex = self.watchdog.state_published(stamp_ns, now_s)
        if reflex and robot.trigger_reflex({ERROR_COMMUNICATION}):
            return reflex
        return ""

    def observe(self):
        """Read the state the last physics step left (once) as the joint sensors measure it,
        evaluate the model there (once) and check the limits on it; returns the new reflex
        errors. The terms serve the next step's torques and estimate and the state published
        now."""
        q, dq = self.sensors.measure(*self.arm.joint_state())
        self.terms = self.model.evaluate(q, dq)
        return self.robot.check_limits(q, dq)

    @property
    def T_base_ee_d(self):
        """The desired EE pose in O (4x4) of the state :meth:`observe` left: the model's
        forward kinematics of ``robot.status.q_ee_d_rad`` (recomputed only when those change),
        or the measured pose (``terms.T_base_ee``) when the command is a torque. Not to be
        modified."""
        q = self.robot.status.q_ee_d_rad
        if q is None:
            return self.terms.T_base_ee
        key = q.tobytes()
        if key != self._ee_d_key:
            self._ee_d = self.model.T_base_ee(q)
            self._ee_d_key = key
        return self._ee_d

    def set_load(self, mass_kg, com_flange_m, inertia_kgm2):
        """Tell the robot's model (its gravity compensation, its joint controllers and the
        force estimator's model) of a payload at the flange, replacing the last one; the
        plant keeps what it carries. Takes effect from the next state observed."""
        models = {id(self.model): self.model, id(self.estimator.model): self.estimator.model}
        for model in models.values():
            model.set_load(mass_kg, com_flange_m, inertia_kgm2)

    def set_contact_thresholds(self, thresholds):
        """Use these (validated) :class:`~panda_sim.sim.contact_monitor.ContactThresholds`
        from now on: the flags of the current estimate are judged against them at once."""
        self.contact_thresholds = thresholds
        self._contact = None

    @property
    def contact(self):
        """Contact and collision flags of the current estimate (computed when asked for,
        unless the collision reflex already needed them this step)."""
        if self._contact is None:
            self._contact = contact_flags(self.estimate.tau_ext_filtered_nm,
                                          self.estimate.wrench_k, self.contact_thresholds)
        return self._contact

    def act(self, now_s, wrenches=None, events=None):
        """This step's torques and estimate from the observed state, then the body wrenches
        ``{body: (force_n, torque_nm)}`` (world frame) for the coming physics step."""
        events = events or StepEvents()
        t = self.terms
        self.robot.compute_torques(now_s, t)
        try:
            self.estimate = self.estimator.update(t.q_rad, t.dq_radps,
                                                  self.robot.status.tau_measured_nm, terms=t)
        except ValueError as e:
            events.estimator_error = str(e)
        self._contact = None
        if self.contact_thresholds.collision_reflex and self.contact.collision:
            errors = set()
            if self.contact.cartesian_collision.any():
                errors.add("cartesian_reflex")
            if self.contact.joint_collision.any():
                errors.add("joint_reflex")
            events.collision_errors = set(self.robot.trigger_reflex(errors))
        if self.gripper.needs_update:
            self._drive_fingers(now_s)
        self._apply_wrenches(wrenches)
        return events

    def _drive_fingers(self, now_s):
        drive = self.gripper.update(now_s, self.arm.finger_width_m, self.arm.finger_width_rate_mps)
        if drive is not None:
            self.arm.drive_fingers(drive.width_m, drive.width_rate_mps, drive.force_n)

    def _apply_wrenches(self, wrenches):
        truth = np.zeros(6)
        if wrenches:
            p_ee = self.terms.T_base_ee[:3, 3] + self.arm.base_position_m
            for body, (force, torque) in wrenches.items():
                com = self.arm.apply_body_wrench(self.arm.link_ids[body], self.body_links[body],
                                                 force, torque)
                truth[:3] += force
                truth[3:] += torque + np.cross(com - p_ee, force)
        self.applied_wrench_o = truth


class SimWorld:
    """A PyBullet world of :class:`SimulatedArm` s, stepped together.

    :param dt_s: the physics step (s).
    :param gui: PyBullet's GUI window.
    """

    def __init__(self, dt_s, gui=False):
        self.dt_s = float(dt_s)
        self.physics = PyBulletWorld(time_step_s=self.dt_s, gui=gui)
        self.arms = []
        #: ``(Box, body id)`` of each obstacle (:mod:`panda_sim.sim.obstacles`)
        self.obstacles = []
        self.step_count = 0

    @property
    def sim_time_s(self):
        return self.step_count * self.dt_s

    def add_arm(self, robot_params, estimator_params, contact_thresholds, model=None,
                sensors=None, gripper_params=None, watchdog_params=None, **arm_kwargs):
        """A new arm (``arm_kwargs`` go to :class:`~panda_sim.sim.pybullet_arm.PyBulletArm`)."""
        arm = SimulatedArm(self.physics.add_arm(**arm_kwargs), self.dt_s, robot_params,
                           estimator_params, contact_thresholds, model=model, sensors=sensors,
                           gripper_params=gripper_params, watchdog_params=watchdog_params)
        self.arms.append(arm)
        return arm

    def add_obstacle(self, box):
        """An obstacle (a :class:`~panda_sim.sim.obstacles.Box`) in the world; its body id."""
        body = self.physics.add_box(box.position_m, box.size_m, box.orientation_xyzw,
                                    box.mass_kg, box.friction)
        self.obstacles.append((box, body))
        return body

    def obstacle_poses(self):
        """``(position_m, orientation_xyzw)`` of each dynamic obstacle now, None for a static
        one (it stays where it was put)."""
        return [self.physics.body_pose(body) if box.dynamic else None
                for box, body in self.obstacles]

    def step(self, wrenches=None):
        """One physics step of every arm; ``wrenches`` maps an arm to its body wrenches.
        Returns one :class:`StepEvents` per arm, in order."""
        now = self.sim_time_s
        events = [a.act(now, wrenches.get(a) if wrenches else None) for a in self.arms]
        self.physics.step()
        self.step_count += 1
        for a, ev in zip(self.arms, events):
            ev.reflex_errors = a.observe()
        return events

    def close(self):
        for a in self.arms:
            a.estimator.close()
        self.physics.close()
