"""Joint-space control laws of the simulated controller box: references and spring-dampers.

Pure numpy, no PyBullet: :class:`~panda_sim.sim.simulated_robot.SimulatedRobot` supplies the
measured state and the model terms (inverse dynamics, mass matrix) and calls these per 1 ms step.

References (bumpless mode entry)
    A :class:`JointReference` ``(q_r, dq_r)`` is started at the *measured* state when a mode is
    entered, so the spring-damper that tracks it starts with zero error, then moves towards the
    command with a bounded velocity and a bounded acceleration (POSITION and VELOCITY mode run
    one through :class:`SmoothedJointReference`; IMPEDANCE mode runs the offset between its
    reference and the command, driven to zero):

    * :func:`acceleration_towards_position`: towards a joint position (optionally moving with
      a target velocity), the fastest approach that can still stop on it, so it never
      overshoots a resting target (by more than about ``ddq_max * dt**2``);
    * :func:`acceleration_towards_velocity`: towards a joint velocity.

    :meth:`JointReference.advance` integrates the reference the way the physics integrates the
    arm (semi-implicit Euler). :class:`SmoothedJointReference` low-passes such a profile so
    that its jerk is bounded (an acceleration step times the mass matrix is a torque step the
    drive's rate limit cannot follow) while keeping its bounds; with an exact model
    feed-forward of its acceleration the arm follows it exactly.

Spring-damper
    :func:`spring_damper_torque_nm` is ``tau = K (q_r - q) + D (dq_r - dq)`` with diagonal ``K``
    and ``D`` (Nm/rad, Nm s/rad). Its damper is discretised implicitly (backward Euler) with the
    mass matrix: at 1 kHz the explicit law is unstable wherever two joint axes are nearly
    aligned (joint 2 near 0 lines up joints 1 and 3, joint 6 near 0 or pi joints 5 and 7),
    because their relative motion has very little inertia and ``dt D / m`` exceeds 2 there
    (PyBullet's model has no rotor inertia, which on a geared joint adds to the diagonal of
    ``M``); the explicit hold then chatters at the torque-rate limit. The implicit damper is
    unconditionally stable, equals the explicit one where ``dt D << M`` (the usual poses), and
    leaves the static stiffness exactly ``K``: under a constant external torque ``tau`` the
    joint settles at ``tau / K`` from the reference.
    :func:`closed_loop_spectral_radius` checks a gain set against a mass matrix.

Integral action
    A spring-damper around a model's inverse dynamics leaves a static error of (model error
    torque) / ``K``: on a plant that is not its model about a milliradian at the Panda's hold
    gains. :class:`JointIntegrator` adds an integral torque ``tau_i`` per joint, as a joint
    PID's integral term does, with ``tau_i' = w Ki (q_r - q) - (1 - w) tau_i / decay`` and
    ``w = max(0, 1 - v / speed)``, ``v`` the larger of the reference's and the joint's speed:
    it integrates while reference and joint rest (a hold, the end of a move) and forgets while
    either moves fast. What a moving joint meets and a resting one does not
    (velocity-dependent friction, dynamic model errors), the model error at the pose a move
    started from, and the error of a transient (a joint catching up, or swinging back after a
    push) then do not become an overshoot where the motion ends.
    Anti-windup: ``tau_i`` is clamped to ``+-limit_nm``; it does not grow on a joint whose
    drive saturated (torque or torque-rate limit) on the step before, and it holds still on a
    joint whose error is beyond ``band_rad`` (the simulator sets ``limit / K``: an error whose
    spring torque exceeds what the integral may supply is a push or a collision, not a model
    error, and integrating it would only wind up). The closed loop with it
    (``M e'' = -K e - D e' - Ki int e``) is stable for ``Ki < K D / M`` in the continuous
    limit; :func:`closed_loop_spectral_radius` takes ``integral_gain_nmpradps`` to check the
    discrete loop.
"""
from dataclasses import dataclass, field

import numpy as np

from panda_sim.model.linear_algebra import solve_spd

from panda_sim.model.panda_model import N_JOINTS


def _clip(x, bound):
    """``x`` clipped to ``+-bound`` (cheaper than np.clip on these small arrays)."""
    return np.minimum(np.maximum(x, -bound), bound)


@dataclass
class JointReference:
    """The joint reference a mode tracks: ``q_rad`` (rad) and ``dq_radps`` (rad/s), 7 each."""

    q_rad: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))
    dq_radps: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS))

    def start(self, q_rad, dq_radps):
        """Restart the reference at a state (the measured one on entering a mode)."""
        self.q_rad[:] = q_rad
        self.dq_radps[:] = dq_radps

    def advance(self, ddq_radps2, dt_s):
        """One step of semi-implicit Euler (velocity first), in place."""
        self.dq_radps += ddq_radps2 * dt_s
        self.q_rad += self.dq_radps * dt_s


class SmoothedJointReference:
    """A :class:`JointReference` profile smoothed by a first-order low-pass, for feed-forward.

    The profile ``x`` (:attr:`profile`, accelerations from the ``acceleration_towards_*``
    laws) has bounded velocity and acceleration but jumps in acceleration; the drive's
    torque-rate limit cannot follow a jump of ``M ddq``. The output ``y`` (:attr:`q_rad`,
    :attr:`dq_radps`, :attr:`ddq_radps2`) follows ``y' = (x - y) / smoothing_s``: a convex
    average of the profile's past, so it keeps its position, velocity and acceleration bounds
    and does not overshoot a target the profile does not overshoot, while its jerk is bounded
    by ``2 ddq_max / smoothing_s``. It lags the profile by ``smoothing_s`` (the time to reach a
    target grows by about that much).

    :meth:`start` puts the output exactly at a state with zero acceleration (the profile
    starts ``(smoothing_s - dt) dq`` ahead so that ``y`` carries on at ``dq``). Output and
    profile are integrated consistently with semi-implicit Euler: an arm at ``(q_rad,
    dq_radps)`` given exactly ``ddq_radps2`` lands on the next ``(q_rad, dq_radps)``.

    Parameters
    ----------
    smoothing_s : float
        Time constant (s); at most one step means no smoothing.
    dt_s : float
        Step (s).
    """

    def __init__(self, smoothing_s, dt_s):
        self.dt_s = float(dt_s)
        self.smoothing_s = float(smoothing_s)
        self._alpha = min(self.dt_s / self.smoothing_s, 1.0) if self.smoothing_s > 0 else 1.0
        self._lead_s = max(self.smoothing_s - self.dt_s, 0.0)
        self.profile = JointReference()
        self.q_rad = np.zeros(N_JOINTS)
        self.dq_radps = np.zeros(N_JOINTS)
        self.ddq_radps2 = np.zeros(N_JOINTS)

    def start(self, q_rad, dq_radps):
        """Output at ``(q_rad, dq_radps)``, at rest in acceleration."""
        self.profile.start(q_rad + self._lead_s * np.asarray(dq_radps), dq_radps)
        self.q_rad[:] = q_rad
        self.dq_radps[:] = dq_radps
        self.ddq_radps2[:] = 0.0

    def advance(self, ddq_profile_radps2):
        """Advance the profile by ``ddq_profile_radps2`` and the output one step.

        Afterwards :attr:`ddq_radps2` is the output's acceleration over the step just taken
        (the feed-forward for it) and :attr:`q_rad`, :attr:`dq_radps` the output at its end.
        """
        self.profile.advance(ddq_profile_radps2, self.dt_s)
        q_next = self.q_rad + self._alpha * (self.profile.q_rad - self.q_rad)
        dq_next = (q_next - self.q_rad) / self.dt_s
        self.ddq_radps2[:] = (dq_next - self.dq_radps) / self.dt_s
        self.q_rad[:] = q_next
        self.dq_radps[:] = dq_next


def acceleration_towards_position(q_r_rad, dq_r_radps, q_target_rad, dq_target_radps,
                                  dq_max_radps, ddq_max_radps2, dt_s):
    """Reference acceleration for this step towards a (possibly moving) joint position.

    Per joint, the desired velocity is the target's velocity plus the fastest approach from
    which the reference can still brake to the target at ``ddq_max_radps2`` in whole steps
    (``v = a dt (sqrt(1/4 + 2 |e| / (a dt^2)) - 1/2)``, the discrete form of
    ``sqrt(2 a |e|)``), at most ``|e| / dt`` so the last step lands on the target, clipped to
    ``+-dq_max_radps``. The returned acceleration moves the reference velocity towards it and
    is clipped to ``+-ddq_max_radps2``.

    Parameters
    ----------
    q_r_rad, dq_r_radps : ndarray
        The reference now.
    q_target_rad, dq_target_radps : ndarray
        Where to go; ``dq_target_radps`` is the target's own velocity (zeros for a resting
        target).
    dq_max_radps, ddq_max_radps2 : ndarray
        Positive velocity and acceleration bounds. A zero velocity bound stops the reference.
    dt_s : float
        Step.

    Returns
    -------
    ndarray
        ``ddq_radps2`` for :meth:`JointReference.advance`.
    """
    e = q_target_rad - q_r_rad
    dist = np.abs(e)
    a_dt = ddq_max_radps2 * dt_s
    v_stop = np.minimum(a_dt * (np.sqrt(0.25 + 2.0 * dist / (a_dt * dt_s)) - 0.5), dist / dt_s)
    v_des = _clip(dq_target_radps + np.copysign(v_stop, e), dq_max_radps)
    return _clip((v_des - dq_r_radps) / dt_s, ddq_max_radps2)


def acceleration_towards_velocity(dq_r_radps, dq_target_radps, dq_max_radps, ddq_max_radps2,
                                  dt_s):
    """Reference acceleration towards a joint velocity (clipped to ``+-dq_max_radps``).

    Returns ``ddq_radps2``, clipped to ``+-ddq_max_radps2``.
    """
    v_des = _clip(dq_target_radps, dq_max_radps)
    return _clip((v_des - dq_r_radps) / dt_s, ddq_max_radps2)


def spring_damper_torque_nm(q_rad, dq_radps, q_r_rad, dq_r_radps, stiffness_nmprad,
                            damping_nmsprad, mass_matrix, dt_s):
    """Joint spring-damper ``K (q_r - q) + D (dq_r - dq)`` with an implicitly discretised damper.

    The damper acts on the velocity error predicted one step ahead under the damper alone,
    ``v = (M + dt D)^-1 M (dq_r - dq)``, i.e. backward Euler for ``M de/dt = -D e``; with
    ``mass_matrix=None`` it is the explicit ``D (dq_r - dq)``.

    Parameters
    ----------
    q_rad, dq_radps : ndarray
        Measured joint state.
    q_r_rad, dq_r_radps : ndarray
        Reference.
    stiffness_nmprad, damping_nmsprad : ndarray
        Diagonal gains (Nm/rad, Nm s/rad).
    mass_matrix : ndarray or None
        7x7 joint-space inertia ``M(q)`` (kg m^2).
    dt_s : float
        Control step.

    Returns
    -------
    ndarray
        Torque (Nm), without any gravity or feed-forward term.
    """
    de = dq_r_radps - dq_radps
    if mass_matrix is not None:
        a = mass_matrix + np.diag(dt_s * damping_nmsprad)   # SPD: an inertia plus D >= 0
        de = solve_spd(a, mass_matrix @ de)
    return stiffness_nmprad * (q_r_rad - q_rad) + damping_nmsprad * de


def reference_tracking_torque_nm(mass_matrix, ddq_r_radps2, bias_nm, q_rad, dq_radps, q_r_rad,
                                 dq_r_radps, stiffness_nmprad, damping_nmsprad, dt_s):
    """The joint-space torque that makes the arm follow a reference: the inverse dynamics of
    the reference's acceleration, ``M ddq_r + bias``, plus the spring-damper on the error
    (:func:`spring_damper_torque_nm`, its damper implicit in ``M``).

    ``bias_nm`` is a sequence of torques (Nm: the Coriolis and gravity terms, or their sum)
    added in the order given, since a floating-point sum depends on its order. The other
    parameters are :func:`spring_damper_torque_nm`'s. Returns the torque (Nm).
    """
    tau = mass_matrix @ ddq_r_radps2
    for term in bias_nm:
        tau = tau + term
    return tau + spring_damper_torque_nm(q_rad, dq_radps, q_r_rad, dq_r_radps, stiffness_nmprad,
                                         damping_nmsprad, mass_matrix, dt_s)


class JointIntegrator:
    """The integral term of a joint position loop, with anti-windup.

    Parameters
    ----------
    gain_nmpradps : ndarray
        ``Ki`` per joint (Nm per rad s, >= 0; 0 switches a joint's integral off).
    limit_nm : ndarray
        Clamp of the integral torque per joint (Nm, >= 0).
    speed_radps : float
        Speed (of the reference or the joint) at and above which a joint does not integrate
        (rad/s, > 0).
    decay_s : float
        Time constant with which a joint moving that fast forgets its integral (s, > 0).
    band_rad : ndarray, optional
        Errors beyond which a joint does not integrate (rad, > 0; default: no band).
    """

    def __init__(self, gain_nmpradps, limit_nm, speed_radps, decay_s, band_rad=np.inf):
        self.gain_nmpradps = np.asarray(gain_nmpradps, dtype=float)
        self.limit_nm = np.asarray(limit_nm, dtype=float)
        self.speed_radps = float(speed_radps)
        self.decay_s = float(decay_s)
        self.band_rad = np.broadcast_to(np.asarray(band_rad, dtype=float),
                                        self.gain_nmpradps.shape)
        #: the integral torque (Nm)
        self.torque_nm = np.zeros(self.gain_nmpradps.shape)

    def reset(self):
        """Start over at zero (the loop it belongs to stopped or restarted)."""
        self.torque_nm[:] = 0.0

    def update(self, error_rad, speed_radps, dt_s, saturated=None):
        """Integrate one step of the position error ``q_r - q`` (rad) at ``speed_radps`` (per
        joint, the larger of the reference's and the joint's) and return the integral torque
        (Nm), clamped to the limit. Where ``saturated`` (bool per joint) is true the integral
        may shrink but not grow."""
        error = np.asarray(error_rad, dtype=float)
        weight = np.maximum(1.0 - np.abs(speed_radps) / self.speed_radps, 0.0)
        step = np.where(np.abs(error) <= self.band_rad, self.gain_nmpradps * weight * error * dt_s,
                        0.0)
        if saturated is not None:
            growing = step * self.torque_nm > 0.0
            step = np.where(saturated & growing, 0.0, step)
        forget = (1.0 - weight) * min(dt_s / self.decay_s, 1.0)
        self.torque_nm = _clip(self.torque_nm * (1.0 - forget) + step, self.limit_nm)
        return self.torque_nm


def closed_loop_spectral_radius(mass_matrix, stiffness_nmprad, damping_nmsprad, dt_s,
                                implicit_damper=True, integral_gain_nmpradps=None):
    """Spectral radius of the linearised closed loop of :func:`spring_damper_torque_nm`.

    The joint error ``e`` under ``M de'' = -K e - D e'`` (gravity compensated, reference at
    rest), stepped as the physics does (semi-implicit Euler) with the torque computed from the
    state at the start of each step. Below 1 is stable.

    Parameters
    ----------
    mass_matrix : ndarray
        7x7 ``M(q)`` (kg m^2).
    stiffness_nmprad, damping_nmsprad : ndarray
        Diagonal gains.
    dt_s : float
        Control and physics step.
    implicit_damper : bool
        The damper of :func:`spring_damper_torque_nm` (True) or the explicit one.
    integral_gain_nmpradps : ndarray, optional
        :class:`JointIntegrator`'s ``Ki`` (unclamped), integrated before the torque is
        computed as the simulator does; None: no integral term.

    Returns
    -------
    float
    """
    M = np.asarray(mass_matrix, dtype=float)
    n = M.shape[0]
    eye = np.eye(n)
    K = np.diag(stiffness_nmprad)
    D = np.diag(damping_nmsprad)
    M_inv = np.linalg.inv(M)
    if implicit_damper:
        # velocity after one step under the damper alone: (M + dt D)^-1 M v
        V = np.linalg.solve(M + dt_s * D, M)
    else:
        V = eye - dt_s * M_inv @ D
    dv_de = -dt_s * M_inv @ K
    if integral_gain_nmpradps is None:
        # v+ = dv_de e + V v ;  e+ = e + dt v+
        A = np.block([[eye + dt_s * dv_de, dt_s * V], [dv_de, V]])
        return float(np.max(np.abs(np.linalg.eigvals(A))))
    # the integral z of e: z+ = z + dt e, its torque Ki z+ acts like the spring's
    dv_dz = -dt_s * M_inv @ np.diag(integral_gain_nmpradps)
    dv_de = dv_de + dt_s * dv_dz
    zero = np.zeros((n, n))
    A = np.block([[eye + dt_s * dv_de, dt_s * V, dt_s * dv_dz],
                  [dv_de, V, dv_dz],
                  [dt_s * eye, zero, eye]])
    return float(np.max(np.abs(np.linalg.eigvals(A))))
