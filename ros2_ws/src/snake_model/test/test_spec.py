"""The study's definitions (spec.py) against the paper's text and hand-worked bounds."""

import math

import pytest
from snake_model import spec
from snake_model.physics.environments import ENVIRONMENTS


def test_environments_keep_the_papers_friction_ratios():
    # sec V.D: c_xo / c_yo is 1/3 in (a),(b), 1/4 in (c),(d), 1/5 in (e),(f), 1/10 in (g),(h),
    # and the second of each pair has ten times the first's friction
    assert spec.ENV_NAMES == tuple("abcdefgh")
    for pair, ratio in zip(("ab", "cd", "ef", "gh"), (3, 4, 5, 10), strict=True):
        lo, hi = (ENVIRONMENTS[e] for e in pair)
        assert lo[1] / lo[0] == pytest.approx(ratio) and hi[1] / hi[0] == pytest.approx(ratio)
        assert hi[0] == pytest.approx(10 * lo[0])


def test_paper_critical_speeds_as_printed():
    # sec V.D.1: "about 6.5e-3 m/s in Fig. 13(a), 1.1e-2 in (c), 1.5e-2 in (e), 5.0e-2 in (g)"
    assert spec.PAPER_LU_SW_CRITICAL == {"a": 6.5e-3, "c": 1.1e-2, "e": 1.5e-2, "g": 5.0e-2}


def test_alpha_max_keeps_every_joint_inside_a_right_angle():
    # eq 54: |phi_i| <= 2 alpha sin(pi T / n) < pi/2 for alpha < n/(4T) (sin x <= x)
    assert spec.alpha_max(16, 2.0) == pytest.approx(2.0)
    assert spec.alpha_max(8, 1.0) == pytest.approx(2.0)
    for n, T in ((4, 2.0), (16, 2.0), (64, 3.0)):
        a = spec.alpha_max(n, T) * (1 - 1e-9)
        assert 2 * a * math.sin(math.pi * T / n) < math.pi / 2


def test_check_alpha_bounds_are_open():
    assert spec.check_alpha(1.0, 16, 2.0) == 1.0
    for bad in (0.0, -0.1, 2.0, 2.5, math.nan, math.inf, "1"):
        with pytest.raises(ValueError, match=r"alpha must be in \(0, 2\) rad"):
            spec.check_alpha(bad, 16, 2.0)


def test_check_range_names_the_field_and_its_closed_range():
    lo, hi = spec.RANGES["omega"]
    assert spec.check_range("omega", lo) == lo and spec.check_range("omega", hi) == hi
    for bad in (lo / 2, hi * 2, math.nan, -math.inf, "5", None):
        with pytest.raises(ValueError, match=r"^omega must be > 0 and in \[0\.001, 1000\]"):
            spec.check_range("omega", bad)
    with pytest.raises(ValueError, match=r"^c_xo must be in \[0, 100\]"):  # lo == 0: no "> 0"
        spec.check_range("c_xo", -1.0)


def test_every_range_is_finite_and_ordered():
    for name, (lo, hi) in spec.RANGES.items():
        assert math.isfinite(lo) and math.isfinite(hi) and lo < hi, name
        assert lo >= 0, name


def test_check_choice():
    assert spec.check_choice("gait", "sidewinding", spec.GAITS) == "sidewinding"
    with pytest.raises(ValueError, match="gait must be one of lateral_undulation, sidewinding, "
                                         "sinus_lifting; got 'walk'"):
        spec.check_choice("gait", "walk", spec.GAITS)


def test_k_phi_per_gait_as_in_table_i():
    assert set(spec.K_PHI) == set(spec.GAITS)
    assert spec.K_PHI["sinus_lifting"] == 0.92  # Table I: k_phi for sinus-lifting 0.92
    assert all(0 < k <= 1 for k in spec.K_PHI.values())


def test_run_time_is_periods_of_two_pi_over_omega():
    # the check case: 2.1 periods at omega = 5 rad/s
    assert spec.gait_period(5.0) == pytest.approx(1.2566370614359172)
    assert spec.run_time(2.1, 5.0) == pytest.approx(2.6389378290154264, rel=1e-15)
    assert spec.run_time(1.0, 2 * math.pi) == pytest.approx(1.0)


def test_paper_rule_is_phase_zero_with_one_window():
    assert spec.paper_rule(0.0, 1)
    assert not spec.paper_rule(0.1, 1) and not spec.paper_rule(0.0, 2)
