"""Reading a parameter table from the private namespace: the defaults where unset, each value
validated and named when bad, the live or static half on request (rospy.get_param stubbed:
no master)."""
import pytest

from panda_sim.model.parameter_table import Parameter, ParameterTable
from panda_sim.ros import params

TABLE = ParameterTable("node", [
    Parameter("rate_hz", 100.0, "Hz", "a rate", minimum=0.0, minimum_exclusive=True),
    Parameter("gain", 2.0, "N/m", "a gain", minimum=0.0, live=True),
])


@pytest.fixture
def server(monkeypatch):
    values = {}
    asked = []

    def get_param(name, default):
        asked.append(name)
        return values.get(name, default)
    monkeypatch.setattr(params.rospy, "get_param", get_param)
    return values, asked


def test_unset_parameters_are_their_defaults_read_from_the_private_namespace(server):
    _, asked = server
    assert params.read_private(TABLE) == {"rate_hz": 100.0, "gain": 2.0}
    assert asked == ["~rate_hz", "~gain"]


def test_set_values_are_validated_and_converted(server):
    values, _ = server
    values["~rate_hz"] = 50
    assert params.read_private(TABLE)["rate_hz"] == 50.0
    values["~gain"] = -1.0
    with pytest.raises(ValueError, match=r"^~gain must be >= 0, got -1.0$"):
        params.read_private(TABLE)


def test_the_live_or_static_half_only(server):
    values, asked = server
    values["~gain"] = -1.0   # not read when only the static ones are asked for
    assert params.read_private(TABLE, live=False) == {"rate_hz": 100.0}
    assert asked == ["~rate_hz"]
    values["~gain"] = 3.0
    assert params.read_private(TABLE, live=True) == {"gain": 3.0}
