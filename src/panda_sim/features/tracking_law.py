"""The task-space tracking law the controller composition drives (no rospy).

Two laws turn a goal (or a reference the composition chooses) and the measured state into a
Cartesian wrench and joint torques:

* :class:`PdLaw`: the thesis's PD, :class:`~panda_sim.features.task_space_control.TaskSpaceController`,
  ``tau = J^T (P e - D v)``; posture torques through the kinematic null-space projector.
* :class:`OperationalSpaceLaw`: the tuned profile's
  :class:`~panda_sim.features.operational_space_control.OperationalSpaceController`, ``tau = J^T Lambda
  a_cmd + c``, step goals shaped, path points tracked with their feed-forward; posture torques
  through the dynamically consistent null space of the last cycle.

:func:`tracking_law_type` chooses one from the configuration (``profile`` tuned, or the
admittance, which always tracks its reference with the operational-space law); the class
carries what depends on the law before a controller exists (its name, the damping terms of
the period check, the rate it is designed for, whether the path check's contour prediction
models it), an instance is the law of one run.

Every operation raises ``ValueError`` on a malformed or non-finite measurement, with nothing
changed.
"""
import math
from abc import ABC, abstractmethod

import numpy as np

from panda_sim.features.operational_space_control import OperationalSpaceController
from panda_sim.features.task_space_control import TaskSpaceController, pd_wrench, pose_error
from panda_sim.model.operational_space import null_space_projector
from panda_sim.model.pose_math import pose_from_transform
from panda_sim.model.validation import all_finite


class TrackingLaw(ABC):
    """A task-space tracking law: a goal pose, the wrench towards it, the joint torques.

    :param config: :class:`~panda_sim.features.controller.controller_config.ControllerConfig`.
    :param tuning: :class:`~panda_sim.features.controller.controller_config.Tuning` (the law's gains).
    :param workspace: the workspace guard its goals and wrenches pass through, or None.
    """

    #: short name (the marker's mode text)
    name = ""
    #: the profile it stands for (the node's start-up line)
    description = ""
    #: does the path check's contour-error prediction (the PD's linear model) describe it?
    checks_path_tracking = True

    @classmethod
    def damping_terms(cls, tuning):
        """The law's velocity dampings acting through the arm's mass, ``{name: N s/m}``
        (the control period's stability check)."""
        return {}

    @classmethod
    def rate_warning(cls, rate_hz):
        """Why ``rate_hz`` is too slow for the law (a message), or None."""
        return None

    @classmethod
    def plant_note(cls, plant):
        """What to expect from the law on the simulator's ``plant`` (one sentence), or None."""
        return None

    def __init__(self, config, tuning, workspace=None):
        self.config = config
        self.tuning = tuning
        self.workspace = workspace
        self.controller = None
        self._goal_orientation_quat = None

    # -- goal and parameters --------------------------------------------------------------------
    def restart(self, position_m, orientation_quat):
        """A fresh controller (with the current tuning and workspace) holding this goal."""
        self.controller = self._make_controller()
        self.set_goal(position_m, orientation_quat)

    @abstractmethod
    def _make_controller(self):
        """The library controller of a new run."""

    def set_goal(self, position_m, orientation_quat):
        """The goal pose (through the workspace and the reach check).

        :raises ValueError: a refused goal; the previous goal stays in place.
        """
        self.controller.set_goal(position_m, orientation_quat)
        self._goal_orientation_quat = orientation_quat

    @property
    def goal_position_m(self):
        return self.controller.goal_position_m

    @property
    def last_wrench_6(self):
        """The wrench of the last :meth:`torques` call (workspace-corrected)."""
        return self.controller.last_wrench_6

    def set_tuning(self, tuning):
        """Use the gains of a validated :class:`Tuning`."""
        self.controller.set_gains(self._gains(tuning))
        self.tuning = tuning

    @staticmethod
    @abstractmethod
    def _gains(tuning):
        """The law's gains in ``tuning``."""

    def set_workspace(self, workspace):
        """Replace the workspace guard (the goal is re-filtered through it)."""
        self.workspace = workspace
        self.controller.set_workspace(workspace)

    # -- the cycle -------------------------------------------------------------------------------
    @abstractmethod
    def torques(self, snapshot, time_s, feedforward=None):
        """Joint torques (7,) towards the goal, the workspace correction included.

        :param snapshot: ``T_base_ee`` (4x4), ``twist`` (6,), ``jacobian`` (6x7) and, for the
            operational-space law, ``mass_matrix`` (7x7) and ``coriolis_nm`` (7,).
        :param feedforward: ``(velocity (3,), acceleration (3,))`` of a trajectory point
            (the goal moves along a path), or None.
        """

    @abstractmethod
    def wrench(self, snapshot, time_s, reference_m=None, feedforward=None):
        """The wrench (6,) towards ``reference_m`` (m, base frame; None: the goal position)
        with the goal's orientation, no workspace correction (the composition applies it)."""

    def bias_torques(self, snapshot):
        """Joint torques the law adds to ``J^T F`` (7,), or None."""
        return None

    def hold_arm_state(self, snapshot, time_s):
        """Another law commands the arm this cycle: continue from its state afterwards."""

    def settled_on(self, position_m):
        """Is the law's own reference at rest on ``position_m`` (a path may start)?"""
        return True

    @abstractmethod
    def null_space_projector(self, time_s, jacobian_6x7):
        """The projector of the posture torques (7x7), or None (no posture torques now)."""


class PdLaw(TrackingLaw):
    """The thesis's task-space PD (``profile`` thesis)."""

    name = "PD"
    description = "thesis (PD)"
    checks_path_tracking = True
    #: how long a null-space projector is reused (the Jacobian changes little meanwhile)
    PROJECTOR_REFRESH_S = 0.01

    @classmethod
    def damping_terms(cls, tuning):
        return {"d_pos": tuning.gains.d_pos}

    @classmethod
    def plant_note(cls, plant):
        if plant != "realistic":
            return None
        return ("on the realistic plant the thesis's PD (no integral term) rests where its "
                "spring no longer beats the drives' static friction and the model's gravity "
                "error: 3-10 cm short of a resting goal 10 cm away, and a path starts from "
                "where the arm settled, well off it (docs/plants.md); profile:=tuned reaches "
                "goals within a millimetre and follows the path")

    def __init__(self, config, tuning, workspace=None):
        super().__init__(config, tuning, workspace)
        self._projector = None
        self._projector_s = -math.inf

    def _make_controller(self):
        return TaskSpaceController(self.tuning.gains, workspace=self.workspace)

    @staticmethod
    def _gains(tuning):
        return tuning.gains

    def torques(self, snapshot, time_s, feedforward=None):
        return self.controller.torques(snapshot.T_base_ee, snapshot.twist, snapshot.jacobian)

    def wrench(self, snapshot, time_s, reference_m=None, feedforward=None):
        pose = pose_from_transform(snapshot.T_base_ee)
        twist = np.asarray(snapshot.twist, dtype=float).reshape(-1)
        reference = self.controller.goal_position_m if reference_m is None else reference_m
        error = pose_error(pose.position_m, pose.orientation_quat, reference,
                           self._goal_orientation_quat)
        return pd_wrench(error, twist, self.tuning.gains)

    def null_space_projector(self, time_s, jacobian_6x7):
        """The kinematic projector, recomputed every :attr:`PROJECTOR_REFRESH_S`."""
        if not (0.0 <= time_s - self._projector_s < self.PROJECTOR_REFRESH_S):
            self._projector = null_space_projector(jacobian_6x7)
            self._projector_s = time_s
        return self._projector


class OperationalSpaceLaw(TrackingLaw):
    """The tuned profile's operational-space law (``profile`` tuned, and the admittance)."""

    name = "OSC"
    description = "tuned (OSC)"
    #: the path is tracked with its velocity and acceleration fed forward, which the PD
    #: prediction does not model: the path check checks the limits only
    checks_path_tracking = False
    #: below this rate the zero-order hold costs noticeable phase margin (designed for 1 kHz)
    MIN_RATE_HZ = 500.0

    @classmethod
    def damping_terms(cls, tuning):
        return {}  # its damping is per unit mass: Kd dt < 2 holds at any mass

    @classmethod
    def rate_warning(cls, rate_hz):
        if 0.0 < rate_hz < cls.MIN_RATE_HZ:
            return (f"the tuned profile (OSC, omega_n = sqrt(Kp)) is designed for 1 kHz; at "
                    f"~rate_hz {rate_hz:g} the zero-order hold costs phase margin and stiffness")
        return None

    def _make_controller(self):
        return OperationalSpaceController(self.tuning.osc, workspace=self.workspace,
                                          limits=self.config.reference_limits)

    @staticmethod
    def _gains(tuning):
        return tuning.osc

    def torques(self, snapshot, time_s, feedforward=None):
        v_ff, a_ff = (None, None) if feedforward is None else feedforward
        return self.controller.torques(snapshot.T_base_ee, snapshot.twist, snapshot.jacobian,
                                       snapshot.mass_matrix, coriolis_torques(snapshot),
                                       time_s=time_s, velocity_ff_3=v_ff,
                                       acceleration_ff_3=a_ff)

    def wrench(self, snapshot, time_s, reference_m=None, feedforward=None):
        v_ff, a_ff = (None, None) if feedforward is None else feedforward
        twist = np.asarray(snapshot.twist, dtype=float).reshape(-1)
        reference = None if reference_m is None else (reference_m, None)
        return self.controller.wrench(time_s, snapshot.T_base_ee, twist, snapshot.jacobian,
                                      snapshot.mass_matrix, reference=reference,
                                      velocity_ff_3=v_ff, acceleration_ff_3=a_ff)

    def bias_torques(self, snapshot):
        """The Coriolis compensation ``c(q, dq)``."""
        return coriolis_torques(snapshot)

    def hold_arm_state(self, snapshot, time_s):
        """The shaper continues from the arm's pose and velocity (a bumpless return)."""
        twist = np.asarray(snapshot.twist, dtype=float).reshape(-1)
        self.controller.hold_arm_state(snapshot.T_base_ee, twist, time_s)

    def settled_on(self, position_m):
        return self.controller.shaper_at(position_m)

    def null_space_projector(self, time_s, jacobian_6x7):
        """Dynamically consistent, from the last cycle's J and M (None before one)."""
        return self.controller.null_space_projector()


def tracking_law_type(config):
    """The law class of a configuration: :class:`OperationalSpaceLaw` for the tuned profile
    and the admittance, :class:`PdLaw` otherwise."""
    return OperationalSpaceLaw if config.uses_osc else PdLaw


def coriolis_torques(snapshot):
    """The state's Coriolis/centrifugal torques (7,), zeros if it carries none."""
    c = getattr(snapshot, "coriolis_nm", None)
    if c is None:
        return np.zeros(7)
    c = np.asarray(c, dtype=float).reshape(-1)
    if c.shape != (7,) or not all_finite(c):
        raise ValueError(f"coriolis must be 7 finite numbers, got {c.tolist()}")
    return c


__all__ = ["TrackingLaw", "PdLaw", "OperationalSpaceLaw", "tracking_law_type",
           "coriolis_torques"]
