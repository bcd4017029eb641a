"""ControllerConfig and Tuning: the controller's parameters validated into library objects.

Bad values (NaN, out of their declared range, thresholds out of order, malformed vectors)
raise ValueError naming the parameter; good ones build the config and the tuning.
"""
import dataclasses
import math
import re

import numpy as np
import pytest

from unit.features.controller.test_controller_core import make

from panda_sim.features.controller import controller_config
from panda_sim.features.controller.controller_config import (STATIC_DEFAULTS, TUNING_DEFAULTS,
                                                             ControllerConfig, Tuning,
                                                             config_from_params,
                                                             resolve_tuning_values,
                                                             tuning_description,
                                                             tuning_from_values)
from panda_sim.features.controller.controller_parameters import (CONTROLLER_PARAMETERS,
                                                                 profile_values)
from panda_sim.features.operational_space_control import ReferenceLimits


def test_tuning_refuses_nan_negative_and_disordered_thresholds():
    cfg, tuning, _ = make("compliance")
    good = dict(tuning.values)
    for change, needle in (({"p_pos": -1.0}, "p_pos"), ({"d_pos": math.nan}, "d_pos"),
                           ({"wall_stiffness_npm": -5.0}, "stiffness"),
                           ({"security_threshold_n": 10.0}, "security_threshold_n"),
                           ({"k_force": 0.0}, "k_force"), ({"speed_limit_mps": -0.1}, "speed")):
        with pytest.raises(ValueError, match=needle):
            tuning_from_values({**good, **change}, cfg)


def test_profiles_resolve_and_zero_means_none():
    cfg, tuning, _ = make("compliance", compliance_profile="thesis_text")
    assert tuning.compliance.speed_limit_mps is None and tuning.compliance.return_speed_mps is None
    assert tuning.compliance.force_damping_nspm == 0.0
    assert tuning_description(tuning, "thesis_text") == "thesis_text"
    tuned = tuning_from_values({**tuning.values, "k_force": 1.5}, cfg)
    assert tuning_description(tuned, "thesis_text") == "thesis_text (tuned: k_force=1.5)"
    with pytest.raises(ValueError, match="p_pos"):
        resolve_tuning_values({"p_pos": "profile"}, "damped")


def test_bad_static_parameters_are_named():
    for params, needle in (({"law": "impedance"}, "~law"), ({"rate_hz": -1.0}, "~rate_hz"),
                           ({"fixed_goal_position_m": [0.0, 0.1]}, "fixed_goal_position_m"),
                           ({"path_type": "spiral"}, "~path_type"),
                           ({"workspace_enabled": "yes"}, "true or false")):
        with pytest.raises(ValueError, match=re.escape(needle)):
            config_from_params(params)


def test_controller_config_holds_every_static_parameter():
    """A new static parameter needs its ControllerConfig field (the third edit)."""
    fields = [f.name for f in dataclasses.fields(controller_config.ControllerConfig)]
    assert fields == CONTROLLER_PARAMETERS.names[:len(fields)]
    assert set(fields) == set(CONTROLLER_PARAMETERS.defaults(live=False))


# ----------------------------------------------------------------------------- static

def test_the_defaults_build_a_config_of_the_declared_defaults():
    cfg = config_from_params({})
    assert isinstance(cfg, ControllerConfig)
    for name, default in STATIC_DEFAULTS.items():
        if name in ("fixed_goal_position_m", "fixed_goal_orientation_xyzw"):
            assert default == [] and getattr(cfg, name) is None, name   # [] means none
        else:
            assert getattr(cfg, name) == default, name
    assert config_from_params({"unknown_key": 3, "p_pos": "ignored here"}) == cfg


def test_given_values_reach_the_config():
    cfg = config_from_params({"rate_hz": 250, "law": "compliance", "goal_source": "fixed",
                              "fixed_goal_position_m": [0.4, 0.1, 0.5],
                              "fixed_goal_orientation_xyzw": [0.0, 0.0, 0.0, 2.0]})
    assert cfg.rate_hz == 250.0 and isinstance(cfg.rate_hz, float)
    assert cfg.law == "compliance" and cfg.goal_source == "fixed"
    np.testing.assert_array_equal(cfg.fixed_goal_position_m, [0.4, 0.1, 0.5])
    np.testing.assert_array_equal(cfg.fixed_goal_orientation_xyzw, [0.0, 0.0, 0.0, 2.0])


@pytest.mark.parametrize("params, needle", [
    ({"rate_hz": math.nan}, "~rate_hz must be finite"),
    ({"rate_hz": math.inf}, "~rate_hz"),
    ({"path_time_scale": 0.0}, "~path_time_scale must be > 0"),
    ({"marker_scale_m": "big"}, "~marker_scale_m must be a number"),
    ({"fixed_goal_position_m": [0.1, math.nan, 0.5]}, "~fixed_goal_position_m"),
    ({"fixed_goal_orientation_xyzw": [0.0, 0.0, 1.0]}, "~fixed_goal_orientation_xyzw"),
    ({"fixed_goal_orientation_xyzw": [0.0, 0.0, 0.0, 0.0]}, "zero norm"),
    ({"path_params": {"type": "true_circle"}}, "~path_type"),
    ({"path_params": {"time_scale": 2.0}}, "~path_time_scale"),
    ({"workspace_mode": "soft"}, "~workspace_mode must be one of"),
])
def test_bad_static_values_raise_naming_the_parameter(params, needle):
    with pytest.raises(ValueError, match=re.escape(needle)):
        config_from_params(params)


def test_the_path_dict_carries_the_type_and_a_time_scale_other_than_one():
    params = {"center_m": [0.3, 0.0, 0.6], "radius_m": 0.05}
    cfg = config_from_params({"path_type": "true_circle", "path_params": params})
    assert cfg.path_dict == {**params, "type": "true_circle"}
    slow = config_from_params({"path_type": "true_circle", "path_params": params,
                               "path_time_scale": 2.0})
    assert slow.path_dict == {**params, "type": "true_circle", "time_scale": 2.0}
    assert cfg.path_params == params                     # the config's own dict is untouched


@pytest.mark.parametrize("params, uses_osc", [
    ({}, False), ({"profile": "tuned"}, True), ({"law": "admittance"}, True),
    ({"law": "compliance"}, False), ({"law": "compliance", "profile": "tuned"}, True)])
def test_the_osc_is_used_for_the_tuned_profile_and_the_admittance(params, uses_osc):
    assert config_from_params(params).uses_osc is uses_osc


@pytest.mark.parametrize("params, uses_marker", [
    ({"goal_source": "marker"}, True), ({"goal_source": "fixed"}, False),
    ({"goal_source": "path", "marker_enabled": True}, True),
    ({"goal_source": "path", "marker_enabled": False}, False)])
def test_the_marker_server_runs_for_a_marker_goal_or_beside_a_path(params, uses_marker):
    assert config_from_params(params).uses_marker is uses_marker


def test_the_reference_limits_are_the_configured_ones():
    cfg = config_from_params({"osc_max_speed_mps": 0.3, "osc_max_acceleration_mps2": 2.0,
                              "osc_max_angular_speed_radps": 0.8})
    assert cfg.reference_limits == ReferenceLimits(0.3, 2.0, 0.8)


# ----------------------------------------------------------------------------- live

def test_the_default_tuning_holds_every_live_parameter():
    cfg = config_from_params({"law": "compliance"})
    values = resolve_tuning_values({}, cfg.compliance_profile)
    assert set(values) == set(TUNING_DEFAULTS)
    tuning = tuning_from_values({**values, "groups": {"ignored": 1}}, cfg)
    assert isinstance(tuning, Tuning) and set(tuning.values) == set(TUNING_DEFAULTS)
    assert tuning.gains.p_pos == values["p_pos"] and tuning.wall.damping_nspm == values[
        "wall_damping_nspm"]
    assert tuning.null_space_stiffness_nmprad == values["null_space_stiffness_nmprad"]
    assert tuning.null_space_damping_nmsprad == values["null_space_damping_nmsprad"]
    assert tuning.compliance.force_filter.security_threshold_n == values["security_threshold_n"]
    assert tuning.admittance.virtual_mass_kg == values["admittance_mass_kg"]
    assert tuning_description(tuning, cfg.compliance_profile) == cfg.compliance_profile


def test_profile_entries_take_the_profile_and_numbers_override_it():
    damped, thesis = profile_values("damped"), profile_values("thesis_text")
    assert resolve_tuning_values({}, "damped")["security_threshold_n"] == damped[
        "security_threshold_n"]
    assert resolve_tuning_values({}, "thesis_text")["security_threshold_n"] == thesis[
        "security_threshold_n"]
    values = resolve_tuning_values({"security_threshold_n": 120, "p_pos": 80.0,
                                    "not_a_parameter": 1.0}, "damped")
    assert values["security_threshold_n"] == 120.0 and values["p_pos"] == 80.0
    assert "not_a_parameter" not in values
    with pytest.raises(ValueError, match=re.escape("~p_pos")):
        resolve_tuning_values({"p_pos": math.nan}, "damped")


@pytest.mark.parametrize("change, needle", [
    ({"null_space_damping_nmsprad": math.inf}, "~null_space_damping_nmsprad"),
    ({"p_pos": 1e12}, "~p_pos must be in"),
    ({"security_threshold_n": 5000.0}, "~security_threshold_n must be in"),
    ({"drift_threshold_n": 30.0}, "drift_threshold_n"),            # above the minimum force
    ({"minimum_force_n": 90.0}, "security_threshold_n"),           # above the security stop
    ({"k_force": "profile"}, "~k_force must be a number"),         # resolved values only
])
def test_bad_live_values_raise_naming_the_parameter(change, needle):
    cfg, tuning, _ = make("compliance")
    with pytest.raises(ValueError, match=re.escape(needle)):
        tuning_from_values({**tuning.values, **change}, cfg)


def test_a_missing_live_value_is_named():
    cfg, tuning, _ = make()
    values = dict(tuning.values)
    del values["d_ori"]
    with pytest.raises(ValueError, match=r"^~d_ori is missing$"):
        tuning_from_values(values, cfg)


def test_the_force_filter_is_rebuilt_for_its_thresholds_only():
    cfg, tuning, _ = make("compliance")
    same = tuning_from_values(dict(tuning.values), cfg)
    assert not tuning.differs_in_force_filter(same)
    gain = tuning_from_values({**tuning.values, "k_force": 2.0}, cfg)
    assert not tuning.differs_in_force_filter(gain)
    for name in ("minimum_force_n", "detection_delay_s"):
        changed = tuning_from_values({**tuning.values, name: tuning.values[name] * 1.5}, cfg)
        assert tuning.differs_in_force_filter(changed), name


def test_the_config_sets_the_compliance_release_and_force_low_pass():
    cfg = config_from_params({"law": "compliance", "force_lowpass_time_constant_s": 0.02})
    tuning = tuning_from_values(resolve_tuning_values({}, cfg.compliance_profile), cfg)
    assert tuning.compliance.force_filter.lowpass_time_constant_s == 0.02
    assert tuning.compliance.release_behaviour.value == cfg.compliance_release
    off = config_from_params({"law": "compliance", "force_lowpass_time_constant_s": 0.0})
    tuning_off = tuning_from_values(resolve_tuning_values({}, off.compliance_profile), off)
    assert tuning_off.compliance.force_filter.lowpass_time_constant_s is None
