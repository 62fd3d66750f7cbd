"""The friction law through the graph's parameters: graph_params gives it to the simulator,
checked against the simulator's table (one error naming 'friction' and its laws), the
launcher's --friction, the simulator's Physics on it, and the monitor's run settings."""

import numpy as np
import pytest
from snake_bringup.graph_params import check_graph_params, graph_params
from snake_bringup.run_graph import main as launcher_main
from snake_gait_controller.run_monitor import RunMonitor
from snake_model.engine.control_step import Physics
from snake_model.physics.robot import Robot
from snake_ros_common.parameters import ParameterError


def params(**kw):
    a = dict(gait='sidewinding', alpha=1.0, omega=5.0, c_xo=0.1, c_yo=0.5, T=2.0, links=16,
             periods=2.1, control_period=0.01, mode='lockstep', bag_path='/tmp/b',
             summary_path='/tmp/s.json', storage='mcap')
    a.update(kw)
    return graph_params(**a)


def test_the_simulator_gets_the_law_and_it_is_checked() -> None:
    assert params()['simulator']['friction'] == 'viscous'
    p = params(friction='coulomb', slip_speed=1e-3)
    assert p['simulator']['friction'] == 'coulomb' and p['simulator']['slip_speed'] == 1e-3
    check_graph_params(p, 2.1)
    with pytest.raises(ParameterError, match="parameter 'friction' must be one of 'viscous', "
                                             "'coulomb'"):
        check_graph_params(params(friction='dry'), 2.1)
    with pytest.raises(ParameterError, match="parameter 'slip_speed'"):
        check_graph_params(params(friction='coulomb', slip_speed=0.0), 2.1)


def test_the_launcher_refuses_a_bad_law_in_one_line(capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        launcher_main(['--friction', 'dry'])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and err.count('\n') == 1 and '--friction' in err
    assert "'viscous'" in err and "'coulomb'" in err


def test_the_simulators_physics_runs_the_law() -> None:
    robot = Robot()
    p = np.full(robot.n, robot.m * robot.g)
    visc = Physics(robot, 0.1, 0.5, 0.0, 0.0, 0.01)
    coul = Physics(robot, 0.1, 0.5, 0.0, 0.0, 0.01, 'coulomb', 1e-3)
    assert visc.contact(p).law == 'viscous' and coul.contact(p).law == 'coulomb'
    # a straight body sliding along itself at 0.1 m/s: Coulomb decelerates it by mu_x g
    y = np.zeros(2 * (robot.n + 2))
    y[robot.n + 2] = 0.1
    ref = (np.zeros(robot.n - 1),) * 3
    dy, _ = coul.torques(y, ref, coul.contact(p))
    assert dy[robot.n + 2] == pytest.approx(-0.1 * robot.g, rel=1e-9)
    dy, _ = visc.torques(y, ref, visc.contact(p))
    assert dy[robot.n + 2] == pytest.approx(-0.1 * robot.g * 0.1, rel=1e-9)  # c_xo g v


def test_the_monitor_records_the_law() -> None:
    mon = RunMonitor(4)
    mon.on_normal_forces(False, 0.1, 0.5, 'coulomb')
    assert mon.settings(True)['friction'] == 'coulomb'
    old = RunMonitor(4)
    old.on_normal_forces(False, 0.1, 0.5, '')  # a simulator from before the field
    assert old.settings(True)['friction'] == 'viscous'
