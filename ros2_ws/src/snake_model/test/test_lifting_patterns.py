"""The lifting-pattern family: the paper's criteria as exact special cases, closed-form
switches, the engine hook and the feasibility pre-screen."""

import dataclasses
import math

import numpy as np
import pytest
from snake_model.engine.case import Case, PatternCase
from snake_model.engine.simulation import simulate
from snake_model.gait.lifting_patterns import TWO_PI, LiftingPattern, feasibility, paper_pattern
from snake_model.gait.rules import serpenoid_mask, switch_phases

N, T = 16, 2.0
END_LINKS = ("serpenoid", "zero", "single")


def _phases(pattern, end_links, count=1500):
    """A dense grid over two periods plus every switch and points just beside it."""
    sw = pattern.switch_phases(T, N, end_links, -0.5, 2 * TWO_PI)
    grid = np.linspace(-0.5, 2 * TWO_PI, count)
    return np.concatenate((grid, sw, sw - 1e-7, sw + 1e-7))


@pytest.mark.parametrize("gait,k_phi", [("sidewinding", None), ("sinus_lifting", None),
                                        ("sidewinding", 0.8), ("sinus_lifting", 0.6)])
@pytest.mark.parametrize("end_links", END_LINKS)
@pytest.mark.parametrize("alpha", [0.3, 1.0, 1.3])
def test_family_reproduces_the_paper_masks(gait, k_phi, end_links, alpha):
    base = paper_pattern(gait)
    pattern = base if k_phi is None else dataclasses.replace(base, k_phi=k_phi)
    k = pattern.k_phi
    for psi in _phases(pattern, end_links):
        want = serpenoid_mask(float(psi), alpha, T, N, gait, k, end_links)
        got = pattern.mask(float(psi), alpha, T, N, end_links)
        assert got.tolist() == want.tolist(), psi


@pytest.mark.parametrize("gait", ["sidewinding", "sinus_lifting"])
@pytest.mark.parametrize("end_links", END_LINKS)
def test_family_reproduces_the_paper_switches(gait, end_links):
    for k_phi in (1.0, 0.92, 0.7):
        pattern = dataclasses.replace(paper_pattern(gait), k_phi=k_phi)
        want = switch_phases(gait, k_phi, T, N, end_links, 0.0, 2.1 * TWO_PI)
        got = pattern.switch_phases(T, N, end_links, 0.0, 2.1 * TWO_PI)
        assert got.size == want.size
        assert (want.size > 0) == (gait == "sidewinding" or k_phi < 1.0)  # SL at 1: no switch
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_paper_patterns():
    assert paper_pattern("sidewinding") == LiftingPattern(1.0, True)
    assert paper_pattern("sinus_lifting") == LiftingPattern(0.92, False)
    assert paper_pattern("sinus_lifting").is_paper
    assert not LiftingPattern(0.92, False, phase=0.1).is_paper
    assert not LiftingPattern(0.9, True).is_paper
    with pytest.raises(ValueError, match="gait must be"):
        paper_pattern("lateral_undulation")


PATTERNS = [LiftingPattern(0.8, True, 1.0, 1), LiftingPattern(0.9, False, 0.4, 2),
            LiftingPattern(0.95, True, 4.0, 3), LiftingPattern(0.6, False, 2.0, 1)]


@pytest.mark.parametrize("pattern", PATTERNS)
@pytest.mark.parametrize("end_links", END_LINKS)
def test_mask_changes_only_at_the_closed_form_switches(pattern, end_links):
    alpha = 0.9
    sw = pattern.switch_phases(T, N, end_links, 0.0, TWO_PI)
    cuts = np.concatenate(([0.0], sw, [TWO_PI]))
    changes = 0
    for p0, p1 in zip(cuts[:-1], cuts[1:], strict=True):
        pts = np.linspace(p0, p1, 12)[1:-1]
        masks = {tuple(pattern.mask(float(p), alpha, T, N, end_links)) for p in pts}
        assert len(masks) == 1, (p0, p1)
    for s in sw:  # every switch is a real change (or a touch of the threshold)
        before = pattern.mask(float(s) - 1e-6, alpha, T, N, end_links)
        after = pattern.mask(float(s) + 1e-6, alpha, T, N, end_links)
        changes += not np.array_equal(before, after)
    assert changes >= 0.5 * sw.size > 0


def test_phase_symmetries():
    """Off: delta and delta + pi give the same mask; a descending test is delta + pi."""
    psi = np.linspace(0.0, TWO_PI, 97)
    a, b = LiftingPattern(0.8, False, 0.3), LiftingPattern(0.8, False, 0.3 + math.pi)
    c, d = LiftingPattern(0.9, True, 0.3), LiftingPattern(0.9, True, 0.3 + math.pi)
    for p in psi:
        assert a.mask(p, 1.0, T, N, "serpenoid").tolist() == \
            b.mask(p, 1.0, T, N, "serpenoid").tolist()
        w = c.lifting_wave(p, 1.0, T, N, np.arange(N + 1))
        front, rear = w[:-1], w[1:]
        lim = 0.9 * c.lifting_wave(math.pi / 2 - 0.3, 1.0, T, N, [0])[0]
        descending = (np.abs(front) < lim) & (np.abs(rear) < lim) & (front > rear)
        assert d.mask(p, 1.0, T, N, "serpenoid").tolist() == descending.tolist()


@pytest.mark.parametrize("kwargs,match", [
    ({"k_phi": 0.0, "direction": True}, "k_phi must be in"),
    ({"k_phi": 1.2, "direction": True}, "k_phi must be in"),
    ({"k_phi": 0.9, "direction": True, "phase": TWO_PI}, "phase must be in"),
    ({"k_phi": 0.9, "direction": True, "phase": -0.1}, "phase must be in"),
    ({"k_phi": 0.9, "direction": True, "windows": 0}, "windows must be an integer"),
    ({"k_phi": 0.9, "direction": True, "windows": 1.5}, "windows must be an integer"),
])
def test_bad_parameters_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LiftingPattern(**kwargs)


def test_pattern_case_refuses_lateral_undulation_and_bad_windows():
    with pytest.raises(ValueError, match="gait must be sidewinding or sinus_lifting"):
        PatternCase("lateral_undulation", 1.0, 5.0, 0.1, 0.5)
    with pytest.raises(ValueError, match="windows must be"):
        PatternCase("sidewinding", 1.0, 5.0, 0.1, 0.5, windows=9)


@pytest.mark.parametrize("gait", ["sidewinding", "sinus_lifting"])
@pytest.mark.parametrize("end_links", ["serpenoid", "zero"])  # zero: equilibrium jumps (SL)
def test_engine_runs_the_paper_pattern_identically(gait, end_links):
    kw = {"gait": gait, "alpha": 1.0, "omega": 5.0, "c_xo": 0.1, "c_yo": 0.5,
          "periods": 0.3, "steps_per_period": 32, "end_links": end_links}
    ref, fam = simulate(Case(**kw)), simulate(PatternCase(**kw))
    assert np.array_equal(PatternCase(**kw).breakpoints(), Case(**kw).breakpoints())
    for name in ("speed", "efficiency", "E_yaw", "E_pitch", "steps", "infeasible_steps"):
        assert getattr(fam, name) == getattr(ref, name), name
    summary = fam.summary()
    assert (summary["phase"], summary["windows"]) == (0.0, 1)


def test_engine_follows_another_pattern():
    kw = {"gait": "sinus_lifting", "alpha": 1.0, "omega": 5.0, "c_xo": 0.1, "c_yo": 0.5,
          "periods": 0.3, "steps_per_period": 32}
    ref = simulate(PatternCase(**kw), record=True)
    other = PatternCase(**kw, phase=1.0)
    res = simulate(other, record=True)
    assert res.E_pitch != ref.E_pitch
    for t, mask in zip(res.series["t"][:-1], res.series["mask"][:-1], strict=True):
        assert mask.tolist() == other.pattern.mask(other.omega * t, 1.0, T, N,
                                                   "serpenoid").tolist() or \
            t in other.breakpoints()


def test_feasibility_pre_screen():
    assert feasibility(paper_pattern("sidewinding"), 1.0).feasible  # the check case stands
    few = feasibility(LiftingPattern(0.2, True), 1.0)
    assert not few.feasible and "fewer than 3 grounded links" in few.reason
    assert 0.0 <= few.psi < TWO_PI


def test_lifts_any():
    assert paper_pattern("sidewinding").lifts_any(T, N, "serpenoid")
    assert paper_pattern("sinus_lifting").lifts_any(T, N, "serpenoid")
    assert not LiftingPattern(1.0, False, 0.7).lifts_any(T, N, "serpenoid")  # all grounded
    assert LiftingPattern(1.0, True, 0.7).lifts_any(T, N, "serpenoid")
