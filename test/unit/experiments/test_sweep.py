"""The sweep: a spec's arms drawn from SeedSequence(root).spawn as plain numbers, a plant file
that builds the arm, records that a rerun skips, a user's own controller swept on 4 arms, the
report (targets, worst arm, plots, the docs page), the replay's command, and the same records
from the local pool and from Ray (a local Ray of 2 CPUs, not local mode)."""
import io
import json
import os

import numpy as np
import pytest

from panda_sim.experiments import sweep_cli, sweep_report, sweep_run, sweep_spec
from panda_sim.model.panda_model import IDENTIFIED_INERTIALS
from panda_sim.sim import plants

USER = "panda_sim.experiments.sweep_example_controller:damp_hand"


def small_spec(**kw):
    d = dict(arms=4, root_seed=11, experiments=["stiffness"], controllers=["tuned"],
             distributions=dict(payload_kg=[0.0, 0.5], friction_scale=[0.7, 1.3],
                                command_latency_states=[0, 1]),
             targets={"stiffness.deviation_max_mm": {"max": 2.0}})
    d.update(kw)
    return sweep_spec.spec_from_dict(d)


def test_an_arm_s_draws_come_from_its_spawned_seed_and_rebuild_the_same_plant():
    spec = small_spec()
    a = sweep_spec.draw_arm(spec, 2)
    assert a == sweep_spec.draw_arm(small_spec(arms=50), 2)          # not the arm count's
    assert small_spec(arms=50).digest == spec.digest != small_spec(root_seed=12).digest
    assert a != sweep_spec.draw_arm(spec, 3)
    child = np.random.SeedSequence(11).spawn(3)[2]
    assert a["noise_seed"] == int(child.generate_state(1)[0])
    assert 0.0 <= a["payload_kg"] <= 0.5 and a["command_latency_states"] in (0, 1)
    assert json.loads(json.dumps(a)) == a
    plant = plants.plant_from_draws(sweep_spec.plant_file_of(a))
    m = IDENTIFIED_INERTIALS["panda_link3"].mass_kg * a["mass_factor"]["panda_link3"]
    assert plant.inertials["panda_link3"].mass_kg == pytest.approx(m)
    assert plant.identified_friction == pytest.approx(a["friction_scale"])
    assert plant.model_inertials is IDENTIFIED_INERTIALS and plant.seed == a["noise_seed"]


def test_a_plant_file_of_nominal_numbers_is_the_identified_arm_and_bad_ones_are_named():
    links = plants.PERTURBED_LINKS
    nominal = dict(mass_factor={k: 1.0 for k in links}, inertia_factor={k: 1.0 for k in links},
                   com_offset_m={k: [0.0, 0.0, 0.0] for k in links}, payload_kg=0.0,
                   friction_scale=1.0, static_friction_scale=1.0, torque_noise_std_nm=0.0,
                   torque_bias_nm=[0.0] * 7, velocity_noise_std_radps=0.0, noise_seed=3)
    p = plants.plant_from_draws(nominal)
    assert p.inertials == IDENTIFIED_INERTIALS
    assert np.allclose(p.static_friction.breakaway_nm, plants.REALISTIC_BREAKAWAY_NM)
    with pytest.raises(ValueError, match="missing"):
        plants.plant_from_draws({k: v for k, v in nominal.items() if k != "payload_kg"})
    with pytest.raises(ValueError, match="panda_link2"):
        plants.plant_from_draws(dict(nominal, mass_factor=dict(nominal["mass_factor"],
                                                               panda_link2=-1.0)))


def test_a_bad_spec_is_named():
    for bad, text in ((dict(experiments=["circle"]), "experiment 'circle'"),
                      (dict(controllers=["nope"]), "neither a profile"),
                      (dict(controllers=["no_such_module:f"]), "no_such_module"),
                      (dict(distributions=dict(payload_kg=[1.0, 0.0])), "payload_kg"),
                      (dict(targets={"stiffness.speed": {"max": 1}}), "stiffness.speed"),
                      (dict(colour="red"), "colour")):
        with pytest.raises(ValueError, match=text):
            small_spec(**bad)


def test_a_latency_delays_the_answers_by_whole_states():
    delayed = sweep_run.DelayedController(lambda snap: snap, 2)
    assert [delayed(i) for i in range(5)] == [None, None, 0, 1, 2]


def test_a_user_s_controller_swept_on_4_arms_then_reported_and_a_rerun_skips(tmp_path):
    spec = small_spec(controllers=[USER, "tuned"])
    out = str(tmp_path / "sweep")
    console = io.StringIO()
    n = sweep_run.run_sweep(spec, out, "c0ffee", jobs=2, stream=console)
    records = sweep_run.read_records(out)
    assert n == len(records) == 8
    user = [r for r in records if r["controller"] == USER]
    assert sorted(r["arm"] for r in user) == [0, 1, 2, 3]
    assert all(r["error"] is None and r["figures"]["deviation_max_mm"] > 0.0 for r in user)
    assert all(r["commit"] == "c0ffee" and r["spec_digest"] == spec.digest for r in records)
    assert all(r["draws"] == sweep_spec.draw_arm(spec, r["arm"]) for r in records)
    assert "4/4 arms" in console.getvalue() and "min left" in console.getvalue()
    assert sweep_run.run_sweep(spec, out, "c0ffee", jobs=2) == 0
    assert sweep_run.tasks_to_run(small_spec(arms=5, controllers=[USER, "tuned"]), out,
                                  "c0ffee")[0]["arm"] == 4                # only the new arm
    doc = str(tmp_path / "docs" / "robustness.md")
    text = sweep_report.write_report(out, doc=doc)
    assert "stiffness (tuned): deviation_max_mm <= 2 on" in text and "c0ffee" in text
    assert os.path.exists(tmp_path / "docs" / "robustness" / "stiffness.deviation_max_mm.png")
    rows = sweep_report.summarize(records, spec.targets)
    tuned = next(r for r in rows if r["controller"] == "tuned"
                 and r["figure"] == "deviation_max_mm")
    assert tuned["meeting"] == 4 and tuned["worst"] == tuned["max"]
    cmd = sweep_cli.replay_command(out, 3, ["gui:=true"])
    assert cmd[:3] == ["roslaunch", "panda_sim", "sim.launch"] and cmd[-1] == "gui:=true"
    assert plants.load_plant_file(cmd[3].split(":=", 1)[1]).seed == \
        sweep_spec.draw_arm(spec, 3)["noise_seed"]


def test_the_local_pool_and_ray_give_the_same_records(tmp_path):
    import ray
    spec = small_spec()
    local, remote = str(tmp_path / "local"), str(tmp_path / "ray")
    sweep_run.run_sweep(spec, local, "c0ffee", jobs=2)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        sweep_run.run_sweep(spec, remote, "c0ffee", engine="ray")
    finally:
        ray.shutdown()
    a = sorted((sweep_run.comparable(r) for r in sweep_run.read_records(local)),
               key=sweep_run.record_key)
    b_records = sweep_run.read_records(remote)
    b = sorted((sweep_run.comparable(r) for r in b_records), key=sweep_run.record_key)
    assert len(a) == 4 and a == b
    assert len({r["pid"] for r in b_records}) >= 2
    assert os.getpid() not in {r["pid"] for r in b_records}
