"""The simulator node's parameters: one table, with ranges."""

from __future__ import annotations

from snake_model.description import DEFAULT_LIFT_HEIGHT
from snake_model.physics.environments import ENVIRONMENTS
from snake_model.physics.friction import DEFAULT_LAW, LAWS, SLIP_SPEED, SLIP_SPEED_RANGE
from snake_model.spec import OPEN_LOW, RANGES
from snake_ros_common.parameters import Param, counts_param, robot_params

ENGINES = ('planar', 'mujoco')


def simulator_params() -> list[Param]:
    return [
        *robot_params(),
        Param('engine', 'planar', "physics: planar (the paper's model; received pitch "
              'torques are checked against the equilibrium and fall back when missing) or '
              "mujoco (snake_mujoco's 3D model: the pitch servos realise the mask, "
              '/sim/normal_forces holds the measured contact forces, and the torque '
              "node's equilibrium is only a prediction, on /sim/predicted_normal_forces)",
              choices=ENGINES, read_only=True),
        Param('env', '', "friction preset a..h ('' : use c_xo, c_yo)",
              choices=('', *ENVIRONMENTS)),
        Param('friction', DEFAULT_LAW, 'friction law: viscous (the paper\'s; c_xo, c_yo in '
              's/m) or coulomb (c_xo, c_yo are friction coefficients)', choices=tuple(LAWS),
              read_only=True),
        Param('slip_speed', SLIP_SPEED, "coulomb: the regularisation's slip speed epsilon "
              '[m/s]', *SLIP_SPEED_RANGE, read_only=True),
        Param('c_xo', 0.1, 'tangential friction coefficient (viscous [s/m], coulomb mu_x)',
              *RANGES['c_xo'], lo_open='c_xo' in OPEN_LOW),
        Param('c_yo', 0.5, 'normal friction coefficient (viscous [s/m], coulomb mu_y)',
              *RANGES['c_yo'], lo_open='c_yo' in OPEN_LOW),
        Param('control_period', 0.01, 'control step (free-run) [s]', 0.0005, 1.0,
              read_only=True),
        Param('integration_step', 0.01, 'largest RK4 sub-step [s] (default: one sub-step per '
              'control step); /clock goes out at every sub-step', 1e-5, 1.0),
        Param('mode', 'lockstep', 'lockstep: wait for the commands of each step; free_run: '
              'wall timer at real_time_factor', choices=('lockstep', 'free_run'),
              read_only=True),
        Param('real_time_factor', 1.0, 'sim seconds per wall second (free-run)', 0.0, 1000.0,
              lo_open=True),
        Param('k_p', 400.0, 'joint tracking stiffness [1/s^2]', 0.0, 1e6),
        Param('k_d', 40.0, 'joint tracking damping [1/s]', 0.0, 1e4),
        Param('command_timeout', 2.0, 'wall seconds to wait (lockstep) before naming the '
              'missing node (repeated)', 0.01, 3600.0),
        Param('torque_timeout', 0.5, 'wall seconds without valid pitch torques before the '
              'fallback (all links grounded); lockstep: only once the torque node is gone '
              'from the graph, or after malformed torques for the step', 0.0, 3600.0),
        Param('marker_period', 0.05, 'sim seconds between /sim/markers', 0.0, 60.0),
        Param('base_odom_period', 0.05, 'sim seconds between /sim/base_odom (also at the '
              "run's closing state; 0: every control step, like /sim/joint_states and "
              '/sim/normal_forces)', 0.0, 60.0),
        Param('view_rate', 25.0, 'Hz of sim time of the views: joint_states, tf and '
              "/sim/cm_odom go out at the run's first state, then every 1/view_rate sim "
              "seconds (on the step grid) and at the run's closing state (0: every control "
              'step)', 0.0, 1000.0),
        Param('lift_height', DEFAULT_LIFT_HEIGHT, 'tf: a link the mask lifts is drawn this '
              'high above the ground [m] (0: every link on the ground)', 0.0, 1.0,
              read_only=True),
        Param('publish_tf', True, "tf: every joint's frames (false: odom -> base_link only, "
              'for a robot_state_publisher fed by joint_states)', read_only=True),
        Param('max_ahead', 1000, 'commands (targets, masks, torques) for steps more than this '
              'many steps ahead of the simulator are dropped, with a throttled warning', 1,
              1_000_000),
        Param('wait_for', '', 'comma-separated nodes that must subscribe to every state topic '
              'before the state of step 0 goes out (e.g. energy_monitor)'),
        Param('force_residual_tol', 1e-6, 'largest equilibrium residual of received pitch '
              'torques [N]', 0.0, 1e3, lo_open=True),
        counts_param(),
    ]
