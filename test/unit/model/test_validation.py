"""The one validation idiom: each check returns the converted value or raises
``ValueError("<name> must be <requirement>, got <value>")``."""
import math

import numpy as np
import pytest

from panda_sim.model.validation import (all_finite, fail, finite_array, finite_vector, flag,
                                        in_range, is_finite_number, non_negative, number,
                                        positive, whole)


def test_fail_words_the_idiom():
    with pytest.raises(ValueError, match=r"^~gain must be >= 0, got -1\.0$"):
        fail("~gain", ">= 0", -1.0)
    with pytest.raises(ValueError, match=r"^x must be finite, got \[1\.0, nan\]$"):
        fail("x", "finite", np.array([1.0, math.nan]))


@pytest.mark.parametrize("value, expected", [(1, True), (2.5, True), (np.float64(3.0), True),
                                             (np.int64(4), True), (math.nan, False),
                                             (math.inf, False), (True, False),
                                             (np.bool_(True), False), ("1", False),
                                             (None, False)])
def test_is_finite_number(value, expected):
    assert is_finite_number(value) is expected


def test_numbers_are_converted_to_float():
    assert number("x", 3) == 3.0 and isinstance(number("x", 3), float)
    assert positive("x", np.int64(2)) == 2.0
    assert non_negative("x", 0) == 0.0
    assert in_range("x", 1, 0.0, 1.0) == 1.0


@pytest.mark.parametrize("check, value, message", [
    (number, "1", r"^x must be a finite number, got '1'$"),
    (number, True, r"^x must be a finite number, got True$"),
    (number, math.nan, r"^x must be a finite number, got nan$"),
    (positive, 0.0, r"^x must be a finite number > 0, got 0\.0$"),
    (positive, math.inf, r"^x must be a finite number > 0, got inf$"),
    (non_negative, -1e-9, r"^x must be a finite number >= 0, got -1e-09$"),
    (non_negative, None, r"^x must be a finite number >= 0, got None$"),
])
def test_bad_numbers_are_named(check, value, message):
    with pytest.raises(ValueError, match=message):
        check("x", value)


def test_in_range_is_inclusive_and_names_the_bounds():
    assert in_range("share", 0.0, 0.0, 1.0) == 0.0
    with pytest.raises(ValueError, match=r"^share must be a finite number in \[0, 1\], got 1\.5$"):
        in_range("share", 1.5, 0.0, 1.0)


def test_whole():
    assert whole("laps", 2.0) == 2 and isinstance(whole("laps", 2.0), int)
    assert whole("n", 0, minimum=0) == 0
    for bad in (0, 1.5, True, math.inf, "2"):
        with pytest.raises(ValueError, match=r"^laps must be a whole number >= 1, got "):
            whole("laps", bad)


def test_flag():
    assert flag("f", np.bool_(True)) is True and flag("f", False) is False
    for bad in (0, 1, "yes", None):
        with pytest.raises(ValueError, match=r"^f must be true or false, got "):
            flag("f", bad)


def test_finite_vector():
    v = finite_vector("p", [1, 2, 3], 3)
    assert v.dtype == float and v.shape == (3,)
    np.testing.assert_array_equal(finite_vector("p", [[1.0], [2.0], [3.0]], 3), [1.0, 2.0, 3.0])
    for bad, shown in (([1.0, 2.0], r"\[1\.0, 2\.0\]"), ([1.0, math.nan, 3.0], r"\[1\.0, nan, 3\.0\]"),
                       ("abc", "'abc'"), (None, "None"), ([1, "a", 3], r"\[1, 'a', 3\]")):
        with pytest.raises(ValueError, match=rf"^p must be 3 finite numbers, got {shown}$"):
            finite_vector("p", bad, 3)


def test_finite_array():
    a = finite_array("M", np.eye(2), (2, 2))
    assert a.shape == (2, 2)
    with pytest.raises(ValueError, match=r"^M must be a finite 2x2 array, got shape \(4,\)$"):
        finite_array("M", [1, 0, 0, 1], (2, 2))
    with pytest.raises(ValueError, match=r"^M must be a finite 2x2 array, got \[\[1\.0, inf\]"):
        finite_array("M", [[1, math.inf], [0, 1]], (2, 2))


def test_all_finite_agrees_with_numpy_for_every_kind_of_entry():
    for values in ([1.0, 2.0], [], [1e200, -1e200], [np.nan, 1.0], [1.0, np.inf],
                   [-np.inf], [[1.0, 2.0], [3.0, np.nan]], [[0.0] * 7] * 6):
        a = np.asarray(values, dtype=float)
        assert all_finite(a) == bool(np.isfinite(a).all()), values


def test_finite_vector_takes_a_float_array_as_it_is_and_refuses_a_non_finite_one():
    v = np.array([1.0, 2.0, 3.0])
    out = finite_vector("x", v, 3)
    assert np.shares_memory(out, v) and out.shape == (3,)
    with pytest.raises(ValueError, match="x must be 3 finite numbers"):
        finite_vector("x", np.array([1.0, np.nan, 3.0]), 3)
    with pytest.raises(ValueError, match="x must be 3 finite numbers"):
        finite_vector("x", np.array([1.0, 2.0]), 3)
