"""The simulator's set-up (sim/simulator_setup): every declared parameter reaches an object of
the world, and the world built from the defaults is the one the node always built.

A parameter reaches an object when changing its value (alone, to another valid value) changes
the :class:`SimulatorSetup`; :func:`unreached` lists those that do not, so a parameter declared
in the table but read by nothing fails here.
"""
import dataclasses
import enum
import os

import numpy as np
import pytest

from panda_sim.model.parameter_table import Parameter
from panda_sim.sim.parameters import SIMULATOR_PARAMETERS
from panda_sim.sim.simulator_setup import (build_world, robots_from_param,
                                           simulator_setup, validate_joint_positions)

#: values the generic rule below cannot make up
OTHER_VALUES = {
    "robots": [{"name": "robot1", "base_position": [0.0, 1.0, 0.0]}],
    "obstacles": [{"name": "wall", "position": [0.5, 0.0, 0.3], "size": [0.05, 0.5, 0.5]}],
    "robot_namespace": "another_namespace",
    "plant_file": os.path.join(os.path.dirname(__file__), "..", "data", "plant_file.json"),
}
#: where a parameter matters only with another value of a second one: the realistic plant
#: (the default) always has the identified friction
CONTEXT = {"friction": {"plant": "identified"}}


def fingerprint(value):
    """A comparable, plain form of a set-up's objects (dataclasses, arrays, dicts ...)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (type(value).__name__,) + tuple(
            (f.name, fingerprint(getattr(value, f.name))) for f in dataclasses.fields(value))
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, np.ndarray):
        return ("array",) + tuple(value.ravel().tolist())
    if isinstance(value, dict):
        return tuple(sorted((str(k), fingerprint(v)) for k, v in value.items()))
    if isinstance(value, (list, tuple)):
        return tuple(fingerprint(v) for v in value)
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    return value


def other_value(parameter):
    """A valid value of ``parameter`` other than its default."""
    if parameter.name in OTHER_VALUES:
        return parameter.validated(OTHER_VALUES[parameter.name])
    d = parameter.default
    if parameter.kind == "bool":
        return not d
    if parameter.choices:
        return next(c for c in parameter.choices if c != d)
    if parameter.kind == "int":
        return parameter.validated(d + 1)
    if parameter.kind == "float":
        candidates = [0.5 * d, 1.5 * d + 0.01, d + 0.01, d - 0.01]
    elif parameter.kind == "list" and parameter.length:
        candidates = [[0.5 * v for v in d], [v + 0.01 for v in d]]
    else:
        raise AssertionError(f"no other value known for ~{parameter.name}: add it to "
                             "OTHER_VALUES")
    for c in candidates:
        try:
            value = parameter.validated(c)
        except ValueError:
            continue
        if value != d:
            return value
    raise AssertionError(f"no other valid value found for ~{parameter.name}")


def unreached(table, setup=simulator_setup):
    """The names of ``table``'s parameters whose value changes nothing ``setup`` makes."""
    out = []
    for parameter in table:
        base = table.validated(CONTEXT.get(parameter.name, {}))
        changed = dict(base, **{parameter.name: other_value(parameter)})
        if fingerprint(setup(base)) == fingerprint(setup(changed)):
            out.append(parameter.name)
    return out


def test_every_declared_parameter_reaches_an_object():
    assert unreached(SIMULATOR_PARAMETERS) == []


def test_a_parameter_that_reaches_nothing_is_named():
    table = SIMULATOR_PARAMETERS.extended(
        Parameter("ghost_period_s", 1.0, "s", "declared, read by nothing", minimum=0.0))
    assert unreached(table) == ["ghost_period_s"]


def test_the_defaults_make_the_panda_at_1_khz():
    s = simulator_setup(SIMULATOR_PARAMETERS.validated({}))
    assert s.pacing.dt_s == pytest.approx(1e-3) and s.pacing.publish_every == 1
    assert [r.name for r in s.robots] == [""] and s.obstacles == ()
    params = s.robots[0].params
    assert params.friction and s.plant.name == "realistic"
    assert params.static_friction is s.plant.static_friction is not None
    assert not s.watchdog.fci_timing and s.watchdog.missed_cycles_max == 20
    assert params.fci_rate_limiting
    assert s.estimator.time_step_s == pytest.approx(1e-3) and not s.ee_tcp
    assert not s.unphysical


def test_the_fci_rules_come_from_their_parameters():
    s = simulator_setup(SIMULATOR_PARAMETERS.validated(
        {"fci_timing": True, "fci_missed_cycles_max": 5, "fci_rate_limiting": False}))
    assert s.watchdog.fci_timing and s.watchdog.missed_cycles_max == 5
    assert s.robots[0].params.fci_timing and not s.robots[0].params.fci_rate_limiting


def test_each_robot_draws_its_own_noise():
    s = simulator_setup(SIMULATOR_PARAMETERS.validated(
        {"robots": [{"name": "a"}, {"name": "b", "base_position": [0, 1, 0]}],
         "torque_sensor_noise_seed": 7}))
    assert [r.params.torque_sensor_noise_seed for r in s.robots] == [7, 8]
    assert [r.sensor_seed for r in s.robots] == [0, 1]
    assert s.robots[1].base_position_m == (0.0, 1.0, 0.0)


@pytest.mark.parametrize("values, message", [
    ({"initial_joint_positions": [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]}, "~initial_joint_positions"),
    ({"robots": [{"name": "a"}, {"name": "a"}]}, "~robots names repeat"),
    ({"robots": [{"base_position": [0, 0, 0]}]}, "~robots[0]"),
    ({"obstacles": [{"position": [0, 0, 0]}]}, "~obstacles[0]"),
    ({"joint_contact_threshold_nm": 50.0, "joint_collision_threshold_nm": 40.0},
     "joint_collision_nm must not be below"),
])
def test_a_bad_combination_is_refused_naming_it(values, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        simulator_setup(SIMULATOR_PARAMETERS.validated(values))


def test_robots_from_param_and_joint_positions():
    assert robots_from_param([]) == [("", (0.0, 0.0, 0.0))]
    assert robots_from_param([{"name": "/r1/"}]) == [("r1", (0.0, 0.0, 0.0))]
    assert validate_joint_positions([0.0] * 7) is not None   # joint 4 must be bent
    assert "expected 7" in validate_joint_positions([0.0] * 6)


def test_build_world_places_the_arms_and_obstacles_of_the_setup():
    s = simulator_setup(SIMULATOR_PARAMETERS.validated({
        "plant": "identified",
        "robots": [{"name": "a"}, {"name": "b", "base_position": [0.0, 1.0, 0.0]}],
        "obstacles": [{"name": "box", "position": [0.5, 0.0, 0.1], "size": [0.1, 0.1, 0.1],
                       "mass_kg": 0.2}]}))
    world = build_world(s)
    try:
        assert len(world.arms) == 2 and [b.name for b, _ in world.obstacles] == ["box"]
        for arm, robot in zip(world.arms, s.robots):
            np.testing.assert_allclose(arm.arm.joint_state()[0], s.initial_q_rad, atol=1e-9)
            np.testing.assert_allclose(arm.arm.base_position_m, robot.base_position_m)
            assert arm.robot.params is robot.params
            assert arm.watchdog.params is s.watchdog
        assert world.obstacle_poses()[0] is not None   # a dynamic box moves
    finally:
        world.close()
