"""Converged everywhere (docs/model.md, Convergence): on a grid of every gait x end-link
convention x alpha x omega, in environments (b) and (g), the default step and a step eight
times finer agree within 1e-4 relative on speed, efficiency, E_yaw and E_pitch.

"Eight times finer" tightens both limits of the step: h_max = period / steps_per_period and the
friction cap STABILITY m / max(c_y), which is the one that binds at omega = 0.2 rad/s.

No instant of the grid is infeasible (T = 2, n = 16: every shape of these masks stands), and
the test checks it: an infeasible instant makes the engine drop the lifted links (all grounded,
tau_hat = 0), a jump at a boundary that depends on alpha and is not a breakpoint, so such a case
would converge at first order only and its infeasible_steps count depends on the step.
"""

import itertools

import numpy as np
import pytest
from snake_model.engine.case import STEPS_PER_PERIOD, Case
from snake_model.engine.simulation import simulate
from snake_model.gait.grounding import END_LINKS, GAITS, JUMP_STEP
from snake_model.gait.serpenoid import serpenoid
from snake_model.physics.environments import ENVIRONMENTS
from snake_model.physics.statics import EquilibriumSolver

ALPHAS = (0.3, 0.7, 1.2)
OMEGAS = (0.2, 5.0, 30.0)
ENVS = ("b", "g")
FIGURES = ("speed", "efficiency", "E_yaw", "E_pitch")
REFINE = 8
REL = 1e-4


def relative_changes(gait: str, end_links: str, alpha: float, omega: float, env: str,
                     refine: int = REFINE) -> tuple[dict, dict, dict]:
    """|fine - default| / |fine| of each figure, and the two summaries (default, fine)."""
    import snake_model.physics.tracking as tracking

    c_xo, c_yo = ENVIRONMENTS[env]
    case = dict(gait=gait, alpha=alpha, omega=omega, c_xo=c_xo, c_yo=c_yo, end_links=end_links)
    base = simulate(Case(**case)).summary()
    stability = tracking.STABILITY
    tracking.STABILITY = stability / refine
    try:
        fine = simulate(Case(**case, steps_per_period=refine * STEPS_PER_PERIOD)).summary()
    finally:
        tracking.STABILITY = stability
    rel = {k: abs(fine[k] - base[k]) / abs(fine[k]) if fine[k] != 0.0 else abs(base[k])
           for k in FIGURES}
    return rel, base, fine


@pytest.mark.slow
@pytest.mark.parametrize(("gait", "end_links", "alpha", "omega"),
                         list(itertools.product(GAITS, END_LINKS, ALPHAS, OMEGAS)))
def test_default_step_converged(gait, end_links, alpha, omega):
    for env in ENVS:
        rel, base, fine = relative_changes(gait, end_links, alpha, omega, env)
        assert base["infeasible_steps"] == 0 and fine["infeasible_steps"] == 0, (env, base)
        assert fine["steps"] > 0.5 * REFINE * base["steps"]  # both step limits tightened
        bad = {k: v for k, v in rel.items() if not v < REL}
        assert not bad, f"env {env}: relative change {bad} (default {base}, fine {fine})"


NAMED = dict(gait="sinus_lifting", alpha=1.0, omega=5.0, c_xo=0.1, c_yo=0.5, end_links="zero")


def test_equilibrium_jump_is_a_breakpoint():
    """Sinus-lifting, 'zero' ends: at psi = 3 pi/8 links 2, 6, 10, 14 lie on the centre line
    with the CM, and the minimum-norm pitch torques of the mask 1100010001000100 change branch
    (p_1 = 0 before, > 0 after): the phase is a breakpoint, read one-sidedly by each piece."""
    case = Case(**NAMED)
    psi = 3.0 * np.pi / 8.0
    t = psi / case.omega
    mask = case.mask(t)
    assert "".join("1" if g else "0" for g in mask) == "1100010001000100"
    r = case.robot
    solver = EquilibriumSolver(r.n, r.m, r.l, r.g)
    power = []
    for side in (-1.0, 1.0):
        phi, phi_dot, _ = serpenoid(psi + side * JUMP_STEP, 1.0, case.alpha, case.T, case.links)
        eq = solver.solve(phi, mask, phi_dot)
        assert eq.solved
        power.append(float(np.sum(eq.tau_hat**2)))
    assert power[0] > 1.2 * power[1]  # a jump of the integrand, not a kink
    bp = case.breakpoints()
    k = int(np.argmin(np.abs(bp - t)))
    assert bp[k] == pytest.approx(t, rel=1e-12)
    lo, hi = case.equilibrium_window(bp[k - 1], bp[k])
    assert (lo, hi) == (bp[k - 1], pytest.approx(bp[k] - JUMP_STEP / case.omega, rel=1e-12))
    lo, hi = case.equilibrium_window(bp[k], bp[k + 1])
    assert lo == pytest.approx(bp[k] + JUMP_STEP / case.omega, rel=1e-12) and hi == bp[k + 1]


def test_named_case_pitch_energy_converged():
    """A case that once went wrong: E_pitch 0.25063 J at 128 steps per period, 0.25098 J at 2048
    (1.4e-3 apart, first order) while the jump fell inside an RK4 step."""
    base = simulate(Case(**NAMED))
    fine = simulate(Case(**NAMED, steps_per_period=REFINE * STEPS_PER_PERIOD))
    assert base.E_pitch == pytest.approx(0.251038, rel=1e-5)
    assert fine.E_pitch == pytest.approx(base.E_pitch, rel=1e-5)
    assert fine.E_yaw == pytest.approx(base.E_yaw, rel=1e-4)
