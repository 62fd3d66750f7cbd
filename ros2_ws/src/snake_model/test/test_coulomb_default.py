"""The Coulomb default is the converged law (issue 17): a Coulomb case that names no integrator
runs the set-valued step (epsilon = 0) at 2048 steps per period, the setting at which every
check case lies within 1e-3 of its limit (docs/model.md, "The epsilon -> 0 limit"); an implicit
integrator without its own steps takes those steps, RK4 its own 128; the viscous law is RK4 at
128 as before."""

import pytest
from snake_model.engine.case import Case
from snake_model.engine.simulation import simulate

LU = ("lateral_undulation", 0.5, 5.0, 0.1, 0.5)


def test_a_coulomb_case_without_an_integrator_runs_the_set_valued_step_at_2048():
    c = Case(*LU, friction="coulomb")
    assert (c.integrator, c.steps_per_period) == ("set-valued", 2048)
    assert c == Case(*LU, friction="coulomb", integrator="set-valued", steps_per_period=2048)


@pytest.mark.parametrize("integrator,steps", [("implicit", 2048), ("set-valued", 2048),
                                              ("rk4", 128)])
def test_each_integrator_without_steps_takes_its_own(integrator, steps):
    c = Case(*LU, friction="coulomb", integrator=integrator)
    assert (c.integrator, c.steps_per_period) == (integrator, steps)


def test_given_steps_are_kept():
    assert Case(*LU, friction="coulomb", steps_per_period=512).steps_per_period == 512
    assert Case(*LU, friction="coulomb", integrator="rk4",
                steps_per_period=512).steps_per_period == 512


def test_the_viscous_case_is_rk4_at_128_and_takes_no_implicit_step():
    v = Case(*LU)
    assert (v.friction, v.integrator, v.steps_per_period) == ("viscous", "rk4", 128)
    assert v == Case(*LU, friction="viscous", integrator="rk4", steps_per_period=128)
    for integrator in ("implicit", "set-valued"):
        with pytest.raises(ValueError, match="coulomb"):
            Case(*LU, integrator=integrator)


def test_the_default_coulomb_run_is_the_set_valued_run():
    """A short run at the default gives the explicit set-valued run's figures, to the bit."""
    short = {"periods": 0.2, "friction": "coulomb"}
    a = simulate(Case(*LU, **short)).summary()
    b = simulate(Case(*LU, **short, integrator="set-valued", steps_per_period=2048)).summary()
    assert a == b
