"""A sweep's summary per case and figure: median and spread of the arms that ran, a failed run
counted and meeting no target, the worst arm the one furthest outside the target."""
import pytest

from panda_sim.experiments.sweep_report import case_name, summarize


def _record(arm, value, error=None, controller="tuned"):
    return dict(experiment="stiffness", controller=controller, arm=arm, error=error,
                figures={"deviation_max_mm": value})


def test_the_figures_spread_the_worst_arm_and_the_arms_meeting_the_target():
    records = [_record(a, v) for a, v in enumerate([1.0, 3.0, 1.5, 0.5])]
    records.append(_record(4, 0.1, error="lap never started"))
    (row,) = summarize(records, {"stiffness.deviation_max_mm": {"max": 2.0}})
    assert (row["n"], row["failed"], row["meeting"]) == (5, 1, 3)
    assert (row["min"], row["max"], row["median"]) == (0.5, 3.0, pytest.approx(1.25))
    assert row["worst_arm"] == 4 and row["worst"] is None   # a failed run is the worst


def test_without_failures_the_worst_is_the_furthest_outside_its_target():
    records = [_record(a, v) for a, v in enumerate([1.0, 3.0, 0.5])]
    (high,) = summarize(records, {"stiffness.deviation_max_mm": {"max": 2.0}})
    assert (high["worst_arm"], high["worst"]) == (1, 3.0)
    (low,) = summarize(records, {"stiffness.deviation_max_mm": {"min": 0.8}})
    assert (low["worst_arm"], low["worst"], low["meeting"]) == (2, 0.5, 2)
    (band,) = summarize(records, {"stiffness.deviation_max_mm": {"min": 0.9, "max": 1.1}})
    assert band["worst_arm"] == 1
    (untargeted,) = summarize(records, {})
    assert untargeted["worst_arm"] == 1 and "meeting" not in untargeted


def test_one_row_per_case_and_figure_in_order():
    rows = summarize([_record(0, 1.0, controller="tuned"), _record(0, 2.0, controller=None)], {})
    assert [r["controller"] for r in rows] == [None, "tuned"]
    assert case_name("stiffness", None) == "stiffness"
    assert case_name("stiffness", "tuned") == "stiffness (tuned)"
