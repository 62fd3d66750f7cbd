"""Grounding criteria (sec V.A-B) on hand-worked joint-angle vectors, and the switch phases."""

import numpy as np
import pytest
from snake_model.gait.grounding import end_angles, end_joint_angles
from snake_model.gait.grounding import grounded_links as criterion_test
from snake_model.gait.rules import grounding_rule, serpenoid_mask, switch_phases
from snake_model.gait.serpenoid import phi_max, serpenoid

PHI_A = np.array([0.1, 0.3, -0.2])  # n = 4
DIRECTION = {"sidewinding": True, "sinus_lifting": False}  # sec V.A: the direction test


def grounded_links(phi, gait, phi_th, ends):
    """The criterion of ``gait`` on given angles: sec V.A-B's test, or all grounded (LU)."""
    if gait == "lateral_undulation":
        return np.ones(phi.size + 1, dtype=bool)
    return criterion_test(phi, DIRECTION[gait], phi_th, ends)
PHI_B = np.array([0.2, 0.1, -0.1])


@pytest.mark.parametrize(
    ("phi", "gait", "ends", "expected"),
    [
        # ext = [0, .1, .3, -.2, 0]: links 2 and 3 touch |.3| > .25
        (PHI_A, "sinus_lifting", (0.0, 0.0), [1, 0, 0, 1]),
        (PHI_A, "sidewinding", (0.0, 0.0), [1, 0, 0, 1]),  # 0 < .1 and -.2 < 0
        # ext = [.1, .2, .1, -.1, -.2]: all small
        (PHI_B, "sinus_lifting", (0.1, -0.2), [1, 1, 1, 1]),
        (PHI_B, "sidewinding", (0.1, -0.2), [1, 0, 0, 0]),  # only .1 < .2 rises
        (PHI_B, "sidewinding", None, [1, 0, 0, 1]),  # 'single': ends test |phi| only
        (PHI_B, "sinus_lifting", (0.3, 0.0), [0, 1, 1, 1]),  # |phi_0| = .3 lifts the head
        (PHI_A, "lateral_undulation", (0.0, 0.0), [1, 1, 1, 1]),
    ],
)
def test_masks_worked_by_hand(phi, gait, ends, expected):
    mask = grounded_links(phi, gait, 0.25, ends)
    assert mask.tolist() == [bool(v) for v in expected]


def test_unknown_gait_is_refused():
    with pytest.raises(ValueError, match="gait must be one of"):
        grounding_rule("slithering")
    with pytest.raises(ValueError, match="gait must be one of"):
        serpenoid_mask(0.1, 0.5, 2.0, 8, "slithering", 1.0, "serpenoid")


def test_each_gait_gets_its_papers_rule():
    """LU grounds every link; sidewinding's rule tests direction at k_phi 1, sinus-lifting's
    does not, at 0.92 (sec V.C)."""
    lu, sw, sl = (grounding_rule(g) for g in ("lateral_undulation", "sidewinding",
                                               "sinus_lifting"))
    assert lu.mask(0.3, 1.0, 2.0, 16, "serpenoid").all() and not lu.lifts_any(2.0, 16, "zero")
    assert (sw.k_phi, sw.direction) == (1.0, True) and (sl.k_phi, sl.direction) == (0.92, False)
    assert lu.is_paper and sw.is_paper and sl.is_paper
    assert not grounding_rule("sidewinding", 0.5).is_paper


@pytest.mark.parametrize("gait,k_phi", [("sidewinding", 1.0), ("sinus_lifting", 0.92),
                                        ("sinus_lifting", 0.5), ("sidewinding", 0.8)])
@pytest.mark.parametrize("end_links", ["serpenoid", "zero", "single"])
def test_mask_changes_only_at_switch_phases(gait, k_phi, end_links):
    n, T, alpha = 16, 2.0, 0.9
    th = k_phi * phi_max(alpha, T, n)

    def mask(psi):
        phi, _, _ = serpenoid(psi, 1.0, alpha, T, n)
        ends = None
        if end_links != "single":
            e, _, _ = serpenoid(psi, 1.0, alpha, T, n, [0, n])
            ends = (0.0, 0.0) if end_links == "zero" else (e[0], e[1])
        return grounded_links(phi, gait, th, ends)

    bp = np.concatenate(([0.0], switch_phases(gait, k_phi, T, n, end_links, 0.0, 7.0), [7.0]))
    psi = np.linspace(0.0, 7.0, 7001) + 1e-4 * np.sqrt(2.0)  # off the touches
    masks = np.array([mask(x) for x in psi])
    changes = np.nonzero(np.any(masks[1:] != masks[:-1], axis=1))[0]
    for c in changes:  # every change seen on the fine grid brackets a switch phase
        assert np.any((bp >= psi[c]) & (bp <= psi[c + 1]))
    for a, b in zip(bp[:-1], bp[1:], strict=True):  # constant inside each piece
        inner = a + (b - a) * np.array([0.05, np.sqrt(2) - 1, np.sqrt(3) - 1, np.pi - 3, 0.95])
        ms = np.array([mask(x) for x in inner])
        assert (ms == ms[0]).all()
    assert len(changes) > 0


def test_k_phi_one_touches_the_threshold_only_at_instants():
    """With k_phi = 1, |phi_j| = phi_max only at isolated phases: the mask there differs from
    its neighbourhood, which is why a piece's mask is read off its interior, not its midpoint."""
    n, T, alpha = 16, 2.0, 0.9
    phi, _, _ = serpenoid(np.pi / 4, 1.0, alpha, T, n)  # sin(pi/4 - pi/4 * j) = -1 at j = 3
    pm = phi_max(alpha, T, n)
    assert abs(phi[2]) == pytest.approx(pm, rel=1e-15)
    touching = np.isclose(np.abs(phi), pm, rtol=1e-12)
    phi = np.where(touching, np.sign(phi) * pm, phi)  # exactly at the threshold
    ends = end_joint_angles(np.pi / 4, alpha, T, n, "serpenoid")
    at = grounded_links(phi, "sidewinding", pm, ends)  # k_phi = 1: phi_th = phi_max
    before, after = (serpenoid_mask(np.pi / 4 + d, alpha, T, n, "sidewinding", 1.0,
                                    "serpenoid") for d in (-1e-6, 1e-6))
    np.testing.assert_array_equal(before, after)  # the touch is an isolated instant
    lifted_at_touch = before & ~at
    assert lifted_at_touch.any() and not (at & ~before).any()
    # the links lifted only at the touch are those next to a touching joint j (links j, j+1)
    next_to = np.zeros(n, dtype=bool)
    next_to[np.flatnonzero(touching)] = True
    next_to[np.flatnonzero(touching) + 1] = True
    assert not (lifted_at_touch & ~next_to).any()


def test_serpenoid_mask_is_grounded_links_of_eq_54():
    """serpenoid_mask = grounded_links of the eq 54 angles with phi_th = k_phi phi_max."""
    n, T, alpha, k = 12, 2.0, 0.7, 0.92
    for psi in np.linspace(0.1, 6.0, 7):
        phi = 0.7 * (2 * np.pi * T / n) * np.sin(psi - 2 * np.pi * T / n * np.arange(1, n))
        ends = end_joint_angles(psi, alpha, T, n, "zero")
        want = grounded_links(phi, "sinus_lifting", k * phi_max(alpha, T, n), ends)
        got = serpenoid_mask(psi, alpha, T, n, "sinus_lifting", k, "zero")
        np.testing.assert_array_equal(got, want)
    assert serpenoid_mask(1.0, alpha, T, n, "lateral_undulation", 1.0, "serpenoid").all()


def test_end_angles_conventions():
    ext = np.array([0.3, 0.1, -0.2, 0.4])
    assert end_angles(ext, "serpenoid") == (0.3, 0.4)
    assert end_angles(ext, "zero") == (0.0, 0.0)
    assert end_angles(ext, "single") is None
    with pytest.raises(ValueError, match="end_links must be one of"):
        end_angles(ext, "loose")
