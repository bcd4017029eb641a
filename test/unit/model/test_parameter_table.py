"""Parameter and ParameterTable: values checked against their declaration with one message
idiom, a table refusing repeated names and defaults outside their range. (The nodes' tables
and the files generated from them: package/test_parameter_tables.py.)"""
import math

import pytest

from panda_sim.model.parameter_table import Parameter, ParameterTable


def test_validation_names_the_parameter_in_one_idiom():
    rate = Parameter("rate_hz", 100.0, "Hz", "a rate", minimum=0.0, minimum_exclusive=True)
    assert rate.validated(50) == 50.0 and isinstance(rate.validated(50), float)
    for bad, requirement in ((0.0, "> 0"), (-1, "> 0"), (math.nan, "finite"),
                             (True, "a number"), ("fast", "a number")):
        with pytest.raises(ValueError) as exc:
            rate.validated(bad)
        assert str(exc.value) == f"~rate_hz must be {requirement}, got {bad!r}"
    share = Parameter("share", 0.5, "", "a share", minimum=0.0, maximum=1.0)
    with pytest.raises(ValueError, match=r"^~share must be in \[0, 1\], got 1.5$"):
        share.validated(1.5)
    mode = Parameter("mode", "a", "", "a mode", choices=("a", "b"))
    with pytest.raises(ValueError, match=r"^~mode must be one of \['a', 'b'\], got 'c'$"):
        mode.validated("c")
    seed = Parameter("seed", 0, "", "a seed", minimum=0)
    with pytest.raises(ValueError, match=r"^~seed must be an integer, got 1.5$"):
        seed.validated(1.5)
    flag = Parameter("flag", False, "", "a flag")
    with pytest.raises(ValueError, match=r"^~flag must be true or false, got 'yes'$"):
        flag.validated("yes")
    gains = Parameter("gains", [1.0, 2.0], "N/m", "two gains", length=2, minimum=0.0)
    assert gains.validated((1, 2)) == [1.0, 2.0]
    with pytest.raises(ValueError, match=r"^~gains must be 2 finite numbers >= 0, got \[1.0\]$"):
        gains.validated([1.0])
    with pytest.raises(ValueError, match=r"~gains must be 2 finite numbers >= 0"):
        gains.validated([1.0, -2.0])
    k = Parameter("k", "profile", "", "a gain", kind="float", special=("profile",), minimum=0.0,
                  live=True, group="g")
    assert k.validated("profile") == "profile"
    with pytest.raises(ValueError, match=r"^~k must be a number, got 'profile'$"):
        k.validated("profile", special=False)


def test_a_table_refuses_repeated_names_and_defaults_outside_their_range():
    p = Parameter("x", 1.0, "m", "a length", minimum=0.0)
    with pytest.raises(ValueError, match="declared twice"):
        ParameterTable("node", [p, p])
    with pytest.raises(ValueError, match=r"~y must be >= 0, got -1.0"):
        Parameter("y", -1.0, "m", "a length", minimum=0.0)
    table = ParameterTable("node", [p])
    assert table.validated({}) == {"x": 1.0}
    assert table.validated({"x": 2, "unknown": 3}) == {"x": 2.0}
    with pytest.raises(ValueError, match="~x"):
        table.validated({"x": -2.0})
