"""The controller's parameter declaration: every entry complete, its default in its range, the
live set and the compliance profiles consistent with the library objects they configure."""
import math

import pytest

from panda_sim.features.admittance import AdmittanceParams
from panda_sim.features.compliance import ReleaseBehaviour
from panda_sim.features.controller.controller_parameters import (COMPLIANCE_FILTER,
                                                                 COMPLIANCE_TOP,
                                                                 COMPLIANCE_TUNING,
                                                                 CONTROLLER_PARAMETERS, PROFILES,
                                                                 SANE_MAXIMA, STATIC_DEFAULTS,
                                                                 TUNING_DEFAULTS,
                                                                 ZERO_MEANS_NONE,
                                                                 profile_values)
from panda_sim.features.operational_space_control import OscGains
from panda_sim.features.paths import path_param_types
from panda_sim.features.task_space_control import TaskSpaceGains
from panda_sim.features.workspace import WallParams
from panda_sim.model.force_sign import FORCE_SIGN_NAMES

PARAMETERS = list(CONTROLLER_PARAMETERS)
BY_NAME = {p.name: p for p in PARAMETERS}
#: Free-text parameters (names of frames and topics): no choices.
FREE_TEXT = {"robot_namespace", "base_frame", "markers_topic"}


def in_range(p, x):
    """Is the number ``x`` within ``p``'s declared range?"""
    if not math.isfinite(x):
        return False
    if p.minimum is not None and (x < p.minimum or p.minimum_exclusive and x == p.minimum):
        return False
    return p.maximum is None or not (x > p.maximum or p.maximum_exclusive and x == p.maximum)


def numeric_default(p):
    """The number a numeric parameter starts from (a ``"profile"`` entry's: the .cfg's)."""
    return p.reconfigure_default if p.default in p.special else p.default


@pytest.mark.parametrize("p", PARAMETERS, ids=lambda p: p.name)
def test_every_parameter_has_a_default_a_unit_and_a_description(p):
    assert p.name and p.default is not None
    assert isinstance(p.unit, str), p.unit
    assert isinstance(p.description, str) and len(p.description) > 10
    assert p.section, "listed under a heading"
    assert p.validated(p.default) == p.default or p.kind == "list"


@pytest.mark.parametrize("p", [p for p in PARAMETERS if p.kind in ("int", "float")],
                         ids=lambda p: p.name)
def test_every_number_has_a_range_and_its_default_lies_in_it(p):
    assert p.minimum is not None or p.maximum is not None
    assert p.range_text
    x = numeric_default(p)
    assert isinstance(x, (int, float)) and in_range(p, x), (x, p.range_text)
    for beyond in ([p.minimum - 1.0] if p.minimum is not None else []) + (
            [p.maximum + 1.0] if p.maximum is not None else []):
        with pytest.raises(ValueError, match=f"~{p.name}"):
            p.validated(beyond)
    with pytest.raises(ValueError, match=f"~{p.name} must be finite"):
        p.validated(math.nan)


@pytest.mark.parametrize("p", [p for p in PARAMETERS if p.kind == "str"], ids=lambda p: p.name)
def test_every_mode_lists_its_choices_and_its_default_is_one(p):
    if p.name in FREE_TEXT:
        assert not p.choices and p.default
    else:
        assert p.default in p.choices


@pytest.mark.parametrize("name, choices", [
    ("path_type", set(path_param_types())), ("compliance_profile", set(PROFILES)),
    ("compliance_release", {b.value for b in ReleaseBehaviour}),
    ("force_sign", set(FORCE_SIGN_NAMES))])
def test_the_choices_are_the_library_s(name, choices):
    assert set(BY_NAME[name].choices) == choices


def test_static_and_live_defaults_split_the_table():
    assert set(STATIC_DEFAULTS).isdisjoint(TUNING_DEFAULTS)
    assert set(STATIC_DEFAULTS) | set(TUNING_DEFAULTS) == set(BY_NAME)
    for name, default in {**STATIC_DEFAULTS, **TUNING_DEFAULTS}.items():
        assert default == BY_NAME[name].default, name
    assert all(BY_NAME[name].live for name in TUNING_DEFAULTS)


@pytest.mark.parametrize("p", [p for p in PARAMETERS if p.live], ids=lambda p: p.name)
def test_live_parameters_are_grouped_floats_with_a_minimum(p):
    assert p.kind == "float" and p.group and p.unit is not None
    assert p.minimum is not None


def test_the_sane_maxima_are_the_live_upper_ends():
    assert SANE_MAXIMA == {p.name: p.maximum for p in PARAMETERS
                           if p.live and p.maximum is not None}
    # unbounded live entries are bounded by the ordering drift < minimum < security
    unbounded = {p.name for p in PARAMETERS if p.live and p.maximum is None}
    assert unbounded <= {"drift_threshold_n", "minimum_force_n"}
    assert "security_threshold_n" in SANE_MAXIMA


def test_library_defaults_are_the_table_s():
    gains, wall, osc, adm = TaskSpaceGains(), WallParams(), OscGains(), AdmittanceParams()
    expected = {"p_pos": gains.p_pos, "p_ori": gains.p_ori, "d_pos": gains.d_pos,
                "d_ori": gains.d_ori, "wall_stiffness_npm": wall.stiffness_npm,
                "wall_damping_nspm": wall.damping_nspm,
                "osc_kp_pos_per_s2": osc.kp_pos_per_s2, "osc_kd_pos_per_s": osc.kd_pos_per_s,
                "osc_kp_ori_per_s2": osc.kp_ori_per_s2, "osc_kd_ori_per_s": osc.kd_ori_per_s,
                "admittance_mass_kg": adm.virtual_mass_kg,
                "admittance_damping_nspm": adm.virtual_damping_nspm,
                "admittance_dead_band_n": adm.dead_band_n,
                "admittance_max_speed_mps": adm.max_speed_mps}
    for name, value in expected.items():
        assert TUNING_DEFAULTS[name] == value, name


# ----------------------------------------------------------------------------- profiles

@pytest.mark.parametrize("profile", sorted(PROFILES))
def test_each_profile_gives_every_compliance_entry_within_its_range(profile):
    values = profile_values(profile)
    assert set(values) == set(COMPLIANCE_TUNING) == set(COMPLIANCE_TOP) | set(COMPLIANCE_FILTER)
    for name, value in values.items():
        p = BY_NAME[name]
        assert isinstance(value, float) and in_range(p, value), (name, value, p.range_text)
        assert p.default == "profile" and p.validated(value, special=False) == value
    assert (values["drift_threshold_n"] < values["minimum_force_n"]
            < values["security_threshold_n"])


def test_the_profiles_differ_where_the_thesis_does():
    damped, thesis = profile_values("damped"), profile_values("thesis_text")
    assert damped["security_threshold_n"] == 80.0 and thesis["security_threshold_n"] == 200.0
    for name in ZERO_MEANS_NONE:                      # the thesis sets no speed limit: None
        assert getattr(PROFILES["thesis_text"](), name) is None and thesis[name] == 0.0
        assert damped[name] > 0.0


def test_the_cfg_starts_from_the_damped_profile():
    damped = profile_values("damped")
    for name in COMPLIANCE_TUNING:
        assert BY_NAME[name].reconfigure_default == damped[name], name
    with pytest.raises(KeyError):
        profile_values("stiff")
