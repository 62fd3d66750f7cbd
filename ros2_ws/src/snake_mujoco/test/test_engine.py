"""Checks of the 3D runs that must hold whatever the planar model says: momentum without
friction, bit-identical repeats, time-step convergence at the default step, and the viscous
law's normal forces taken from the previous step (against a second pass)."""

import numpy as np
import pytest
from snake_model.engine.case import Case
from snake_mujoco.engine import Options3D, run
from snake_mujoco.model import DT, ModelOptions
from snake_mujoco.simulation import simulate

CHECK = Case("sidewinding", 1.0, 5.0, 0.1, 0.5, periods=1.0)  # the check case, one period
FIGURES = ("speed", "efficiency", "E_yaw", "E_pitch")


def _opts(dt: float = DT, **kw) -> Options3D:
    return Options3D(model=ModelOptions(dt=dt, **kw))


def _drift(dt: float) -> float:
    """Largest change of the horizontal linear momentum over a frictionless run, relative to
    the total mass times the fastest link's speed."""
    case = Case("lateral_undulation", 1.0, 2.0, 0.1, 0.5, periods=0.5)  # law none: no friction
    rec = run(case, _opts(dt, law="none"))
    scale = case.robot.total_mass * rec.speed_xy.max()
    return float(np.abs(rec.momentum - rec.momentum[0]).max() / scale)


def test_momentum_conserved_without_friction() -> None:
    """No horizontal external force: the horizontal momentum stays put up to the first-order
    error of MuJoCo's semi-implicit Euler step in joint coordinates, which halves with dt
    (measured 1.5e-3, 7.7e-4, 3.9e-4, 1.9e-4 at dt = 2, 1, 0.5, 0.25 ms; it oscillates with
    the gait, it does not accumulate)."""
    coarse, fine = _drift(DT), _drift(DT / 2)
    assert coarse < 2e-3
    assert fine == pytest.approx(coarse / 2, rel=0.1)


def test_repeat_is_bit_identical() -> None:
    case = Case("sinus_lifting", 1.0, 5.0, 0.1, 0.5, periods=0.3)
    a, b = run(case), run(case)
    for key in ("tau_yaw", "tau_pitch", "p", "cm", "rate_yaw", "clearance"):
        assert np.array_equal(getattr(a, key), getattr(b, key)), key


@pytest.mark.parametrize("gait", ["lateral_undulation", "sidewinding", "sinus_lifting"])
def test_dt_convergence_at_the_default_step(gait: str) -> None:
    """Halving the step (contact softness and servos unchanged) moves the figures of the check
    case by less than 2 % for lateral undulation (E_yaw 1.2 %) and 5 % for the lifting
    gaits, whose lifts and touch-downs make the normal forces jump within a few steps.
    Sinus-lifting at 2 / 1 / 0.5 / 0.25 ms: speed 0.1555 / 0.1517 / 0.1498 / 0.1490 m/s,
    E_yaw 2.631 / 2.371 / 2.301 / 2.280 J, E_pitch 0.751 / 0.668 / 0.655 / 0.654 J. A figure
    under 1e-6 of E_total (lateral undulation's E_pitch, servo noise) is not compared."""
    case = Case(gait, 1.0, 5.0, 0.1, 0.5, periods=1.0)
    a = simulate(case, _opts(DT)).summary()
    b = simulate(case, _opts(DT / 2)).summary()
    tol = 2e-2 if gait == "lateral_undulation" else 5e-2
    for key in FIGURES:
        if b[key] > 1e-6 * b["E_total"]:
            assert abs(a[key] / b[key] - 1.0) < tol, (key, a[key], b[key])


def test_previous_step_normal_forces_do_not_matter() -> None:
    """The viscous law takes p from the previous step's solve. Against a second pass (p of
    this step) the figures of sidewinding's check case differ by less than the step's own
    error (halving the step moves them by up to 5 %, test above): measured 0.9 % at 1 ms, and
    the difference shrinks with the step."""
    def gap(dt: float) -> float:
        a = simulate(CHECK, _opts(dt)).summary()
        b = simulate(CHECK, Options3D(model=ModelOptions(dt=dt), p_source="second_pass")
                     ).summary()
        return max(abs(a[k] / b[k] - 1.0) for k in FIGURES)

    coarse, fine = gap(DT), gap(DT / 2)
    assert coarse < 2e-2
    assert fine < coarse


def test_bad_options_name_the_parameter() -> None:
    with pytest.raises(ValueError, match="p_source"):
        Options3D(p_source="next")
    with pytest.raises(ValueError, match="friction"):
        ModelOptions(law="dry")
    with pytest.raises(ValueError, match="dt"):
        ModelOptions(dt=0.5)


def test_a_lifting_pattern_runs_in_3d() -> None:
    """Any member of lifting_patterns drives the pitch joints (PatternCase's mask and
    switches): its lifted links leave the floor, its grounded ones carry the weight."""
    from snake_model.engine.case import PatternCase

    case = PatternCase("sinus_lifting", 1.0, 2.0, 0.1, 0.5, periods=0.5, k_phi=0.92,
                       phase=0.5)
    s = simulate(case).summary()
    assert s["status"] == "ok" and s["distance"] > 0
    assert s["clearance_mean"] > 0.0 and s["lifted_touching"] < 0.2
    assert s["E_pitch"] > 0
