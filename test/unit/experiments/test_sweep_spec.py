"""A sweep's spec: each arm's draws from its spawned seed (not the arm count's), the plant they
rebuild, a bad spec named."""
import json

import numpy as np
import pytest

from panda_sim.experiments import sweep_spec
from panda_sim.model.panda_model import IDENTIFIED_INERTIALS
from panda_sim.sim import plants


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


def test_a_bad_spec_is_named():
    for bad, text in ((dict(experiments=["circle"]), "experiment 'circle'"),
                      (dict(controllers=["nope"]), "neither a profile"),
                      (dict(controllers=["no_such_module:f"]), "no_such_module"),
                      (dict(distributions=dict(payload_kg=[1.0, 0.0])), "payload_kg"),
                      (dict(targets={"stiffness.speed": {"max": 1}}), "stiffness.speed"),
                      (dict(colour="red"), "colour")):
        with pytest.raises(ValueError, match=text):
            small_spec(**bad)
