"""Grounding and lifting-pattern geometry over several n and T (not only n = 16, T = 2, where
a wrong switch formula is masked by the symmetry of a whole number of waves): the closed-form
switch phases against the masks evaluated directly on a fine grid, and hand-worked masks and
jump phases."""

import math

import numpy as np
import pytest
from snake_model.gait.grounding import equilibrium_jump_phases, grounded_links
from snake_model.gait.lifting_patterns import LiftingPattern
from snake_model.gait.rules import grounding_rule, serpenoid_mask, switch_phases

SHAPES = [(10, 1.3), (13, 2.7), (7, 1.0)]  # (n, T): fractional waves, odd n
END_LINKS = ["serpenoid", "zero", "single"]
GRID = np.linspace(0.0, 2 * math.pi, 2501)[:-1] + 1e-4 * math.sqrt(2.0)  # off the touches


def _check_switches(mask, sw):
    """Every change of the mask on the grid brackets a switch; the mask is constant inside
    every piece; and a good share of the switches are real changes (a root of one criterion
    leaves the mask alone where another one holds it: at these fractional shapes about a third
    of the roots change it, seen 31-38 %), so the formula does not invent roots wholesale."""
    masks = np.array([mask(p) for p in GRID])
    changes = np.nonzero(np.any(masks[1:] != masks[:-1], axis=1))[0]
    assert changes.size > 0
    for c in changes:
        assert np.any((sw >= GRID[c]) & (sw <= GRID[c + 1])), (GRID[c], GRID[c + 1])
    cuts = np.concatenate(([0.0], sw, [2 * math.pi]))
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        inner = a + (b - a) * np.array([0.03, math.sqrt(2) - 1, math.sqrt(3) - 1, math.pi - 3,
                                        0.97])
        ms = np.array([mask(float(x)) for x in inner])
        assert (ms == ms[0]).all(), (a, b)
    real = sum(not np.array_equal(mask(float(s) - 1e-7), mask(float(s) + 1e-7)) for s in sw)
    assert real >= 0.25 * sw.size


@pytest.mark.parametrize(("n", "T"), SHAPES)
@pytest.mark.parametrize(("gait", "k_phi"), [("sidewinding", 1.0), ("sidewinding", 0.7),
                                             ("sinus_lifting", 0.92)])
@pytest.mark.parametrize("end_links", END_LINKS)
def test_serpenoid_switches_over_shapes(n, T, gait, k_phi, end_links):
    alpha = 0.3
    sw = switch_phases(gait, k_phi, T, n, end_links, 0.0, 2 * math.pi)
    _check_switches(lambda p: serpenoid_mask(p, alpha, T, n, gait, k_phi, end_links), sw)


@pytest.mark.parametrize(("n", "T"), SHAPES)
@pytest.mark.parametrize("pattern", [LiftingPattern(0.8, True, 1.0, 1),
                                     LiftingPattern(0.9, False, 0.4, 2),
                                     LiftingPattern(0.95, True, 4.0, 3)])
@pytest.mark.parametrize("end_links", END_LINKS)
def test_pattern_switches_over_shapes(n, T, pattern, end_links):
    sw = pattern.switch_phases(T, n, end_links, 0.0, 2 * math.pi)
    _check_switches(lambda p: pattern.mask(p, 0.3, T, n, end_links), sw)


def test_lifting_wave_by_hand():
    # n = 10, T = 1.3: beta = 2 pi 1.3 / 10; w_i = beta alpha sin(m (psi - beta i) + delta)
    beta = 2 * math.pi * 1.3 / 10
    p = LiftingPattern(0.8, True, 1.0, 2)
    w = p.lifting_wave(0.7, 0.5, 1.3, 10)
    want = [beta * 0.5 * math.sin(2 * (0.7 - beta * i) + 1.0) for i in range(1, 10)]
    assert w == pytest.approx(want, abs=1e-15)
    assert p.lifting_wave(0.7, 0.5, 1.3, 10, [0, 10]) == pytest.approx(
        [beta * 0.5 * math.sin(1.4 + 1.0), beta * 0.5 * math.sin(2 * (0.7 - 10 * beta) + 1.0)])


def test_grounded_links_by_hand():
    phi = np.array([0.1, -0.3, 0.2])
    # ends (0.05, -0.4): front = (0.05, 0.1, -0.3, 0.2), rear = (0.1, -0.3, 0.2, -0.4)
    ends = (0.05, -0.4)
    assert grounded_links(phi, False, 0.25, ends).tolist() == [1, 0, 0, 0]
    assert grounded_links(phi, False, 0.45, ends).tolist() == [1, 1, 1, 1]
    # sidewinding adds phi_{i-1} < phi_i: 0.05 < 0.1, 0.1 > -0.3, -0.3 < 0.2, 0.2 > -0.4
    assert grounded_links(phi, True, 0.45, ends).tolist() == [1, 0, 1, 0]
    # the threshold is strict: |phi| = phi_th is not under it
    assert grounded_links(phi, False, 0.3, ends).tolist() == [1, 0, 0, 0]
    assert grounded_links(phi, False, 0.3000001, ends).tolist() == [1, 1, 1, 0]
    # equal neighbours are not ascending
    assert grounded_links(np.array([0.1, 0.1]), True, 1.0, (0.0, 0.2)).tolist() == [
        1, 0, 1]
    # None: an end link tests its one joint only, and no direction
    assert grounded_links(phi, False, 0.25, None).tolist() == [1, 0, 0, 1]
    assert grounded_links(phi, True, 0.45, None).tolist() == [1, 0, 1, 1]
    assert grounded_links(np.array([0.5, -0.3]), True, 0.45, None).tolist() == [
        0, 0, 1]
    lu = grounding_rule("lateral_undulation")
    assert lu.mask_of_wave(np.zeros(5), 0.0, "zero").tolist() == [1, 1, 1, 1]


def test_equilibrium_jump_phases_by_hand():
    # n = 16, T = 2: 4 links a half wave, beta = pi/4: psi = beta (k + 1/2) = pi/8 + k pi/4
    got = equilibrium_jump_phases("sinus_lifting", 2.0, 16, 0.0, math.pi)
    assert got == pytest.approx([math.pi / 8 * (2 * k + 1) for k in range(4)])
    # n = 12, T = 3: 2 links a half wave, beta = pi/2: pi/4 + k pi/2; the ends are open
    got = equilibrium_jump_phases("sidewinding", 3.0, 12, math.pi / 4, 2.5 * math.pi)
    assert got == pytest.approx([3 * math.pi / 4, 5 * math.pi / 4, 7 * math.pi / 4,
                                 9 * math.pi / 4])
    assert equilibrium_jump_phases("sinus_lifting", 1.3, 10, 0.0, 10.0).size == 0  # 3.85
    assert equilibrium_jump_phases("sinus_lifting", 2.5, 15, 0.0, 10.0).size == 0  # T not whole
    assert equilibrium_jump_phases("lateral_undulation", 2.0, 16, 0.0, 10.0).size == 0
    assert equilibrium_jump_phases("sinus_lifting", 2.0, 10, 0.0, 10.0).size == 0  # 2.5 links
    # a window far from 0, with beta > 1 rad: pi/4 + k pi/2 in (2 pi, 4 pi)
    got = equilibrium_jump_phases("sinus_lifting", 3.0, 12, 2 * math.pi, 4 * math.pi)
    assert got == pytest.approx([9 * math.pi / 4, 11 * math.pi / 4, 13 * math.pi / 4,
                                 15 * math.pi / 4])
    beta = 2.0 * np.pi * 2.0 / 16  # as joint_phase_lag works it out
    got = equilibrium_jump_phases("sinus_lifting", 2.0, 16, 0.0, beta * 3.5)
    assert got == pytest.approx([beta * 0.5, beta * 1.5, beta * 2.5])  # the end is open


def test_lateral_undulation_never_switches():
    for k_phi in (0.5, 1.0):
        assert switch_phases("lateral_undulation", k_phi, 2.0, 16, "serpenoid", 0.0, 7.0).size == 0
