"""The simulator node's parameters: one table, with ranges (the run fields from
snake_model.fields, then the simulator's own)."""

from __future__ import annotations

from snake_model.fields import FIELDS
from snake_ros_common.parameters import Param, counts_param, field_params

ENGINES = FIELDS['engine'].choices


def simulator_params() -> list[Param]:
    return [
        *field_params('simulator', ('links', 'mass', 'half_length', 'engine', 'env', 'friction',
                                    'slip_speed', 'c_xo', 'c_yo', 'control_period')),
        Param('integration_step', 0.01, 'largest RK4 sub-step [s] (default: one sub-step per '
              'control step); /clock goes out at every sub-step', 1e-5, 1.0),
        *field_params('simulator', ('mode',)),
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
        *field_params('simulator', ('lift_height',)),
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
