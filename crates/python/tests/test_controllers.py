"""The controller names are the simulator's (the CLI's and the sweeps'), and each runs the
allocation and reference it names."""

import pytest

import multiaxle

# A turn on low friction, where the allocations differ: 40 km/h, 15° step steer on μ 0.4.
TURN = dict(scenario="step-steer-40kmh-mu04", duration_s=2.5)


def test_the_names_are_those_of_the_cli():
    # `multiaxle simulate --help` lists the same: the one table in the simulator.
    assert multiaxle.CONTROLLERS == ["edrive", "edrive-wls", "edrive-wls-grip", "edrive-wear", "mdrive"]
    assert multiaxle.REFERENCES == ["paper", "friction-limited"]


@pytest.mark.parametrize(
    "controller, drive, allocation",
    [
        ("edrive", "edrive", "rule_based"),
        ("edrive-wls", "edrive", "wls"),
        ("edrive-wls-grip", "edrive", "wls_grip"),
        ("edrive-wear", "edrive", "wear_aware_wls"),
        ("mdrive", "mdrive", "rule_based"),
    ],
)
def test_each_name_runs_the_allocation_it_names(controller, drive, allocation):
    r = multiaxle.simulate(controller=controller, **TURN)
    assert r.summary["controller"] == drive
    assert r.summary["allocation"] == allocation
    assert r.summary["reference"] == "paper"
    sim = multiaxle.Simulation(controller=controller, **TURN)
    assert sim.controller == controller and repr(sim).startswith(f'Simulation(controller="{controller}"')


def test_the_allocations_and_references_change_the_run():
    rms = {
        c: multiaxle.simulate(controller=c, **TURN).summary["rms_yaw_rate_error_radps"]
        for c in ["edrive", "edrive-wls", "edrive-wls-grip", "edrive-wear"]
    }
    assert len(set(rms.values())) == 4, rms
    fl = multiaxle.simulate(controller="edrive-wls", reference="friction-limited", **TURN)
    # This turn stays below the friction limit of the reference, so only its name is checked.
    assert fl.summary["reference"] == "friction_limited"
    # A wear weight changes only the wear-aware allocation's run.
    heavy = multiaxle.simulate(controller="edrive-wear", wear_weight=10.0, **TURN)
    assert heavy.summary["total_friction_work_j"] != multiaxle.simulate(controller="edrive-wear", **TURN).summary["total_friction_work_j"]


def test_a_stepped_run_with_a_named_allocation_is_simulate():
    sim = multiaxle.Simulation(controller="edrive-wls-grip", **TURN)
    while sim.running:
        sim.step()
    assert sim.finish().summary == multiaxle.simulate(controller="edrive-wls-grip", **TURN).summary


def test_an_unknown_name_lists_the_valid_ones():
    with pytest.raises(ValueError) as e:
        multiaxle.Simulation(controller="edrive-lqp", **TURN)
    for name in multiaxle.CONTROLLERS:
        assert name in str(e.value)
    with pytest.raises(ValueError, match=r"reference: .*one of paper, friction-limited"):
        multiaxle.simulate(reference="esc", **TURN)
