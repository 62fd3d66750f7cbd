"""The simulator's engine through the launcher: --engine, graph_params, a bad value refused."""

from __future__ import annotations

import pytest
from snake_bringup.graph_params import RunSettings, check_graph_params, graph_params
from snake_bringup.run_graph import main
from snake_ros_common.parameters import ParameterError


def _params(**kw) -> dict:
    return graph_params(RunSettings('sidewinding', 1.0, 5.0, 0.1, 0.5, periods=0.3, **kw))


def test_default_is_planar_and_mujoco_reaches_the_simulator() -> None:
    assert _params()['simulator']['engine'] == 'planar'
    p = _params(engine='mujoco')
    check_graph_params(p, 0.3)
    assert p['simulator']['engine'] == 'mujoco'


def test_a_bad_engine_names_the_parameter_and_its_choices(capsys) -> None:
    with pytest.raises(ParameterError, match="parameter 'engine' must be one of 'planar', "
                                             "'mujoco'; got 'bogus'"):
        check_graph_params(_params(engine='bogus'), 0.3)
    with pytest.raises(SystemExit) as exc:
        main(['--gait', 'sidewinding', '--alpha', '1', '--omega', '5', '--engine', 'bogus'])
    err = capsys.readouterr().err.strip()
    assert exc.value.code == 2 and '\n' not in err
    assert '--engine' in err and 'planar' in err and 'mujoco' in err
