"""The figures of the reproduce experiments (panda_sim.experiments.metrics) and its plan."""
import numpy as np
import pytest

from panda_sim.experiments import metrics as em
from panda_sim.experiments import plan
from panda_sim.experiments import thesis_results
from panda_sim.experiments.plan import NAMES, experiments, trapezoid_layers


def test_rms_and_window_mean():
    assert em.rms([3.0, -3.0, 3.0]) == pytest.approx(3.0)
    t = np.linspace(0.0, 2.0, 201)
    x = np.where(t < 1.0, 0.0, 5.0)
    assert em.window_mean(t, x, 1.2, 2.0) == pytest.approx(5.0)
    with pytest.raises(ValueError):
        em.window_mean(t, x, 3.0, 4.0)


def test_detection_ratio_of_the_thesis_table():
    # Fig. 4.9's -200 N row: 90.9 % along z, y leaks 25.6 % (the text's "27 %")
    along, leak = em.detection_ratio(thesis_results.FIG_4_9_DETECTED_N[(0.0, 0.0, -200.0)],
                                     (0.0, 0.0, -200.0))
    assert along == pytest.approx(181.709 / 200, rel=1e-4)
    assert leak == pytest.approx(51.145 / 200, rel=1e-4)
    with pytest.raises(ValueError):
        em.detection_ratio([1.0, 0.0, 0.0], [0.0, 0.0, 0.0])


def test_velocity_and_operator_work_of_a_constant_push():
    # 10 N along y while moving at 0.2 m/s for 1 s: 2 J
    t = np.linspace(0.0, 1.0, 1001)
    x = np.stack([np.zeros_like(t), 0.2 * t, np.zeros_like(t)], axis=1)
    f = np.tile([0.0, 10.0, 0.0], (t.size, 1))
    v = em.velocity_from_positions(t, x)
    np.testing.assert_allclose(v[:, 1], 0.2, atol=1e-9)
    assert em.operator_work_j(t, f, v) == pytest.approx(2.0, rel=1e-6)
    # against the motion the work is negative
    assert em.operator_work_j(t, -f, v) == pytest.approx(-2.0, rel=1e-6)
    # a state published twice with one stamp (paused simulator) gives no inf/nan
    t2, x2 = np.insert(t, 500, t[500]), np.insert(x, 500, x[500], axis=0)
    v2 = em.velocity_from_positions(t2, x2)
    assert np.isfinite(v2).all()
    np.testing.assert_allclose(v2[:, 1], 0.2, atol=1e-9)


def test_tracking_and_contour_errors():
    t = np.linspace(0.0, 1.0, 101)
    circle = np.stack([np.zeros_like(t), np.cos(2 * np.pi * t), np.sin(2 * np.pi * t)], 1)
    lagging = np.stack([np.zeros_like(t), np.cos(2 * np.pi * (t - 0.05)),
                        np.sin(2 * np.pi * (t - 0.05))], 1)
    track = em.tracking_errors_m(t, circle, t, lagging)
    assert track.max() == pytest.approx(2 * np.sin(np.pi * 0.05), rel=1e-2)
    dense = np.stack([np.zeros(2001), np.cos(np.linspace(0, 2 * np.pi, 2001)),
                      np.sin(np.linspace(0, 2 * np.pi, 2001))], 1)
    assert em.contour_errors_m(lagging, dense).max() < 1e-5  # a lag keeps the shape
    inner = 0.9 * lagging
    np.testing.assert_allclose(em.contour_errors_m(inner, dense), 0.1, atol=1e-5)


def test_sphere_distance_sign():
    d = em.distance_to_sphere_surface_m([[0.3, 0, 0], [0.6, 0, 0]], [0, 0, 0], 0.5)
    np.testing.assert_allclose(d, [-0.2, 0.1])


def test_push_figures_of_a_mass_pushed_then_coasting():
    # 1 kg, no friction, 20 N for 0.5 s then released: x = 10 t^2 up to 2.5 m... then coasts
    dt = 1e-3
    t = np.arange(0.0, 1.0, dt)
    a = np.where(t < 0.5, 20.0, 0.0)
    v = np.cumsum(a) * dt
    y = np.cumsum(v) * dt
    x = np.stack([np.zeros_like(t), y, np.zeros_like(t)], 1)
    f = np.stack([np.zeros_like(t), a, np.zeros_like(t)], 1)
    pf = em.push_figures(t, f, x, release_s=0.5)
    assert pf.peak_speed_mps == pytest.approx(10.0, rel=1e-2)
    assert pf.work_j == pytest.approx(0.5 * 1.0 * 10.0 ** 2, rel=2e-2)  # kinetic energy
    assert pf.overshoot_m == pytest.approx(10.0 * 0.5, rel=2e-2)       # coasting 0.5 s
    assert pf.force_to_move_10cm_n == pytest.approx(20.0)
    # a tool that never gets 10 cm away
    still = em.push_figures(t, f, np.zeros_like(x), release_s=0.5)
    assert still.force_to_move_10cm_n is None and still.overshoot_m == 0.0


def test_step_interval_and_first_time():
    t = np.linspace(0, 3, 301)
    f = np.where((t >= 1.0) & (t <= 2.0), 5.0, 0.0)
    on, off = em.step_interval_s(t, f, 0.5)
    assert on == pytest.approx(1.0) and off == pytest.approx(2.0)
    assert em.step_interval_s(t, 0 * f, 0.5) == (None, None)
    assert em.first_time(t, t > 1.5) == pytest.approx(1.51)
    assert em.first_time(t, t > 5) is None


def test_trapezoid_layers_sum_to_the_profile():
    layers = trapezoid_layers(50.0, 1.0, 0.3, 0.1, layers=10)
    def total(ts):
        return sum(share for start, dur, share in layers if start <= ts < start + dur)
    assert total(1.05) == pytest.approx(30.0)       # half way up the ramp: 6 of 10 layers
    assert total(1.2) == pytest.approx(50.0)        # holding
    assert total(0.99) == 0.0 and total(1.51) == 0.0
    with pytest.raises(ValueError):
        trapezoid_layers(10.0, 0.0, -1.0, 0.1)


def test_plan_has_the_six_experiments_and_short_versions():
    full, short = experiments(), experiments(short=True)
    assert [e.name for e in full] == list(NAMES) == [e.name for e in short]
    for e in short:
        assert len(e.runs) == 1, e.name
    fd = full[0]
    assert len(fd.runs[0].params["forces"]) == len(thesis_results.FIG_4_9_DETECTED_N)
    # the realistic force trials: one simulator per trial, each with its own plant and noise seed
    for config in ("Panda limits", plan.LIFTED_LABEL):
        real = [r for r in fd.runs if r.label == plan.on_plant(config, plan.REALISTIC)]
        seeds = [(r.args["plant_seed"], r.args["torque_sensor_noise_seed"]) for r in real]
        assert len(real) == 5 and len(set(seeds)) == 5, seeds
        assert sorted(r.params["first_trial"] for r in real) == list(range(5))
        ideal = [r for r in fd.runs if r.label == plan.on_plant(config, plan.IDENTIFIED)]
        assert len(ideal) == 1 and ideal[0].args["plant"] == plan.IDENTIFIED
    for e in full:
        plants = {r.args["plant"] for r in e.runs}
        assert plants == {plan.IDENTIFIED, plan.REALISTIC}, e.name  # ideal and realistic rows
        for r in e.runs:
            assert r.args["lockstep"] == "true" and r.args["rviz"] == "false"
            assert plan.PLANT_LABEL[r.args["plant"]] in r.label
            if r.args.get("lift_limits_unphysical") == "true":
                assert plan.LIFTED_LABEL in r.label, r.label
    for e in short:  # the tests: the realistic plant, the figure the docs claim
        assert e.runs[0].args["plant"] == plan.REALISTIC, e.name


def test_the_thesis_compliance_runs_with_the_texts_and_the_appendix_codes_sign():
    """Every run of the thesis compliance has its twin with the other k_smoothen, the same
    otherwise, each labelled with its sign's source."""
    from panda_sim.features.controller.controller_parameters import PROFILES
    assert PROFILES["thesis_text"]().k_smoothen == 0.1      # the text's sign is the profile's
    assert PROFILES["appendix_code"]().k_smoothen == -0.1   # and the appendix code's
    signs = dict(plan.THESIS_COMPLIANCE_SIGNS)
    assert {float(k) for k in signs.values()} == {0.1, -0.1}
    found = 0
    for e in experiments():
        runs = [r for r in e.runs if r.args.get("compliance_profile") == "thesis_text"]
        for r in runs:
            sign = next(s for s in signs if f"({s}: k_smoothen" in r.label)
            assert float(r.args["k_smoothen"]) == float(signs[sign]), r.label
            other = next(s for s in signs if s != sign)
            twin = [t for t in runs if t.args == dict(r.args, k_smoothen=signs[other])]
            assert len(twin) == 1 and f"({other}: k_smoothen" in twin[0].label, r.label
            assert twin[0].params == r.params
            found += 1
    assert found == 12, found      # stiffness 2 x 2 plants, force control, hand guiding; x 2
    assert [e.name for e in experiments(run_order=True)] == list(plan.RUN_ORDER)
    with pytest.raises(ValueError):
        experiments(only=["nope"])
