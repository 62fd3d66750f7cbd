"""Grounding rules on hand-worked cases the other gait tests do not reach: the end joints of
eq 54, the lifting wave read as a mask (mask_of_wave), lateral undulation's masks as masks (n
booleans), lifts_any on a rule that lifts only in two narrow windows a period, jump phases in a
window below zero, and the messages of a refused gait."""

import math

import numpy as np
import pytest
from snake_model.gait.grounding import (
    _sinusoid_roots,
    end_joint_angles,
    equilibrium_jump_phases,
    grounded_links,
)
from snake_model.gait.lifting_patterns import LiftingPattern, paper_pattern
from snake_model.gait.rules import ALL_GROUNDED, AllGrounded, grounding_rule
from snake_model.gait.serpenoid import serpenoid


def test_serpenoid_at_the_end_joints_by_hand():
    # n = 10, T = 1.3: beta = 0.26 pi; i = 0 and i = n of eq 54
    n, T, alpha, psi, omega = 10, 1.3, 0.5, 0.7, 3.0
    beta = 2 * math.pi * T / n
    phi, phi_dot, phi_ddot = serpenoid(psi, omega, alpha, T, n, [0, n])
    A = beta * alpha
    assert phi == pytest.approx([A * math.sin(psi), A * math.sin(psi - beta * n)], abs=1e-15)
    assert phi_dot == pytest.approx([A * omega * math.cos(psi),
                                     A * omega * math.cos(psi - beta * n)], abs=1e-15)
    assert phi_ddot == pytest.approx([-A * omega**2 * math.sin(psi),
                                      -A * omega**2 * math.sin(psi - beta * n)], abs=1e-15)


def test_end_joint_angles_by_hand():
    n, T, alpha, psi = 10, 1.3, 0.5, 0.7
    beta = 2 * math.pi * T / n
    A = beta * alpha
    got = end_joint_angles(psi, alpha, T, n, "serpenoid")
    assert got == pytest.approx((A * math.sin(psi), A * math.sin(psi - beta * n)), abs=1e-15)
    assert end_joint_angles(psi, alpha, T, n, "zero") == (0.0, 0.0)
    assert end_joint_angles(psi, alpha, T, n, "single") is None


# a hand-made lifting wave of joints 0..4 (n = 4): the inner joints (0.1, -0.3, 0.2)
WAVE = np.array([0.3, 0.1, -0.3, 0.2, -0.4])


@pytest.mark.parametrize(("direction", "threshold", "end_links", "expected"), [
    # serpenoid ends: front (.3, .1, -.3, .2), rear (.1, -.3, .2, -.4)
    (False, 0.25, "serpenoid", [0, 0, 0, 0]),
    (False, 0.35, "serpenoid", [1, 1, 1, 0]),
    (False, 0.45, "serpenoid", [1, 1, 1, 1]),
    (True, 0.45, "serpenoid", [0, 0, 1, 0]),  # .3 > .1, .1 > -.3, -.3 < .2, .2 > -.4
    # zero ends: front (0, .1, -.3, .2), rear (.1, -.3, .2, 0)
    (False, 0.25, "zero", [1, 0, 0, 1]),
    (True, 0.45, "zero", [1, 0, 1, 0]),
    # single: the end links test their one joint, and no direction
    (False, 0.25, "single", [1, 0, 0, 1]),
    (True, 0.45, "single", [1, 0, 1, 1]),
])
def test_mask_of_a_wave_by_hand(direction, threshold, end_links, expected):
    rule = LiftingPattern(0.5, direction)  # k_phi plays no part: the threshold is given
    mask = rule.mask_of_wave(WAVE, threshold, end_links)
    assert mask.dtype == bool and mask.tolist() == [bool(v) for v in expected]


def test_mask_of_wave_is_the_mask_at_the_threshold():
    """mask(psi) = mask_of_wave(w(psi) at joints 0..n, k_phi phi_max) for a rule off the paper."""
    n, T, alpha = 10, 1.3, 0.6
    rule = LiftingPattern(0.85, True, 2.0, 2)
    th = 0.85 * 2 * math.pi * T / n * alpha
    for psi in np.linspace(0.05, 6.2, 23):
        wave = rule.lifting_wave(float(psi), alpha, T, n, np.arange(n + 1))
        for ends in ("serpenoid", "zero", "single"):
            assert rule.mask_of_wave(wave, th, ends).tolist() == \
                rule.mask(float(psi), alpha, T, n, ends).tolist()


def test_lateral_undulation_masks_are_n_booleans():
    for rule in (ALL_GROUNDED, AllGrounded(), grounding_rule("lateral_undulation")):
        m = rule.mask(0.4, 1.0, 2.0, 16, "serpenoid")
        assert m.dtype == bool and m.shape == (16,) and m.all()
        w = rule.mask_of_wave(np.linspace(-1.0, 1.0, 8), 0.1, "zero")  # joints 0..7: 7 links
        assert w.dtype == bool and w.shape == (7,) and w.all()
        assert (~m).sum() == 0  # a mask inverts as booleans
        assert rule.switch_phases(2.0, 16, "zero", 0.0, 7.0).size == 0
        assert not rule.lifts_any(2.0, 16, "serpenoid")


def _lifts_on_a_grid(rule, T, n, end_links, count=20001):
    psi = np.linspace(0.0, 2 * math.pi, count, endpoint=False) + 1e-5 * math.sqrt(2.0)
    return any(not rule.mask(float(p), 1.0, T, n, end_links).all() for p in psi)


def test_lifts_any_finds_two_narrow_windows():
    """n = 2, T = 1, 'zero' ends: one joint, w_1 = -A sin psi; at k_phi = 0.999 and no
    direction test, link 1 and 2 lift only while |sin psi| >= 0.999: two windows of
    2 acos(0.999) = 0.089 rad around pi/2 and 3 pi/2, the rest of the period all grounded."""
    rule = LiftingPattern(0.999, False)
    e = math.acos(0.999)
    sw = rule.switch_phases(1.0, 2, "zero", 0.0, 2 * math.pi)
    assert sw == pytest.approx([math.pi / 2 - e, math.pi / 2 + e, 1.5 * math.pi - e,
                                1.5 * math.pi + e], abs=1e-12)
    assert rule.mask(math.pi / 2, 1.0, 1.0, 2, "zero").tolist() == [False, False]
    assert rule.mask(math.pi / 2 + 2 * e, 1.0, 1.0, 2, "zero").tolist() == [True, True]
    assert rule.lifts_any(1.0, 2, "zero") and _lifts_on_a_grid(rule, 1.0, 2, "zero")
    # the same window alone, shifted by the phase offset: still found
    shifted = LiftingPattern(0.999, False, 2.5)
    assert shifted.lifts_any(1.0, 2, "zero") and _lifts_on_a_grid(shifted, 1.0, 2, "zero")
    # at k_phi = 1 the wave only touches the threshold: nothing lifts
    assert not LiftingPattern(1.0, False).lifts_any(1.0, 2, "zero")


@pytest.mark.parametrize("rule", [LiftingPattern(0.97, False, 0.3),
                                  LiftingPattern(0.9, False, 1.0, 3),
                                  LiftingPattern(0.95, True, 4.0, 2),
                                  paper_pattern("sidewinding")])
@pytest.mark.parametrize(("n", "T"), [(16, 2.0), (7, 1.0), (3, 0.4)])
def test_lifts_any_agrees_with_a_fine_grid(rule, n, T):
    for ends in ("serpenoid", "zero", "single"):
        assert rule.lifts_any(T, n, ends) == _lifts_on_a_grid(rule, T, n, ends, 4001), ends


def test_jump_phases_below_zero():
    # n = 16, T = 2: beta = pi/4, psi = pi/8 + k pi/4; in (-pi, 0): four of them
    got = equilibrium_jump_phases("sinus_lifting", 2.0, 16, -math.pi, 0.0)
    assert got == pytest.approx([-7 * math.pi / 8, -5 * math.pi / 8, -3 * math.pi / 8,
                                 -math.pi / 8])
    got = equilibrium_jump_phases("sidewinding", 2.0, 16, -10.0, -9.0)
    assert got == pytest.approx([-25 * math.pi / 8, -23 * math.pi / 8])  # -9.82, -9.03


def test_refused_gaits_are_named():
    with pytest.raises(ValueError, match=r"^gait must be one of .*; got 'slithering'$"):
        equilibrium_jump_phases("slithering", 2.0, 16, 0.0, 1.0)
    want = r"^gait must be sidewinding or sinus_lifting; got 'lateral_undulation'$"
    with pytest.raises(ValueError, match=want):
        paper_pattern("lateral_undulation")


def test_direction_switches_by_hand():
    """n = 2, T = 0.75 (beta = 3 pi/4), serpenoid ends, k_phi = 1, direction on: the mask
    changes only where neighbours cross, w_0 = w_1 (sin psi = sin(psi - 3pi/4): psi = 7pi/8 +
    k pi) and w_1 = w_2 (psi = 5pi/8 + k pi); w_0 = w_2 (pi/4 + k pi) is no neighbour pair."""
    rule = LiftingPattern(1.0, True)
    got = rule.switch_phases(0.75, 2, "serpenoid", 0.0, 2 * math.pi)
    want = [5 * math.pi / 8, 7 * math.pi / 8, 13 * math.pi / 8, 15 * math.pi / 8]
    assert got == pytest.approx(want, abs=1e-12)
    # a switch closer than MERGE (1e-9 rad) to an end of the window is the end: left out
    got = rule.switch_phases(0.75, 2, "serpenoid", want[0] - 1e-10, want[-1] + 1e-10)
    assert got == pytest.approx(want[1:-1], abs=1e-12)
    got = rule.switch_phases(0.75, 2, "serpenoid", want[0] - 1e-8, want[-1] + 1e-8)
    assert got == pytest.approx(want, abs=1e-12)  # farther than MERGE: kept


def test_windows_bounds():
    assert LiftingPattern(0.9, True, 0.0, 4).windows == 4  # MAX_WINDOWS is allowed
    with pytest.raises(ValueError, match="windows must be an integer in"):
        LiftingPattern(0.9, True, 0.0, 5)
    with pytest.raises(ValueError, match="windows must be an integer in"):
        LiftingPattern(0.9, True, 0.0, True)  # a bool is no count


def test_grounding_rule_takes_phase_mod_two_pi_and_windows():
    rule = grounding_rule("sidewinding", 0.8, phase=1.0, windows=3)
    assert (rule.k_phi, rule.direction, rule.phase, rule.windows) == (0.8, True, 1.0, 3)
    assert grounding_rule("sinus_lifting", phase=2 * math.pi + 0.5).phase == pytest.approx(0.5)
    assert grounding_rule("sinus_lifting", phase=-1.0).phase == pytest.approx(2 * math.pi - 1)
    assert grounding_rule("sinus_lifting", phase=7.0).phase == pytest.approx(7.0 - 2 * math.pi)
    assert grounding_rule("sinus_lifting").k_phi == 0.92  # sec V.C's by default


def test_sinusoid_roots_are_sign_changes():
    """a sin + b cos + c: sin psi = 1/2 at pi/6, 5 pi/6 (+ 2 pi); a sinusoid that only touches
    zero (R = |c|) or stays off it (R < |c|) has no sign change."""
    assert _sinusoid_roots(1.0, 0.0, -0.5, 0.0, 2 * math.pi) == pytest.approx(
        [math.pi / 6, 5 * math.pi / 6], abs=1e-12)
    got = sorted(_sinusoid_roots(0.0, 2.0, -1.0, -math.pi, 3 * math.pi))  # cos psi = 1/2
    assert got == pytest.approx([-math.pi / 3, math.pi / 3, 5 * math.pi / 3, 7 * math.pi / 3])
    for a, b, c in ((1.0, 0.0, 1.0), (0.0, 1.0, -1.0), (0.0, -2.0, 2.0), (1.0, 0.0, 1.5),
                    (0.0, 0.0, 0.0)):
        assert _sinusoid_roots(a, b, c, -10.0, 10.0) == [], (a, b, c)


def test_a_lone_link_is_grounded():
    """n = 1: no joint; under every convention the one link has nothing that lifts it."""
    for direction in (False, True):
        assert grounded_links(np.empty(0), direction, 0.5, None).tolist() == [True]
        assert grounded_links(np.empty(0), False, 0.5, (0.0, 0.0)).tolist() == [True]
