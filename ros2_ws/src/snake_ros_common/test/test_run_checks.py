"""The one definition of a clean run: foreign publishers, conflicts by step, the step
grid, fallback by mode, exit codes."""

from __future__ import annotations

from snake_ros_common.run_checks import (
    StepLedger,
    clean,
    fallback_fault,
    foreign_publisher,
    grid_time,
    run_faults,
)


def test_only_the_table_publisher_counts() -> None:
    assert foreign_publisher('sim/joint_states', 'simulator', '/') is None
    why = foreign_publisher('sim/joint_states', 'hostile', '/')
    assert 'foreign publisher /hostile on /sim/joint_states (only simulator' in why
    assert foreign_publisher('gait/yaw_targets', 'gait', '/other') is not None  # other ns
    assert foreign_publisher('gait/yaw_targets', 'gait', '/snake', 'snake') is None
    assert foreign_publisher('sim/cm_odom', '_CREATED_BY_BARE_DDS_APP_', '/') is not None


def test_a_second_different_message_for_a_step_is_a_conflict() -> None:
    led = StepLedger()
    assert led.add('/gait/yaw_targets', 3, b'abc') is None
    assert led.add('/gait/yaw_targets', 3, b'abc') is None  # a transient-local replay
    assert led.add('/gait/yaw_targets', 3, b'abd') is not None
    assert led.add('/gait/yaw_targets', 4, b'abd') is None
    assert led.faults() == ['1 conflicting /gait/yaw_targets (first at step 3): a second, '
                            'different command for a step']


def test_grid() -> None:
    assert grid_time(3, 0.01, None) == 0.03
    assert grid_time(200, 0.01, 1.2566) == 1.2566


def test_clean_is_one_definition() -> None:
    ok = {'complete': True, 'faults': [], 'fallback_steps': 0, 'steps': 100, 'mode': 'lockstep'}
    assert clean(ok) and run_faults(ok) == []
    assert not clean({**ok, 'complete': False})
    assert not clean({**ok, 'faults': ['foreign publisher /x on /sim/cm_odom']})
    assert not clean(ok, {'simulator': 3})
    assert 'conflicting or foreign' in run_faults(ok, {'torque': 3})[0]
    # fallback beyond what the mode allows is a fault
    assert not clean({**ok, 'fallback_steps': 1})
    free = {**ok, 'mode': 'free_run'}
    assert clean({**free, 'fallback_steps': 5}) and not clean({**free, 'fallback_steps': 154})
    assert fallback_fault('free_run', 154, 126).startswith('154 of 126 steps fell back')
    assert clean({**ok, 'infeasible_steps': 40, 'status': 'infeasible'})  # a result


def test_a_torque_solved_again_is_the_same_command() -> None:
    """A restarted torque node solves the gait's history again: alike but for solve_time."""
    from types import SimpleNamespace as M

    from snake_ros_common.run_checks import command_key
    a = M(step=3, status=0, reason='', phi=[0.1], grounded=[True, False], tau_hat=[0.2],
          n_roll=[0.0], f=[0.0], p=[1.0, 0.0], solve_time=1e-4)
    b = M(**{**vars(a), 'solve_time': 3e-4})
    c = M(**{**vars(a), 'grounded': [True, True]})
    key = command_key
    assert key('/torque/pitch_torques', a, b'x') == key('/torque/pitch_torques', b, b'y')
    assert key('/torque/pitch_torques', a, b'x') != key('/torque/pitch_torques', c, b'x')
    assert key('/gait/yaw_targets', a, b'x') == b'x'
