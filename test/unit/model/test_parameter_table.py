"""Parameter and ParameterTable on their own: a parameter's kind from its default, its range
and what it accepts in words, a table's order, defaults and live or static halves, a copy
extended. (The nodes' tables, the files generated from them and the validation's message
idiom: package/test_parameter_tables.py.)"""
import pytest

from panda_sim.model.parameter_table import (Parameter, ParameterTable, format_number,
                                             is_number)


def test_the_kind_comes_from_the_default_and_live_parameters_are_floats():
    kinds = [Parameter(n, d, "", "x").kind for n, d in (("a", True), ("b", 3), ("c", 1.5),
                                                        ("d", "s"), ("e", [1.0]), ("f", {}))]
    assert kinds == ["bool", "int", "float", "str", "list", "dict"]
    assert Parameter("g", 1.0, "", "x").arg == "g"
    assert Parameter("h", 1.0, "", "x", arg="other").arg == "other"
    with pytest.raises(ValueError, match="live parameters are floats"):
        Parameter("i", 1, "", "x", live=True, group="g")
    with pytest.raises(TypeError, match="no parameter kind"):
        Parameter("j", None, "", "x")


@pytest.mark.parametrize("kwargs, text", [
    (dict(minimum=0.0), ">= 0"),
    (dict(minimum=0.0, minimum_exclusive=True), "> 0"),
    (dict(maximum=2.0), "<= 2"),
    (dict(minimum=0.0, maximum=1e4, minimum_exclusive=True), "(0, 10000]"),
    (dict(minimum=-0.5, maximum=0.5), "within +-0.5"),
    ({}, ""),
])
def test_the_range_in_words(kwargs, text):
    assert Parameter("x", 0.25, "", "a value", **kwargs).range_text == text


def test_what_a_parameter_accepts_in_words():
    assert Parameter("m", "a", "", "x", choices=("a", "b")).accepts_text == "a | b"
    assert Parameter("v", [1.0, 2.0], "", "x", length=2, minimum=0.0).accepts_text == \
        "2 numbers >= 0"
    k = Parameter("k", "profile", "", "x", kind="float", special=("profile",), minimum=0.0)
    assert k.accepts_text == ">= 0 or 'profile'" and k.accepts_numbers_text == ">= 0"


def test_a_table_keeps_its_order_and_splits_live_from_static():
    rate = Parameter("rate_hz", 100.0, "Hz", "a rate", minimum=0.0)
    gain = Parameter("gain", 2.0, "N/m", "a gain", minimum=0.0, live=True, group="g")
    table = ParameterTable("node", [rate, gain], summary="two")
    assert table.names == ["rate_hz", "gain"] and len(table) == 2 and list(table) == [rate, gain]
    assert "gain" in table and "other" not in table and table["gain"] is gain
    assert table.defaults(live=True) == {"gain": 2.0}
    assert table.defaults(live=False) == {"rate_hz": 100.0}
    assert table.validated({"gain": 3}, live=True) == {"gain": 3.0}
    bigger = table.extended(Parameter("mode", "a", "", "a mode"))
    assert bigger.names == ["rate_hz", "gain", "mode"] and table.names == ["rate_hz", "gain"]
    assert (bigger.node, bigger.summary) == ("node", "two")


def test_numbers_are_short_and_bools_are_no_numbers():
    assert [format_number(v) for v in (50.0, 0.005, 1e4, 3)] == ["50", "0.005", "10000", "3"]
    assert is_number(1) and is_number(2.5) and not is_number(True) and not is_number("1")
