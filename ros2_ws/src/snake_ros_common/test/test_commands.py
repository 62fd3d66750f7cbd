"""Validation of every field of the command messages, one source per step, and a fuzz test."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from snake_model.physics.robot import Robot
from snake_model.physics.statics import EquilibriumSolver
from snake_msgs.msg import PitchTorques, YawTargets
from snake_ros_common.commands import StepCommands, Target, Torques
from snake_ros_common.message_fields import InvalidFieldError, set_stamp

N = 16
ROBOT = Robot(n=N)
TOL = 1e-6


def yaw_targets(step: int = 3, dt: float = 0.01, last: bool = False) -> YawTargets:
    t = 0.01 * step
    beta = 2 * math.pi * 2.0 / N
    i = np.arange(1, N)
    m = YawTargets(step=step, gait='sidewinding', alpha=1.0, omega=5.0, t_shape=2.0, k_phi=1.0,
                   phase=5.0 * t, time=t, dt=dt, last=last)
    set_stamp(m.header.stamp, t)
    m.phi = (beta * np.sin(5.0 * t - beta * i)).tolist()
    m.phi_dot = (5.0 * beta * np.cos(5.0 * t - beta * i)).tolist()
    m.phi_ddot = (-25.0 * beta * np.sin(5.0 * t - beta * i)).tolist()
    m.phi_hold = (beta * np.sin(5.0 * (t + dt / 2) - beta * i)).tolist()
    m.grounded = [True] * N
    return m


def pitch_torques(target: YawTargets, grounded=None) -> PitchTorques:
    grounded = np.ones(N, dtype=bool) if grounded is None else grounded
    eq = EquilibriumSolver(N, ROBOT.m, ROBOT.l, ROBOT.g).solve(np.asarray(target.phi_hold),
                                                                grounded)
    out = PitchTorques(step=target.step, status=PitchTorques.STATUS_SOLVED)
    out.phi, out.grounded = list(target.phi_hold), grounded.tolist()
    out.tau_hat, out.n_roll, out.f, out.p = (v.tolist() for v in (eq.tau_hat, eq.n_roll,
                                                                   eq.f, eq.p))
    return out


def test_a_valid_yaw_targets_is_taken_as_it_is() -> None:
    m = yaw_targets()
    t = Target(m, N, ('sidewinding',))
    assert (t.step, t.t, t.dt, t.last, t.alpha) == (3, 0.03, 0.01, False, 1.0)
    assert np.array_equal(t.ref[0], m.phi) and np.array_equal(t.phi_hold, m.phi_hold)
    last = Target(yaw_targets(5, dt=0.0, last=True), N)
    assert last.last and last.dt == 0.0


@pytest.mark.parametrize('field, value, why', [
    ('phi', [0.1, 0.2, 0.3], 'phi: expected 15 values, got 3'),
    ('dt', -1.0, 'dt: must be in'),
    ('time', math.nan, 'time: non-finite'),
    ('time', -0.5, 'time: must be >= 0'),
    ('dt', 0.0, 'dt: must be in'),
    ('dt', 2.0, 'dt: must be in'),
    ('alpha', math.inf, 'alpha: non-finite'),
    ('alpha', -1.0, 'alpha: must be > 0'),
    ('omega', 0.0, 'omega: must be > 0'),
    ('t_shape', math.nan, 't_shape: non-finite'),
    ('k_phi', 1.5, 'k_phi: must be <= 1'),
    ('phase', math.inf, 'phase: non-finite'),
    ('phi_dot', [math.nan] * (N - 1), 'phi_dot: non-finite'),
    ('phi_ddot', [0.0] * N, 'phi_ddot: expected 15'),
    ('phi_hold', [2.0] * (N - 1), 'phi_hold: every value must be in'),
    ('gait', 'crawl', 'gait: must be one of'),
])
def test_every_yaw_targets_field_is_checked(field, value, why) -> None:
    m = yaw_targets()
    setattr(m, field, value)
    with pytest.raises(InvalidFieldError, match=why):
        Target(m, N, ('sidewinding', 'sinus_lifting'))


def test_the_stamp_must_be_the_time_and_last_must_have_dt_0() -> None:
    m = yaw_targets()
    m.header.stamp.sec = 7
    with pytest.raises(InvalidFieldError, match='header.stamp'):
        Target(m, N)
    with pytest.raises(InvalidFieldError, match='dt: must be 0 on the last target'):
        Target(yaw_targets(5, dt=0.01, last=True), N)


def test_masks() -> None:
    m = yaw_targets(2)
    assert Target(m, N).grounded.all()
    m.grounded = [True] * 3
    with pytest.raises(InvalidFieldError, match='grounded: expected 16'):
        Target(m, N)
    m.grounded = [False] * N  # a valid mask, answered infeasible, not dropped
    assert not Target(m, N).grounded.any()


def test_pitch_torques_are_checked_against_the_equilibrium() -> None:
    target = yaw_targets()
    good = Torques(pitch_torques(target), ROBOT, TOL)
    assert good.solved and good.p.sum() == pytest.approx(N * ROBOT.m * ROBOT.g)
    bad = pitch_torques(target)
    bad.tau_hat = (np.asarray(bad.tau_hat) + 0.01).tolist()
    with pytest.raises(InvalidFieldError, match='not in equilibrium'):
        Torques(bad, ROBOT, TOL)
    for field, value, why in (('p', [-1.0] * N, 'p: normal forces must be >= 0'),
                              ('n_roll', [], 'n_roll: expected 15'),
                              ('status', 7, 'status: must be'),
                              ('solve_time', math.nan, 'solve_time: non-finite')):
        m = pitch_torques(target)
        setattr(m, field, value)
        with pytest.raises(InvalidFieldError, match=why):
            Torques(m, ROBOT, TOL)
    inf = PitchTorques(step=3, status=PitchTorques.STATUS_INFEASIBLE, reason='no support')
    inf.phi, inf.grounded = list(target.phi_hold), [True] * N
    assert not Torques(inf, ROBOT, TOL).solved
    inf.p = [1.0] * N
    with pytest.raises(InvalidFieldError, match='p: expected 0 values'):
        Torques(inf, ROBOT, TOL)


def test_one_source_per_step() -> None:
    store = StepCommands('/gait/yaw_targets')
    assert store.add(Target(yaw_targets(3), N)) is None
    assert store.add(Target(yaw_targets(3), N)) is None  # the same again: harmless
    hostile = yaw_targets(3)
    hostile.phi = (np.asarray(hostile.phi) + 0.05).tolist()
    why = store.add(Target(hostile, N))
    assert why and why.startswith('conflicting /gait/yaw_targets for step 3')
    assert store.conflicts == 1 and store.first_conflict == 3
    assert np.array_equal(store.get(3).ref[0], yaw_targets(3).phi)  # the first one kept
    assert store.add(Target(yaw_targets(4), N)) is None and len(store) == 2
    store.prune_below(4)
    assert 3 not in store and 4 in store


# ------------------------------------------------------------------ fuzz

FLOATS = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                   st.sampled_from([0.0, -1.0, 1e308, -1e-300, math.nan, math.inf]))
ARRAYS = st.lists(FLOATS, min_size=0, max_size=20)
FUZZ = settings(max_examples=300, deadline=None,
                suppress_health_check=[HealthCheck.too_slow])


def _finite(*arrays) -> bool:
    return all(np.all(np.isfinite(a)) for a in arrays)


@FUZZ
@given(step=st.integers(0, 2**64 - 1), t=FLOATS, dt=FLOATS, alpha=FLOATS, omega=FLOATS,
       k_phi=FLOATS, last=st.booleans(), arrays=st.lists(ARRAYS, min_size=4, max_size=4),
       keep=st.integers(0, 15))
def test_fuzz_yaw_targets_valid_or_refused(step, t, dt, alpha, omega, k_phi, last, arrays,
                                           keep) -> None:
    m = yaw_targets()
    m.step, m.last = step, last
    for i, (name, value) in enumerate((('time', t), ('dt', dt), ('alpha', alpha),
                                       ('omega', omega), ('k_phi', k_phi))):
        if keep >> i & 1:  # keep some fields valid, so later checks are reached too
            setattr(m, name, value)
    for i, name in enumerate(('phi', 'phi_dot', 'phi_ddot', 'phi_hold')):
        if keep >> i & 1:
            setattr(m, name, arrays[i])
    try:
        target = Target(m, N)
    except InvalidFieldError as exc:
        assert exc.field in YawTargets.get_fields_and_field_types() or \
            exc.field == 'header.stamp'
        return
    assert _finite(target.t, target.dt, target.alpha, *target.ref, target.phi_hold)
    assert all(a.shape == (N - 1,) for a in (*target.ref, target.phi_hold))
    assert target.dt > 0 or (target.last and target.dt == 0)


@FUZZ
@given(status=st.integers(0, 255), arrays=st.lists(ARRAYS, min_size=5, max_size=5),
       keep=st.integers(0, 31), solve_time=FLOATS)
def test_fuzz_pitch_torques_valid_or_refused(status, arrays, keep, solve_time) -> None:
    m = pitch_torques(yaw_targets())
    m.status, m.solve_time = status, solve_time
    for i, name in enumerate(('phi', 'tau_hat', 'n_roll', 'f', 'p')):
        if keep >> i & 1:
            setattr(m, name, arrays[i])
    try:
        got = Torques(m, ROBOT, TOL)
    except InvalidFieldError as exc:
        assert exc.field in PitchTorques.get_fields_and_field_types()
        return
    if got.solved:
        assert _finite(got.p, got.tau_hat, got.phi) and got.p.shape == (N,)
        assert np.all(got.p >= -TOL)


@FUZZ
@given(grounded=st.lists(st.booleans(), max_size=20), step=st.integers(0, 2**64 - 1))
def test_fuzz_masks_valid_or_refused(grounded, step) -> None:
    m = yaw_targets()
    m.step, m.grounded = step, grounded
    try:
        mask = Target(m, N)
    except InvalidFieldError as exc:
        assert exc.field == 'grounded'
        return
    assert mask.grounded.shape == (N,) and mask.grounded.any()


@pytest.mark.parametrize('field, value', [('k_phi', 0.5), ('lift_phase', 1.0), ('lift_windows', 2),
                                          ('t_shape', 3.0), ('phase', 9.0),
                                          ('grounded', [True] * (N - 1) + [False])])
def test_a_republished_target_with_other_metadata_is_a_conflict(field, value) -> None:
    """The same phi with another k_phi, lift_phase, lift_windows, t_shape or
    phase is another command for the step: refused and counted, not taken as a repeat."""
    from snake_ros_common.commands import StepCommands
    store = StepCommands('gait/yaw_targets')
    assert store.add(Target(yaw_targets(), N)) is None
    assert store.add(Target(yaw_targets(), N)) is None  # an identical repeat: harmless
    other = yaw_targets()
    setattr(other, field, value)
    assert store.add(Target(other, N)) is not None and store.conflicts == 1


@pytest.mark.parametrize('field, value, match', [
    ('lift_phase', -0.1, r'lift_phase: must be in \[0, 2 pi\)'),
    ('lift_phase', 2 * math.pi, r'lift_phase: must be in \[0, 2 pi\)'),
    ('lift_phase', math.nan, 'lift_phase'),
    ('lift_windows', 0, r'lift_windows: must be in \[1, 4\]'),
    ('lift_windows', 5, r'lift_windows: must be in \[1, 4\]'),
])
def test_lifting_pattern_fields_are_validated(field, value, match) -> None:
    m = yaw_targets()
    setattr(m, field, value)
    with pytest.raises(InvalidFieldError, match=match):
        Target(m, N)
