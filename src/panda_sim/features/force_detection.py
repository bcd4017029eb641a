"""Force detection of thesis section 4.3.1: detection delay, dominant-axis filter, thresholds.

The thesis reads the estimated external force at the end effector and, before it lets a force
move the arm, (1) waits until the force has persisted for a detection delay (about 0.3 s, to
skip the initial overshoot of Fig. 4.8), (2) compares its size with three thresholds (signal
drift 2 N, minimum force 20 N, security threshold 200 N) and (3) applies the dominant-axis
filter of Algorithm 1: the largest component is kept and each other component is kept only if
it exceeds a fraction of the largest one; the rest is treated as the estimator's cross-talk
between axes (thesis Fig. 4.9) and set to zero.

Everything here is pure: time stamps are passed in (``time_s``), there is no wall clock and
no ROS. Forces are 3-vectors in newtons in whatever frame the caller uses (the compliance law
uses the base frame ``O`` and the physical convention "force the environment applies to the
robot"); the filter itself is frame- and sign-agnostic except that the Euclidean norm is
rotation invariant and the per-component norm is not.

Text/code choices (each one a parameter of :class:`ForceFilterParams`)
-----------------------------------------------------------------------
``keep_fraction`` (default 0.3, the code's ``filter_const``; the text says 20 %)
    The text picks 20 % "since the cases of external forces bigger than 200 N have been
    excluded", but the thesis's own measurements (Fig. 4.9) show cross-talk above 20 % below
    200 N: a 200 N push on y reads -38.5 N on z (20.5 % of 188 N) and a 200 N push on z reads
    51.1 N on y (28 % of 181.7 N). 30 % drops all of the measured cross-talk up to 200 N, which
    is what the prose wants the filter to do, so 30 % is the default; 0.2 reproduces the text.
    A component is kept when ``|f_i| >= keep_fraction * max_j |f_j|`` (the code's ``<=``; the
    text's "bigger" differs only at exact equality).
``threshold_norm`` (default :attr:`ThresholdNorm.EUCLIDEAN`, the text's ``|f|``)
    The text compares "the absolute value of the detected signal" with the thresholds; the code
    compares each component (``abs(f_i) > 20`` for any i, i.e. the max-component norm). The
    Euclidean norm makes a 25 N push count in every direction (a diagonal 25 N push in the
    x-y plane has components of 17.7 N, which the code ignores), so it is the default.
    :attr:`ThresholdNorm.MAX_COMPONENT` reproduces the code. The same norm is used for all
    three thresholds.
``detection_delay_s`` (default 0.3 s, the text; the code has none)
    A force counts only after it has stayed above the minimum force continuously for this long;
    0 reproduces the code. The security threshold is not delayed: a force at or above it is
    reported at once (:attr:`ForceReading.above_security`).
``lowpass_time_constant_s`` (default ``None``: off, as in the thesis)
    An optional first-order low-pass ``y += (1 - exp(-dt / tau)) (x - y)`` applied before the
    drift and minimum thresholds and Algorithm 1, with ``dt`` from the time stamps. The
    security threshold always looks at the *measured* force, never the smoothed one, so the
    low-pass cannot delay a safety stop (a 250 N step is caught on its first sample).

Plain bug not copied: the code's drift check ``np.abs(f[0] > 2)`` takes the absolute value of a
boolean, so a negative x or y force never counts; every check here uses ``|f_i|`` or ``|f|``.
"""
import enum
import math
import numbers
from dataclasses import dataclass
from typing import Optional

import numpy as np

#: Tolerance (s) when comparing an elapsed time with a delay, so that 1.3 - 1.0 >= 0.3 holds.
TIME_TOLERANCE_S = 1e-9


class ThresholdNorm(str, enum.Enum):
    """How the size of a force is measured before it is compared with a threshold."""

    #: ``|f|``, the Euclidean norm (thesis text).
    EUCLIDEAN = "euclidean"
    #: ``max_i |f_i|``, i.e. "any component above the threshold" (thesis appendix A.4 code).
    MAX_COMPONENT = "max_component"


def _readonly(array):
    """A read-only float copy of ``array`` (for values handed out in results)."""
    out = np.array(array, dtype=float)
    out.setflags(write=False)
    return out


def _frozen(array):
    """``array`` itself, made read-only: only for a fresh array nobody else holds."""
    array.setflags(write=False)
    return array


#: Shared read-only zeros for "no force".
ZERO_FORCE_N = _readonly(np.zeros(3))


def _size(fx, fy, fz, euclidean):
    return math.hypot(fx, fy, fz) if euclidean else max(abs(fx), abs(fy), abs(fz))


def force_magnitude_n(force_n, norm=ThresholdNorm.EUCLIDEAN):
    """Size of a force as compared with the thresholds.

    Parameters
    ----------
    force_n : array_like, shape (3,)
        Force in newtons.
    norm : ThresholdNorm
        Euclidean norm (text) or largest absolute component (code).

    Returns
    -------
    float
        The magnitude in newtons.
    """
    f = np.asarray(force_n, dtype=float)
    norm = ThresholdNorm(norm)
    if f.size == 3:  # the same arithmetic as ForceFilter's thresholds
        return _size(*f.ravel().tolist(), norm is ThresholdNorm.EUCLIDEAN)
    if norm is ThresholdNorm.EUCLIDEAN:
        return float(np.linalg.norm(f))
    return float(np.max(np.abs(f))) if f.size else 0.0


def dominant_axis_filter(force_n, keep_fraction):
    """Algorithm 1's filter: keep the largest component and those not much smaller.

    Parameters
    ----------
    force_n : array_like, shape (3,)
        Force in newtons.
    keep_fraction : float
        In [0, 1]. Component i is kept when ``|f_i| >= keep_fraction * max_j |f_j|``; the
        others are set to 0. Ties for the largest component keep all of them (as the code's
        three independent ``if`` blocks do).

    Returns
    -------
    numpy.ndarray, shape (3,)
        A new array whose components are either the input's or exactly 0.
    """
    f = np.asarray(force_n, dtype=float)
    if f.shape != (3,):
        raise ValueError(f"force_n must have shape (3,), got {f.shape}")
    if not 0.0 <= keep_fraction <= 1.0:
        raise ValueError(f"keep_fraction must be in [0, 1], got {keep_fraction}")
    abs_f = np.abs(f)
    largest_n = float(np.max(abs_f))
    if largest_n == 0.0:
        return np.zeros(3)
    keep = abs_f >= keep_fraction * largest_n
    return np.where(keep, f, 0.0)


def _dominant_floats(fx, fy, fz, keep_fraction):
    """:func:`dominant_axis_filter` on three floats (no checks), as a list."""
    keep = keep_fraction * max(abs(fx), abs(fy), abs(fz))
    if keep == 0.0 and fx == fy == fz == 0.0:
        return [0.0, 0.0, 0.0]
    return [fx if abs(fx) >= keep else 0.0, fy if abs(fy) >= keep else 0.0,
            fz if abs(fz) >= keep else 0.0]


@dataclass(frozen=True)
class ForceFilterParams:
    """Constants of the force detection, thesis values as defaults (see the module docstring).

    Parameters
    ----------
    detection_delay_s : float
        How long a force must stay above ``minimum_force_n`` before it counts (text: 0.3 s).
    keep_fraction : float
        Dominant-axis filter fraction (code 0.3, default; text 0.2).
    drift_threshold_n : float
        Signal drift: forces at or below it are noise (2 N).
    minimum_force_n : float
        A force must exceed it to be followed (20 N).
    security_threshold_n : float
        A force at or above it is unsafe to follow (200 N).
    threshold_norm : ThresholdNorm
        ``EUCLIDEAN`` (text, default) or ``MAX_COMPONENT`` (code).
    lowpass_time_constant_s : float or None
        First-order low-pass time constant; ``None`` (default) disables it.
    """

    detection_delay_s: float = 0.3
    keep_fraction: float = 0.3
    drift_threshold_n: float = 2.0
    minimum_force_n: float = 20.0
    security_threshold_n: float = 200.0
    threshold_norm: ThresholdNorm = ThresholdNorm.EUCLIDEAN
    lowpass_time_constant_s: Optional[float] = None

    def __post_init__(self):
        object.__setattr__(self, "threshold_norm", ThresholdNorm(self.threshold_norm))
        for name in ("detection_delay_s", "keep_fraction", "drift_threshold_n",
                     "minimum_force_n", "security_threshold_n"):
            value = getattr(self, name)
            if not (isinstance(value, numbers.Real) and not isinstance(value, bool)
                    and math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        if self.keep_fraction > 1.0:
            raise ValueError(f"keep_fraction must be in [0, 1], got {self.keep_fraction}")
        if not self.drift_threshold_n < self.minimum_force_n < self.security_threshold_n:
            raise ValueError(
                "need drift_threshold_n < minimum_force_n < security_threshold_n, got "
                f"{self.drift_threshold_n}, {self.minimum_force_n}, {self.security_threshold_n}")
        tau = self.lowpass_time_constant_s
        if tau is not None and not (isinstance(tau, numbers.Real) and math.isfinite(tau)
                                    and tau > 0.0):
            raise ValueError(f"lowpass_time_constant_s must be None or > 0, got {tau!r}")


@dataclass(frozen=True)
class ForceReading:
    """One processed force sample (all forces in newtons, same frame as the input).

    Attributes
    ----------
    time_s : float
        Time stamp of the sample.
    measured_force_n : numpy.ndarray, shape (3,)
        The force as passed in.
    detected_force_n : numpy.ndarray, shape (3,)
        The force the thresholds look at: ``measured_force_n`` after the optional low-pass
        (the thesis's ``detected_force``, Algorithm 1's input).
    magnitude_n : float
        Size of ``detected_force_n`` in the configured norm.
    above_drift, above_minimum : bool
        ``magnitude_n > drift``, ``magnitude_n > minimum`` (the smoothed force).
    above_security : bool
        ``measured_magnitude_n >= security``: the *measured* force, not delayed by the
        low-pass.
    held_s : float
        How long the force has been continuously above the minimum (0 when it is not).
    below_minimum_s : float
        How long the force has been continuously at or below the minimum (0 when it is not).
    persisted : bool
        Above the minimum for at least the detection delay and below the security threshold:
        the force counts.
    filtered_force_n : numpy.ndarray, shape (3,)
        Algorithm 1's output: the dominant-axis filter of ``detected_force_n`` when the force
        counts (``persisted``), zeros otherwise.
    measured_magnitude_n : float
        Size of ``measured_force_n`` in the configured norm (equal to ``magnitude_n`` without
        the low-pass); what the security threshold is compared with.

    The arrays are read-only.
    """

    time_s: float
    measured_force_n: np.ndarray
    detected_force_n: np.ndarray
    magnitude_n: float
    above_drift: bool
    above_minimum: bool
    above_security: bool
    held_s: float
    below_minimum_s: float
    persisted: bool
    filtered_force_n: np.ndarray
    measured_magnitude_n: float = math.nan


class ForceFilter:
    """Stateful force detection: low-pass, persistence timers, thresholds, Algorithm 1.

    Parameters
    ----------
    params : ForceFilterParams, optional
        The constants (default: ``ForceFilterParams()``).

    Examples
    --------
    >>> f = ForceFilter(ForceFilterParams(detection_delay_s=0.3))
    >>> f.update(0.0, [40.0, 0.0, 0.0]).persisted
    False
    >>> f.update(0.3, [40.0, 5.0, 0.0]).filtered_force_n.tolist()
    [40.0, 0.0, 0.0]
    """

    def __init__(self, params=None):
        self.params = ForceFilterParams() if params is None else params
        self.reset()

    def reset(self):
        """Forget the low-pass state, the timers and the last time stamp."""
        self._last_time_s = None
        self._smoothed = None
        self._above_since_s = None
        self._below_since_s = None

    def update(self, time_s, force_n):
        """Process one force sample.

        Parameters
        ----------
        time_s : float
            Time stamp in seconds; must not decrease between calls (equal is allowed).
        force_n : array_like, shape (3,)
            Force in newtons; must be finite.

        Returns
        -------
        ForceReading

        Raises
        ------
        ValueError
            On a wrong shape, a non-finite value or a time stamp earlier than the last one.
            The filter's state is unchanged when it raises.
        """
        time_s = float(time_s)
        f = np.array(force_n, dtype=float)
        if f.shape != (3,):
            raise ValueError(f"force_n must have shape (3,), got {f.shape}")
        if not math.isfinite(time_s):
            raise ValueError(f"time_s must be finite, got {time_s}")
        values = f.tolist()
        if not all(map(math.isfinite, values)):
            raise ValueError(f"force_n must be finite, got {values}")
        if self._last_time_s is not None and time_s < self._last_time_s:
            raise ValueError(f"time went backwards: {time_s} s after {self._last_time_s} s")
        return self._step(time_s, _frozen(f), values)

    def _step(self, time_s, f, values):
        """:meth:`update` without the checks: ``f`` a read-only (3,) array nobody else
        writes, ``values`` its finite entries as floats, ``time_s`` finite and not earlier
        than the last one."""
        p = self.params
        euclidean = p.threshold_norm is ThresholdNorm.EUCLIDEAN
        fx, fy, fz = values
        measured_n = _size(fx, fy, fz, euclidean)
        tau = p.lowpass_time_constant_s
        if tau is None or self._smoothed is None:
            smoothed, (sx, sy, sz), magnitude_n = f, values, measured_n
        else:
            alpha = 1.0 - math.exp(-(time_s - self._last_time_s) / tau)
            ox, oy, oz = self._smoothed
            sx, sy, sz = ox + alpha * (fx - ox), oy + alpha * (fy - oy), oz + alpha * (fz - oz)
            smoothed = _frozen(np.array([sx, sy, sz]))
            magnitude_n = _size(sx, sy, sz, euclidean)
        self._smoothed = (sx, sy, sz)
        self._last_time_s = time_s

        above_minimum = magnitude_n > p.minimum_force_n
        above_security = measured_n >= p.security_threshold_n
        if above_minimum:
            self._below_since_s = None
            if self._above_since_s is None:
                self._above_since_s = time_s
            held_s, below_s = time_s - self._above_since_s, 0.0
        else:
            self._above_since_s = None
            if self._below_since_s is None:
                self._below_since_s = time_s
            held_s, below_s = 0.0, time_s - self._below_since_s
        persisted = (above_minimum and not above_security
                     and held_s >= p.detection_delay_s - TIME_TOLERANCE_S)
        if persisted:
            filtered = _frozen(np.array(_dominant_floats(sx, sy, sz, p.keep_fraction)))
        else:
            filtered = ZERO_FORCE_N
        return ForceReading(
            time_s=time_s,
            measured_force_n=f,
            detected_force_n=smoothed,
            magnitude_n=magnitude_n,
            above_drift=magnitude_n > p.drift_threshold_n,
            above_minimum=above_minimum,
            above_security=above_security,
            held_s=held_s,
            below_minimum_s=below_s,
            persisted=persisted,
            filtered_force_n=filtered,
            measured_magnitude_n=measured_n,
        )
