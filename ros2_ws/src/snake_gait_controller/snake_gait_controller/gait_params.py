"""The gait node's parameters: one table with ranges, and the check across them (alpha < n/(4T)).

The grounding rule is a member of the lifting-pattern family (lifting_patterns.LiftingPattern):
``gait`` sets the direction test (sidewinding: on, sinus_lifting: off), ``k_phi`` the threshold,
``lift_phase`` the phase offset delta and ``lift_windows`` the windows per wave m. The defaults
(k_phi <= 0: the gait's own, delta 0, m 1) are the paper's criteria; lateral undulation grounds
every link whatever they are.
"""

from __future__ import annotations

import math

from snake_model.gait.gait_generator import never_grounds
from snake_model.gait.grounding import END_LINKS, GAITS
from snake_model.gait.lifting_patterns import MAX_WINDOWS
from snake_model.physics.robot import N_LINKS_RANGE
from snake_model.spec import RANGES, alpha_max
from snake_ros_common.parameters import Param, ParameterError, counts_param


def gait_params() -> list[Param]:
    lo, hi = N_LINKS_RANGE
    return [
        Param('gait', 'sidewinding', 'gait whose grounding criterion makes the masks',
              choices=GAITS),
        Param('alpha', 1.0, 'winding angle alpha [rad], < links/(4T)', 0.0, 16.0, lo_open=True,
              hi_open=True),
        Param('omega', 5.0, 'bending angular frequency [rad/s]', *RANGES['omega']),
        Param('T', 2.0, 'spatial frequency: waves per body length', *RANGES['T']),
        Param('k_phi', 0.0, 'grounding threshold factor; <= 0: the gait default', -1.0, 1.0),
        Param('lift_phase', 0.0, 'lifting pattern: phase offset delta of the lifting wave '
              '[rad]; 0: the paper\'s criteria', 0.0, 2.0 * math.pi, hi_open=True),
        Param('lift_windows', 1, 'lifting pattern: lifting windows per curvature wave m; 1: '
              'the paper\'s criteria', 1, MAX_WINDOWS),
        Param('links', 16, 'number of links n', lo, hi, read_only=True),
        Param('end_links', 'serpenoid', 'end-link convention of the grounding criteria',
              choices=END_LINKS),
        Param('control_period', 0.01, 'control step dt [s]', 0.0005, 1.0, read_only=True),
        Param('duration', 0.0, 'run length [s] (last step shortened to end on it); 0: endless',
              0.0, 1e6, read_only=True),
        Param('lookahead', 4, 'steps published ahead of the simulator (lockstep)', 0, 1000),
        Param('publish_batch', 1, 'lockstep: publish once at least this many steps (at most '
              'lookahead) are due, in one burst (fewer wake-ups downstream); 1: every step',
              1, 1000),
        Param('ramp_time', 0.5, 'blend time of an alpha or T change [s]', 0.0, 60.0),
        Param('mode', 'lockstep', 'lockstep: paced by the simulator; free_run: sim-time timer',
              choices=('lockstep', 'free_run'), read_only=True),
        Param('wait_for', 'simulator,torque',
              'comma-separated nodes that must subscribe to /gait/yaw_targets before step 0 '
              'goes out'),
        counts_param(),
    ]


def check_gait_values(v: dict) -> None:
    a_hi = alpha_max(v['links'], v['T'])
    if not 0.0 < v['alpha'] < a_hi:
        raise ParameterError(f"parameter 'alpha' must be in (0, {a_hi:g}) rad "
                             f"(links/(4T), so that |phi| < pi/2); got {v['alpha']!r}")
    lo, hi = RANGES['k_phi']
    if v['k_phi'] > 0.0 and not lo <= v['k_phi'] <= hi:
        raise ParameterError(f"parameter 'k_phi' must be in [{lo:g}, {hi:g}] (or <= 0: the "
                             f"gait's default); got {v['k_phi']!r}")
    if never_grounds(v):  # no step of such a run could stand
        k_phi = v['k_phi'] if v['k_phi'] > 0 else 'the gait\'s'
        raise ParameterError(
            f"parameter 'k_phi' (with lift_phase={v['lift_phase']!r}, lift_windows="
            f"{v['lift_windows']!r}): the rule grounds no link at any step (k_phi={k_phi}, "
            f"gait {v['gait']}, alpha={v['alpha']!r}): no equilibrium; raise k_phi toward 1 "
            f"or choose another lifting pattern")
