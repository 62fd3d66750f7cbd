"""The feasibility pre-screen (lifting_patterns.feasibility) on small cases: a recording
solver stands in for the equilibrium solve, so what is checked is where the pre-screen looks
(every piece of constant mask, both of its ends, no gap wider than 2 pi / samples) and what it
hands the solver (the posture and the mask at that phase), and how it reports a failure; one
real solve at the end. Cheap enough for one run per mutant (make mutants, gait group)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from snake_model.gait.lifting_patterns import (
    TWO_PI,
    Feasibility,
    LiftingPattern,
    feasibility,
    paper_pattern,
)
from snake_model.gait.serpenoid import serpenoid

T, N = 2.0, 8


class Recorder:
    """An equilibrium solver that records its calls; ``fail_at``: the call (0-based) that
    reports no equilibrium, with ``reason``."""

    def __init__(self, fail_at=None, reason="CM outside"):
        self.calls, self.fail_at, self.reason = [], fail_at, reason

    def solve(self, phi, mask, phi_dot):
        self.calls.append((np.array(phi), np.array(mask), np.array(phi_dot)))
        bad = self.fail_at is not None and len(self.calls) - 1 == self.fail_at
        return SimpleNamespace(solved=not bad, reason=self.reason if bad else "")


def _psi_of(phi, alpha):
    """The phase of a recorded posture: phi_1 = A sin(psi - beta) (serpenoid), found by a
    fine search and polished, independent of the sampling under test."""
    grid = np.linspace(0.0, TWO_PI, 20001)
    shapes = np.array([serpenoid(float(p), 1.0, alpha, T, N)[0] for p in grid[::50]])
    j = int(np.argmin(np.abs(shapes - phi).sum(axis=1))) * 50
    lo, hi = grid[max(j - 50, 0)], grid[min(j + 50, grid.size - 1)]
    for _ in range(60):  # golden-free bisection on the distance (unimodal nearby)
        a, b = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        da = np.abs(serpenoid(a, 1.0, alpha, T, N)[0] - phi).sum()
        db = np.abs(serpenoid(b, 1.0, alpha, T, N)[0] - phi).sum()
        lo, hi = (lo, b) if da < db else (a, hi)
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("samples", [5, 12])
def test_every_piece_is_sampled_at_both_ends_and_densely_enough(samples):
    pattern, alpha = paper_pattern("sidewinding"), 0.5
    rec = Recorder()
    out = feasibility(pattern, alpha, T, N, solver=rec, samples=samples)
    assert out == Feasibility(True) and math.isnan(out.psi) and out.reason == ""
    cuts = np.concatenate(([0.0], pattern.switch_phases(T, N, "serpenoid", 0.0, TWO_PI),
                           [TWO_PI]))
    assert cuts.size > 3  # a case with switches
    # each call's posture is the serpenoid at some psi, with its rate (omega = 1)
    psis = []
    for phi, mask, phi_dot in rec.calls:
        psi = _psi_of(phi, alpha)
        want_phi, want_dot, _ = serpenoid(psi, 1.0, alpha, T, N)
        np.testing.assert_allclose(phi, want_phi, atol=1e-9)
        np.testing.assert_allclose(phi_dot, want_dot, atol=1e-6)
        # the mask handed over is the one of the piece the phase lies in
        k = np.searchsorted(cuts, psi) - 1
        inner = cuts[k] + 0.37 * (cuts[k + 1] - cuts[k])  # off the pieces' symmetric points
        np.testing.assert_array_equal(mask, pattern.mask(inner, alpha, T, N, "serpenoid"))
        assert mask.dtype == bool
        psis.append(psi)
    psis = np.array(psis)
    assert np.all(np.diff(psis) > 0)  # in order, no phase twice
    h = TWO_PI / samples
    for p0, p1 in zip(cuts[:-1], cuts[1:], strict=True):
        inside = psis[(psis > p0) & (psis < p1)]
        assert inside.size >= 2
        assert abs(inside[0] - p0) < 1e-7 and abs(inside[-1] - p1) < 1e-7  # both ends
        assert np.all(np.diff(inside) <= h + 1e-9)  # no gap wider than 2 pi / samples
        # no more points than needed: ceil(L / h) + 1 (ends included)
        assert inside.size <= max(1, math.ceil((p1 - p0) / h)) + 1


def test_the_ends_are_a_hair_inside_the_piece():
    """The end samples sit 1e-9 inside each piece (at the switch itself the mask is on its
    edge): checked by phase, from the posture's phase rate phi_dot (dphi/dpsi = phi_dot)."""
    pattern, alpha = paper_pattern("sidewinding"), 0.5
    rec = Recorder()
    feasibility(pattern, alpha, T, N, solver=rec, samples=3)
    cuts = np.concatenate(([0.0], pattern.switch_phases(T, N, "serpenoid", 0.0, TWO_PI),
                           [TWO_PI]))
    first = rec.calls[0][0]
    at0 = serpenoid(0.0, 1.0, alpha, T, N)
    d = (first - at0[0]) / at0[1]  # phase offset of the first sample from psi = 0
    assert np.allclose(d, 1e-9, rtol=1e-3)
    last = rec.calls[-1][0]
    at1 = serpenoid(float(cuts[-1]), 1.0, alpha, T, N)
    assert np.allclose((last - at1[0]) / at1[1], -1e-9, rtol=1e-3)


def test_a_failed_solve_is_reported_at_its_phase_with_its_reason():
    pattern, alpha = paper_pattern("sidewinding"), 0.5
    rec = Recorder(fail_at=4, reason="CM outside")
    out = feasibility(pattern, alpha, T, N, solver=rec, samples=6)
    assert len(rec.calls) == 5  # stops at the first failure
    assert out.feasible is False and out.reason == "CM outside"
    want = serpenoid(out.psi, 1.0, alpha, T, N)[0]
    np.testing.assert_allclose(rec.calls[4][0], want, atol=1e-12)
    assert type(out.psi) is float
    quiet = feasibility(pattern, alpha, T, N, solver=Recorder(fail_at=0, reason=""),
                        samples=6)
    assert quiet.feasible is False and quiet.reason == "no equilibrium"
    assert quiet.psi == pytest.approx(1e-9, abs=1e-12)  # the first piece's first sample


def test_too_few_grounded_links_are_found_per_piece():
    """k_phi 0.2 leaves fewer than three links grounded: reported at a phase whose mask has
    that count, before any solve."""
    pattern, alpha = LiftingPattern(0.2, True), 0.5
    rec = Recorder()
    out = feasibility(pattern, alpha, T, N, solver=rec, samples=6)
    assert out.feasible is False and rec.calls == []
    n_g = int(pattern.mask(out.psi, alpha, T, N, "serpenoid").sum())
    assert n_g < 3 and out.reason == f"fewer than 3 grounded links (n_g={n_g})"
    assert 0.0 <= out.psi < TWO_PI and type(out.psi) is float
    cuts = np.concatenate(([0.0], pattern.switch_phases(T, N, "serpenoid", 0.0, TWO_PI),
                           [TWO_PI]))
    k = np.searchsorted(cuts, out.psi) - 1  # the first piece with too few
    for j in range(k):
        inner = cuts[j] + 0.37 * (cuts[j + 1] - cuts[j])
        assert pattern.mask(inner, alpha, T, N, "serpenoid").sum() >= 3
    # strictly inside its piece, off both ends
    assert cuts[k] < out.psi < cuts[k + 1]


def test_with_the_real_solver():
    """The default solver (the robot of n links): the paper's sidewinding stands at n = 8."""
    assert feasibility(paper_pattern("sidewinding"), 0.5, T, N, samples=4).feasible
    assert feasibility(paper_pattern("sidewinding"), 0.5, T, N, end_links="zero",
                       samples=4).feasible


def test_three_grounded_links_are_enough_to_try():
    """Sidewinding at n = 7, alpha 0.3: every other piece has exactly three links grounded;
    they go to the solver (the count test is n_g < 3), and the period stands."""
    pattern = paper_pattern("sidewinding")
    cuts = np.concatenate(([0.0], pattern.switch_phases(T, 7, "serpenoid", 0.0, TWO_PI),
                           [TWO_PI]))
    counts = [int(pattern.mask(a + 0.37 * (b - a), 0.3, T, 7, "serpenoid").sum())
              for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
    assert min(counts) == 3
    rec = Recorder()
    assert feasibility(pattern, 0.3, T, 7, solver=rec, samples=4).feasible is True
    assert {int(m.sum()) for _, m, _ in rec.calls} >= {3}


def test_the_defaults_are_the_paper_robot():
    """T = 2 and n = 16 by default: the postures handed over are the serpenoid of 16 links
    at T = 2 (checked at the first sample, 1e-9 into the period)."""
    rec = Recorder()
    feasibility(paper_pattern("sidewinding"), 0.4, solver=rec, samples=8)
    phi, mask, phi_dot = rec.calls[0]
    assert phi.shape == (15,) and mask.shape == (16,)
    want = serpenoid(1e-9, 1.0, 0.4, 2.0, 16)
    np.testing.assert_allclose(phi, want[0], atol=1e-15)
    np.testing.assert_allclose(phi_dot, want[1], atol=1e-12)
