"""The dynamic_reconfigure set the impedance interface serves is the compliance law's declaration."""
from panda_sim.features import cartesian_impedance as ci


def test_the_dynamic_reconfigure_set_is_the_laws_declaration():
    from panda_sim.cfg import compliance_paramConfig as cfg
    for name, (default, low, high, _unit) in ci.COMPLIANCE_PARAMETERS.items():
        assert (cfg.defaults[name], cfg.min[name], cfg.max[name]) == (default, low, high)
    assert set(cfg.defaults) == set(ci.COMPLIANCE_PARAMETERS)
