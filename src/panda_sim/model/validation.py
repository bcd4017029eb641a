"""Checks of one input value, in one message idiom: ``<name> must be <requirement>, got <value>``.

Each check returns the value converted (a float, an int, a bool, a float array) or raises
``ValueError`` naming the input; a module keeps a check of its own only where the requirement
is its own (an order of thresholds, a rotation block, a path's continuity) and words its
message with :func:`fail`. A node's ``~parameter`` is named with its ``~`` (the
parameter table's idiom, :mod:`panda_sim.model.parameter_table`).
"""
import math
import numbers

import numpy as np


def fail(name, requirement, value):
    """Raise ``ValueError("<name> must be <requirement>, got <value>")``."""
    shown = value.tolist() if isinstance(value, np.ndarray) else value
    raise ValueError(f"{name} must be {requirement}, got {shown!r}")


def is_finite_number(value):
    """A finite real number that is not a bool (numpy scalars count)."""
    return (isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
            and math.isfinite(value))


def number(name, value):
    """``value`` as a float: a finite real number (not a bool, not a string)."""
    if not is_finite_number(value):
        fail(name, "a finite number", value)
    return float(value)


def positive(name, value):
    """``value`` as a float: a finite number > 0."""
    if not (is_finite_number(value) and value > 0.0):
        fail(name, "a finite number > 0", value)
    return float(value)


def non_negative(name, value):
    """``value`` as a float: a finite number >= 0."""
    if not (is_finite_number(value) and value >= 0.0):
        fail(name, "a finite number >= 0", value)
    return float(value)


def in_range(name, value, lo, hi):
    """``value`` as a float: a finite number in ``[lo, hi]``."""
    if not (is_finite_number(value) and lo <= value <= hi):
        fail(name, f"a finite number in [{lo:g}, {hi:g}]", value)
    return float(value)


def whole(name, value, minimum=1):
    """``value`` as an int: a whole number (``2`` or ``2.0``, not ``True``) >= ``minimum``."""
    if not (is_finite_number(value) and value == round(value) and value >= minimum):
        fail(name, f"a whole number >= {minimum}", value)
    return int(round(value))


def flag(name, value):
    """``value`` as a bool: ``True`` or ``False`` (numpy's too), not 0 or 1."""
    if not isinstance(value, (bool, np.bool_)):
        fail(name, "true or false", value)
    return bool(value)


_FLOAT64 = np.dtype(float)


def all_finite(array):
    """Whether every entry of the float array ``array`` is finite.

    The sum of squares is finite only if every entry is (a NaN or an infinity carries
    through); only when it is not (that, or entries beyond ~1e154) are the entries tested
    one by one. On the 1 kHz paths this costs a quarter of ``np.isfinite(a).all()``.
    """
    flat = array.reshape(-1)
    return math.isfinite(flat.dot(flat)) or bool(np.isfinite(flat).all())


def finite_vector(name, value, length):
    """``value`` as a float array of shape ``(length,)``: ``length`` finite numbers (any
    nesting that holds exactly ``length`` of them, e.g. a (3, 1) column)."""
    if type(value) is np.ndarray and value.dtype is _FLOAT64 and value.shape == (length,):
        if all_finite(value):   # the usual case on the 1 kHz paths: no conversion
            return value.reshape(length)
        fail(name, f"{length} finite numbers", value)
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        fail(name, f"{length} finite numbers", value)
    if array.size != length or not np.isfinite(array).all():
        fail(name, f"{length} finite numbers", value)
    return array.reshape(length)


def finite_array(name, value, shape):
    """``value`` as a float array of exactly ``shape``, every entry finite."""
    shape = tuple(shape)
    text = "x".join(str(n) for n in shape)
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        fail(name, f"a finite {text} array", value)
    if array.shape != shape:
        raise ValueError(f"{name} must be a finite {text} array, got shape {array.shape}")
    if not np.isfinite(array).all():
        fail(name, f"a finite {text} array", array)
    return array
