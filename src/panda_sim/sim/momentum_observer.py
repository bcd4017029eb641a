"""Generalized-momentum observer of the external joint torques.

The residual of De Luca et al. (2005/2006) and Haddadin, De Luca, Albu-Schaeffer, "Robot
Collisions: A Survey on Detection, Isolation, and Identification", IEEE T-RO 2017:

    r(t) = K_O [ p(t) - p(0) - integral_0^t (tau_J + C^T(q, dq) dq - g(q) + r) ds ],
    p = M(q) dq,

with the rigid-body model M(q) ddq + C(q, dq) dq + g(q) = tau_J + tau_ext. Because
dp/dt = M ddq + dM/dt dq and dM/dt = C + C^T, the residual obeys dr/dt = K_O (tau_ext - r):
each component of r follows the external joint torque through a first-order lag with time
constant 1/K_O, without the joint acceleration. ``tau_ext`` is the torque the environment
exerts on the robot (the sign of the equation of motion above).

Discretisation (what :meth:`MomentumObserver.update` does at sample k, with step ``dt``)::

    r_k     = K_O (p_k - p_0 - I_k)                        (I_0 = 0, r_0 = 0)
    I_{k+1} = I_k + dt (tau_J,k + (C^T dq)_k - g_k + r_k)

so r_{k+1} = (1 - K_O dt) r_k + K_O dt tau_ext,k: a step in tau_ext reaches 1 - (1 - K_O dt)^n
after n samples (2 % after about 3.9 / K_O seconds). ``K_O dt`` must lie in (0, 1]. The torque
``tau_J,k`` given at sample k must be the one that acts from sample k to sample k + 1 (it is
compared with p_{k+1} at the next call): with a simulator, call the observer after this step's
torque is decided and before the physics step, with the state that torque was computed from.

The caller supplies C^T(q, dq) dq: the simulator takes it from the robot's model
(:meth:`panda_sim.model.dynamics.PandaDynamics.evaluate`, pinocchio), evaluated at the same
state as M and g.

Pure numpy: no PyBullet, no ROS. Non-finite or mis-shaped inputs raise ValueError and leave the
observer's state as it was.
"""
import math
from dataclasses import dataclass

import numpy as np

#: Default observer gain K_O (1/s), the same for every joint: a 10 ms time constant, a step
#: settles to 2 % in about 39 ms (well within 0.3 s) while the sensor-noise gain stays low
#: (the residual's noise std is about sqrt(K_O dt / 2) = 0.22 times the torque-sensor noise
#: at 1 kHz).
DEFAULT_GAIN_PER_S = 100.0
#: Default time constant (s) of the first-order low-pass that gives ``tau_ext_filtered_nm``.
DEFAULT_FILTER_TIME_CONSTANT_S = 0.005


def _check_finite(**named):
    """Raise ValueError naming the first non-finite input.

    Fast path: a sum of squares (dot products, which raise no floating-point warnings) is
    finite only if every element is finite and below ~1e154.
    """
    total = 0.0
    for a in named.values():
        flat = a.ravel()
        total += float(flat.dot(flat))
    if math.isfinite(total):
        return
    for name, a in named.items():
        if not np.isfinite(a).all():
            raise ValueError(f"{name} must be finite, got {a}")
    # finite elements whose squares overflow (beyond ~1e154) are not physical either
    raise ValueError("inputs are too large to be physical (beyond 1e154)")


def _vector(name, value, n):
    v = np.asarray(value, dtype=float)
    if v.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {v.shape}")
    return v


def _matrix(name, value, n):
    m = np.asarray(value, dtype=float)
    if m.shape != (n, n):
        raise ValueError(f"{name} must have shape ({n}, {n}), got {m.shape}")
    return m


def _time_step(dt_s):
    dt = float(dt_s)
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"dt_s must be a finite positive time step, got {dt_s}")
    return dt


@dataclass
class MomentumObserverParams:
    """Observer gain and output filter.

    Parameters
    ----------
    gain_per_s : float or array of n_joints
        K_O (1/s) per joint; ``gain_per_s * dt`` must lie in (0, 1] for the time steps used.
    filter_time_constant_s : float
        Time constant of the first-order low-pass giving the filtered estimate (s); 0 turns the
        filter off (the filtered output then equals the residual).
    """

    gain_per_s: object = DEFAULT_GAIN_PER_S
    filter_time_constant_s: float = DEFAULT_FILTER_TIME_CONSTANT_S


class MomentumObserver:
    """Discrete generalized-momentum observer: the residual r tends to tau_ext.

    Parameters
    ----------
    params : MomentumObserverParams, optional
    n_joints : int
        Number of joints (7 for the Panda).

    Notes
    -----
    The first :meth:`update` after construction or :meth:`reset` takes p(0) from its sample
    and returns r = 0: start (or reset) the observer when no external torque acts, or accept a
    transient of 1/K_O.
    """

    def __init__(self, params=None, n_joints=7):
        self.params = params or MomentumObserverParams()
        self.n_joints = int(n_joints)
        gain = np.array(self.params.gain_per_s, dtype=float)
        if gain.ndim == 0:
            gain = np.full(self.n_joints, float(gain))
        if gain.shape != (self.n_joints,):
            raise ValueError(f"gain_per_s must be a scalar or have shape ({self.n_joints},), "
                             f"got {gain.shape}")
        if not (np.isfinite(gain).all() and (gain > 0.0).all()):
            raise ValueError(f"gain_per_s must be finite and positive, got {gain}")
        tf = float(self.params.filter_time_constant_s)
        if not (math.isfinite(tf) and tf >= 0.0):
            raise ValueError(f"filter_time_constant_s must be finite and >= 0, got {tf}")
        self.gain_per_s = gain
        self.filter_time_constant_s = tf
        self._checked_dt = None
        self.reset()

    # -- state ---------------------------------------------------------------------------
    def reset(self):
        """Forget everything: the next :meth:`update` starts a new observer (r = 0)."""
        n = self.n_joints
        self._p0 = None
        self._integral = np.zeros(n)
        self._residual = np.zeros(n)
        self._filtered = np.zeros(n)

    @property
    def initialized(self):
        """False until the first :meth:`update` after construction or :meth:`reset`."""
        return self._p0 is not None

    @property
    def tau_ext_nm(self):
        """Last residual r (Nm), a copy."""
        return self._residual.copy()

    @property
    def tau_ext_filtered_nm(self):
        """Last low-passed residual (Nm), a copy."""
        return self._filtered.copy()

    def check_time_step(self, dt_s):
        """Raise ValueError unless ``gain_per_s * dt_s`` lies in (0, 1] (cached per dt)."""
        dt = _time_step(dt_s)
        if dt == self._checked_dt:
            return
        kdt = self.gain_per_s * dt
        if np.any(kdt > 1.0):
            raise ValueError(f"gain_per_s * dt_s must be <= 1 for a stable, non-oscillating "
                             f"discrete observer; got {kdt.max()} (dt_s = {dt})")
        self._checked_dt = dt

    # -- one sample ------------------------------------------------------------------------
    def update(self, dt_s, mass_matrix, dq_radps, tau_j_nm, gravity_nm,
               coriolis_transpose_dq_nm):
        """Take one sample and return the residual r_k (Nm), an estimate of tau_ext.

        Parameters
        ----------
        dt_s : float
            Sample period (s); ``gain_per_s * dt_s`` must be <= 1.
        mass_matrix : (n, n) array
            M(q_k) (kg m^2).
        dq_radps : (n,) array
            dq_k (rad/s).
        tau_j_nm : (n,) array
            Measured joint torque acting from sample k to k + 1 (Nm).
        gravity_nm : (n,) array
            g(q_k) (Nm).
        coriolis_transpose_dq_nm : (n,) array
            C^T(q_k, dq_k) dq_k (Nm), e.g. from the robot's model.

        Returns
        -------
        ndarray of n
            r_k; also kept in :attr:`tau_ext_nm`, its low-pass in :attr:`tau_ext_filtered_nm`.

        Raises
        ------
        ValueError
            On a bad shape, a non-finite input or a bad time step; the state is unchanged.
        """
        n = self.n_joints
        dt = _time_step(dt_s)
        self.check_time_step(dt)
        m = _matrix("mass_matrix", mass_matrix, n)
        dq = _vector("dq_radps", dq_radps, n)
        tau = _vector("tau_j_nm", tau_j_nm, n)
        g = _vector("gravity_nm", gravity_nm, n)
        ctdq = _vector("coriolis_transpose_dq_nm", coriolis_transpose_dq_nm, n)
        _check_finite(mass_matrix=m, dq_radps=dq, tau_j_nm=tau, gravity_nm=g,
                      coriolis_transpose_dq_nm=ctdq)
        return self._step(dt, m, dq, tau, g, ctdq).copy()

    def _step(self, dt, m, dq, tau, g, ctdq):
        """:meth:`update` on validated inputs (time step already checked); returns r itself."""
        p = m.dot(dq)
        if self._p0 is None:
            self._p0 = p.copy()
        r = self.gain_per_s * (p - self._p0 - self._integral)
        self._integral = self._integral + dt * (tau + ctdq - g + r)
        self._residual = r
        tf = self.filter_time_constant_s
        if tf == 0.0:
            self._filtered = r.copy()
        else:
            self._filtered = self._filtered + (dt / (tf + dt)) * (r - self._filtered)
        return r
