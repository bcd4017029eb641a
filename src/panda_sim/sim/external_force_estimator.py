"""The external wrench as a real Panda estimates it: from joint torques, with its own model.

A real Panda has no force sensor at the flange. It measures q, dq and the link-side joint
torques tau_J, runs a momentum observer (:mod:`panda_sim.sim.momentum_observer`) on its dynamic
model to get the external joint torques, and maps them to a wrench at the end effector with
the pseudo-inverse of J^T. :class:`ExternalForceEstimator` does the same and nothing more: it
never reads the force a simulator applies, only ``update(q, dq, tau_measured)``.

Model and model error
    The estimator uses the robot's model (a :class:`~panda_sim.model.dynamics.PandaDynamics`
    of ``inertials``) for M(q), g(q), C(q, dq) dq, C(q, dq)^T dq and J(q): the terms the robot
    already evaluated for this step (``update(..., terms=...)``) when it has no model error of
    its own. ``mass_error_fraction`` scales each link's mass (and its inertia, so the density
    changes uniformly; centres of mass stay) on a copy of that model, evaluated separately, so
    that the estimate sees an extra model error on top of the robot's.

Wrench
    F = pinv(J^T) tau_ext at the EE point (6-vector: force N, then moment Nm), in the base
    frame O (``wrench_o``, franka's ``O_F_ext_hat_K``) and in K (``wrench_k``,
    ``K_F_ext_hat_K``). K is the EE frame (EE_T_K = identity): ``wrench_k`` is ``wrench_o``
    with force and moment rotated by R_O_K^T. It is computed from the *filtered* external
    torque, the robot's published estimate. Near singularities the pseudo-inverse is damped
    (:func:`wrench_from_joint_torques`). Torques in the null space of J^T (joint 7 redundancy)
    are not a wrench at the EE and are dropped by the pseudo-inverse.

    A force applied elsewhere than the EE point, e.g. at the link7 centre of mass c (where
    Gazebo applies a body wrench), gives tau_ext = J_c^T F, and J_c^T F = J_ee^T [F; (c - p) x F]:
    the estimate shows the same force F but the moment (c - p) x F of that force about the EE
    point p. The estimate is always the equivalent wrench *at the EE point*.

Sign (``force_sign``)
    One of :mod:`panda_sim.model.force_sign`'s conventions (default environment on robot,
    panda_simulator's). The sign applies to every output (joint torques and wrenches), so
    tau_ext = J^T wrench holds in both conventions.

Cost
    With shared terms: the observer's few vector operations, a Cholesky test and a 6x6 solve
    (an SVD near singularities) per step; with a model error, one model evaluation more.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from panda_sim.model.dynamics import PandaDynamics, scaled_inertials
from panda_sim.model.force_sign import ENVIRONMENT_ON_ROBOT, FORCE_SIGNS
from panda_sim.model.linear_algebra import is_positive_definite, solve_spd
from panda_sim.sim.momentum_observer import MomentumObserver, MomentumObserverParams
from panda_sim.model.panda_model import IDENTIFIED_INERTIALS, N_JOINTS

MASS_ERROR_PATTERNS = ("alternating", "uniform", "random")

#: Default damped-least-squares settings (see :func:`wrench_from_joint_torques`). The Panda's
#: EE Jacobian has a smallest singular value of about 0.22 at the neutral pose and about 0.04
#: with the elbow stretched to its limit.
DEFAULT_SINGULAR_VALUE_THRESHOLD = 0.05
DEFAULT_MAX_DAMPING = 0.05


# -- wrench mapping (pure numpy) ---------------------------------------------------------
def wrench_from_joint_torques(jacobian, tau_nm,
                              singular_value_threshold=DEFAULT_SINGULAR_VALUE_THRESHOLD,
                              max_damping=DEFAULT_MAX_DAMPING):
    """The wrench at the Jacobian's point that explains ``tau_nm``: pinv(J^T) tau, damped.

    With J = U S V^T, pinv(J^T) = U S^-1 V^T. Damped least squares (Nakamura; Maciejewski and
    Klein's variable damping) replaces 1/s_i by s_i / (s_i^2 + lambda^2), with lambda = 0 while
    the smallest singular value s_min >= ``singular_value_threshold`` (the exact pseudo-inverse)
    and lambda^2 = (1 - (s_min / threshold)^2) max_damping^2 below it: continuous at the
    threshold, and bounded by 1 / (2 lambda) at a singularity instead of diverging. The
    singular values mix units (m for the linear rows, 1 for the angular ones), and so does the
    threshold.

    Parameters
    ----------
    jacobian : (6, n) array
        Geometric Jacobian (linear rows, then angular) of the point, in some frame.
    tau_nm : (n,) array
        Joint torques (Nm).
    singular_value_threshold, max_damping : float
        DLS settings, >= 0; a threshold of 0 turns damping off (the pseudo-inverse, with
        singular directions dropped).

    Returns
    -------
    ndarray of 6
        Force (N) then moment (Nm) at the point, in the Jacobian's frame.
    """
    jac = np.asarray(jacobian, dtype=float)
    tau = np.asarray(tau_nm, dtype=float)
    if jac.ndim != 2 or jac.shape[0] != 6 or tau.shape != (jac.shape[1],):
        raise ValueError(f"expected a (6, n) Jacobian and n torques, got {jac.shape} and "
                         f"{tau.shape}")
    thr = float(singular_value_threshold)
    jjt = jac.dot(jac.T)
    if thr > 0.0:
        # Fast path (about half the cost of an SVD): J J^T - thr^2 I positive definite means
        # s_min > thr, where the damping is zero and pinv(J^T) tau = (J J^T)^-1 J tau.
        shifted = jjt.copy()
        shifted.flat[::7] -= thr * thr
        if is_positive_definite(shifted):
            return solve_spd(jjt, jac.dot(tau))
    u, s, vt = np.linalg.svd(jac, full_matrices=False)
    s_min = s[-1]
    if thr == 0.0:  # no damping: the truncated pseudo-inverse
        inv_s = np.divide(1.0, s, out=np.zeros_like(s), where=s > 1e-12 * s[0])
    elif s_min >= thr:
        inv_s = 1.0 / s
    else:
        lam2 = (1.0 - (s_min / thr) ** 2) * float(max_damping) ** 2
        inv_s = s / (s * s + lam2)
    return u @ (inv_s * (vt @ tau))


def rotate_wrench(wrench, rotation):
    """``[R f; R m]``: a wrench (force, moment) re-expressed by the rotation ``R``.

    ``wrench_k = rotate_wrench(wrench_o, R_O_K.T)``. Only the frame of expression changes, the
    point does not.
    """
    w = np.asarray(wrench, dtype=float)
    if w.shape != (6,):
        raise ValueError(f"wrench must have shape (6,), got {w.shape}")
    return (w.reshape(2, 3) @ np.asarray(rotation, dtype=float).T).ravel()


# -- parameters and outputs -----------------------------------------------------------------
@dataclass
class EstimatorParams:
    """What the estimating robot knows and how it reports.

    Parameters
    ----------
    observer : MomentumObserverParams
        Observer gain K_O (default 100 /s) and output low-pass (default 5 ms).
    time_step_s : float
        Sample period of :meth:`ExternalForceEstimator.update` (the simulator's step).
    ee_tcp : bool
        EE point as in :class:`~panda_sim.sim.pybullet_arm.PyBulletArm`: False for panda_hand (at
        the flange, panda_simulator's tip), True for the hand TCP 0.1034 m further along z.
        Use the simulated arm's setting.
    finger_opening_m : float
        Finger opening of the model (the fingers are rigid parts of the hand).
    gravity_mps2 : float
        Gravity of the model.
    force_sign : str
        ``"environment_on_robot"`` (default) or ``"robot_on_environment"`` (the negative).
    mass_error_fraction : float
        Model error: each link's mass and inertia scaled by ``1 + mass_error_fraction * s_i``,
        |fraction| < 1. 0 is the exact model.
    mass_error_pattern : str
        The factors s_i over the links with mass, in URDF order (panda_link1..7, panda_hand,
        the two fingers): ``"alternating"`` (default; +1, -1, +1, ...: link1 heavier, link2
        lighter, ..., link7 heavier, hand lighter), ``"uniform"`` (all +1) or ``"random"``
        (uniform in [-1, 1] from ``mass_error_seed``).
    mass_error_seed : int
        Seed of the ``"random"`` pattern.
    singular_value_threshold, max_damping : float
        Damped least squares near singularities (:func:`wrench_from_joint_torques`).
    inertials : dict
        The robot's model of the links (default: the identified Panda's).
    """

    observer: MomentumObserverParams = field(default_factory=MomentumObserverParams)
    time_step_s: float = 1e-3
    ee_tcp: bool = False
    finger_opening_m: float = 0.04
    gravity_mps2: float = 9.81
    force_sign: str = ENVIRONMENT_ON_ROBOT
    mass_error_fraction: float = 0.0
    mass_error_pattern: str = "alternating"
    mass_error_seed: int = 0
    singular_value_threshold: float = DEFAULT_SINGULAR_VALUE_THRESHOLD
    max_damping: float = DEFAULT_MAX_DAMPING
    inertials: dict = field(default_factory=lambda: dict(IDENTIFIED_INERTIALS))

    def __post_init__(self):
        if self.force_sign not in FORCE_SIGNS:
            raise ValueError(f"force_sign must be one of {sorted(FORCE_SIGNS)}, "
                             f"got {self.force_sign!r}")
        if self.mass_error_pattern not in MASS_ERROR_PATTERNS:
            raise ValueError(f"mass_error_pattern must be one of {MASS_ERROR_PATTERNS}, "
                             f"got {self.mass_error_pattern!r}")
        e = float(self.mass_error_fraction)
        if not (math.isfinite(e) and abs(e) < 1.0):
            raise ValueError(f"mass_error_fraction must be finite with |value| < 1, got {e}")
        dt = float(self.time_step_s)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"time_step_s must be finite and positive, got {dt}")
        for name in ("singular_value_threshold", "max_damping"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"{name} must be finite and >= 0, got {v}")


class EstimatorOutput:
    """One sample of the estimate, in the chosen sign convention.

    Attributes
    ----------
    tau_ext_nm : ndarray of 7
        External joint torques, the observer's residual (franka ``tau_ext_hat``).
    tau_ext_filtered_nm : ndarray of 7
        Its first-order low-pass (franka ``tau_ext_hat_filtered``).
    wrench_o : ndarray of 6
        Force (N), moment (Nm) at the EE point, in the base frame O (``O_F_ext_hat_K``).
    wrench_k : ndarray of 6
        The same wrench in the K (= EE) frame (``K_F_ext_hat_K``).

    The wrench is mapped from the filtered torque when first asked for (a 6x6 solve), and
    rotated into K when that is asked for, not on every step: a simulator asks for it only
    for the states it publishes or when a Cartesian threshold is watched.
    """

    __slots__ = ("tau_ext_nm", "tau_ext_filtered_nm", "_mapping", "_wrench_o", "_wrench_k")

    def __init__(self, tau_ext_nm, tau_ext_filtered_nm, wrench_o=None, wrench_k=None,
                 mapping=None):
        self.tau_ext_nm = tau_ext_nm
        self.tau_ext_filtered_nm = tau_ext_filtered_nm
        self._wrench_o, self._wrench_k = wrench_o, wrench_k
        self._mapping = mapping  # (jacobian, R_O_K, params, sign)

    def _map(self):
        jac, _, p, sign = self._mapping
        self._wrench_o = sign * wrench_from_joint_torques(jac, sign * self.tau_ext_filtered_nm,
                                                          p.singular_value_threshold,
                                                          p.max_damping)

    @property
    def wrench_o(self):
        if self._wrench_o is None:
            self._map()
        return self._wrench_o

    @property
    def wrench_k(self):
        if self._wrench_k is None:   # rotated from wrench_o when first asked for
            w, R = self.wrench_o, self._mapping[1]
            self._wrench_k = np.concatenate((w[:3].dot(R), w[3:].dot(R)))
        return self._wrench_k


def _zero_output():
    return EstimatorOutput(np.zeros(N_JOINTS), np.zeros(N_JOINTS), np.zeros(6), np.zeros(6))


class TorqueSensorNoise:
    """Gaussian joint-torque-sensor noise, for a simulator to add to the torques it measures.

    Off by default (``std_nm = 0`` returns the torques unchanged). The Panda's sensor noise is
    not documented by Franka; a few hundredths of a Nm (e.g. 0.02-0.05 Nm) is a plausible order
    for strain-gauge joint torque sensors, an assumption, not a datasheet value. With the
    default observer the residual's noise std is about 0.22 times the sensor's.

    Parameters
    ----------
    std_nm : float or array of 7
        Standard deviation per joint (Nm), >= 0.
    seed : int
        Seed of the generator (reproducible runs).
    """

    def __init__(self, std_nm=0.0, seed=0):
        std = np.array(std_nm, dtype=float)
        if std.ndim == 0:
            std = np.full(N_JOINTS, float(std))
        if std.shape != (N_JOINTS,):
            raise ValueError(f"std_nm must be a scalar or have shape ({N_JOINTS},), "
                             f"got {std.shape}")
        if not (np.isfinite(std).all() and (std >= 0.0).all()):
            raise ValueError(f"std_nm must be finite and >= 0, got {std}")
        self.std_nm = std
        self.enabled = bool((std > 0.0).any())
        self._rng = np.random.default_rng(seed)

    def apply(self, tau_nm):
        """``tau_nm`` plus one draw of the noise (a new array)."""
        tau = np.array(tau_nm, dtype=float)
        if tau.shape != (N_JOINTS,):
            raise ValueError(f"tau_nm must have shape ({N_JOINTS},), got {tau.shape}")
        if self.enabled:
            tau += self.std_nm * self._rng.standard_normal(N_JOINTS)
        return tau

    __call__ = apply


def _mass_error_factors(params, n_links):
    e = float(params.mass_error_fraction)
    if params.mass_error_pattern == "uniform":
        s = np.ones(n_links)
    elif params.mass_error_pattern == "alternating":
        s = np.where(np.arange(n_links) % 2 == 0, 1.0, -1.0)
    else:
        s = np.random.default_rng(params.mass_error_seed).uniform(-1.0, 1.0, n_links)
    return 1.0 + e * s


#: The links with mass whose masses ``mass_error_fraction`` scales, in URDF order.
MASS_ERROR_LINKS = tuple(f"panda_link{i}" for i in range(1, 8)) + (
    "panda_hand", "panda_leftfinger", "panda_rightfinger")


# -- the estimator ---------------------------------------------------------------------------
class ExternalForceEstimator:
    """Momentum observer plus wrench mapping on the robot's model of the Panda.

    Parameters
    ----------
    params : EstimatorParams, optional

    Notes
    -----
    Call :meth:`update` once per simulator step, after that step's joint torques are decided
    (``SimulatedRobot.compute_torques``) and before the physics step, with the q, dq those
    torques were computed from and the torques actually applied (``status.tau_applied_nm``,
    plus sensor noise). Call :meth:`reset` whenever the arm is teleported.
    """

    def __init__(self, params=None):
        self.params = params or EstimatorParams()
        p = self.params
        self.dt_s = float(p.time_step_s)
        self._sign = FORCE_SIGNS[p.force_sign]
        self.observer = MomentumObserver(p.observer, N_JOINTS)
        self.observer.check_time_step(self.dt_s)  # refuse a gain too high for the step now
        factors = _mass_error_factors(p, len(MASS_ERROR_LINKS))
        self.link_mass_factors = {n: float(f) for n, f in zip(MASS_ERROR_LINKS, factors)}
        #: True when the estimator's model is the robot's (shared terms may be used).
        self.uses_robot_model = p.mass_error_fraction == 0.0
        inertials = p.inertials if self.uses_robot_model else \
            scaled_inertials(p.inertials, self.link_mass_factors)
        self.model = PandaDynamics(inertials, ee_tcp=p.ee_tcp,
                                   finger_opening_m=p.finger_opening_m,
                                   gravity_mps2=p.gravity_mps2)
        self._output = _zero_output()

    # -- model (the estimator's copy) --------------------------------------------------------
    def model_terms(self, q_rad, dq_radps):
        """``(M, g, C dq, J)`` of the estimator's model at (q, dq); J is the EE Jacobian in O."""
        t = self.model.evaluate(q_rad, dq_radps)
        return t.mass_matrix, t.gravity_nm, t.coriolis_nm, t.jacobian_ee

    def rotation_o_k(self, q_rad):
        """R_O_K(q): the K (= EE, panda_hand) frame's orientation in O."""
        q = np.asarray(q_rad, dtype=float)
        if q.shape != (N_JOINTS,):
            raise ValueError(f"q_rad must have shape ({N_JOINTS},), got {q.shape}")
        return self.model.T_base_ee(q)[:3, :3]

    # -- per step ----------------------------------------------------------------------------
    def reset(self):
        """Restart the observer (after a teleport: the momentum jumps without a torque)."""
        self.observer.reset()
        self._output = _zero_output()

    @property
    def output(self):
        """The last :class:`EstimatorOutput` (zeros before the first update)."""
        return self._output

    def update(self, q_rad, dq_radps, tau_measured_nm, terms=None):
        """Take one sample of what the robot measures; return the new :class:`EstimatorOutput`.

        Parameters
        ----------
        q_rad, dq_radps : array of 7
            Joint positions and velocities.
        tau_measured_nm : array of 7
            Measured link-side joint torques acting over the coming step (Nm).
        terms : DynamicsTerms, optional
            The robot's model already evaluated at this (q, dq): used when the estimator's
            model is the robot's (:attr:`uses_robot_model`), else ignored.

        Raises
        ------
        ValueError
            On a bad shape or a non-finite value; the estimator's state is unchanged.
        """
        q = np.asarray(q_rad, dtype=float)
        dq = np.asarray(dq_radps, dtype=float)
        tau = np.asarray(tau_measured_nm, dtype=float)
        for name, v in (("q_rad", q), ("dq_radps", dq), ("tau_measured_nm", tau)):
            if v.shape != (N_JOINTS,):
                raise ValueError(f"{name} must have shape ({N_JOINTS},), got {v.shape}")
        # sum of squares: finite only if every element is (and below ~1e154); no fp warnings
        if not math.isfinite(float(q.dot(q) + dq.dot(dq) + tau.dot(tau))):
            for name, v in (("q_rad", q), ("dq_radps", dq), ("tau_measured_nm", tau)):
                if not np.isfinite(v).all():
                    raise ValueError(f"{name} must be finite, got {v}")
            raise ValueError("inputs are too large to be physical (beyond 1e154)")
        if terms is None or not self.uses_robot_model:
            terms = self.model.evaluate(q, dq)
        # inputs validated above and model terms fresh from the model: the unchecked step
        r = self.observer._step(self.dt_s, terms.mass_matrix, dq, tau, terms.gravity_nm,
                                terms.coriolis_transpose_nm)
        s = self._sign
        self._output = EstimatorOutput(s * r, s * self.observer._filtered, mapping=(
            terms.jacobian_ee, terms.T_base_ee[:3, :3], self.params, s))
        return self._output

    # -- lifetime ------------------------------------------------------------------------------
    def close(self):
        """Nothing to release (kept for callers that close their estimator)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
