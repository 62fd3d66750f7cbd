"""The gait node's parameters: one table with ranges, and the check across them (alpha < n/(4T)).

The grounding rule is a member of the lifting-pattern family (lifting_patterns.LiftingPattern):
``gait`` sets the direction test (sidewinding: on, sinus_lifting: off), ``k_phi`` the threshold,
``lift_phase`` the phase offset delta and ``lift_windows`` the windows per wave m. The defaults
(k_phi <= 0: the gait's own, delta 0, m 1) are the paper's criteria; lateral undulation grounds
every link whatever they are.
"""

from __future__ import annotations

from snake_model.fields import FIELDS
from snake_model.gait.gait_generator import never_grounds
from snake_model.spec import alpha_max
from snake_ros_common.parameters import Param, ParameterError, counts_param, field_params


def gait_params() -> list[Param]:
    return [
        *field_params('gait', ('gait', 'alpha', 'omega', 'T', 'k_phi', 'lift_phase',
                               'lift_windows', 'links', 'end_links', 'control_period',
                               'duration')),
        Param('lookahead', 4, 'steps published ahead of the simulator (lockstep)', 0, 1000),
        Param('publish_batch', 1, 'lockstep: publish once at least this many steps (at most '
              'lookahead) are due, in one burst (fewer wake-ups downstream); 1: every step',
              1, 1000),
        Param('ramp_time', 0.5, 'blend time of an alpha or T change [s]', 0.0, 60.0),
        *field_params('gait', ('mode',)),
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
    k_phi = FIELDS['k_phi'].range
    if v['k_phi'] > 0.0 and v['k_phi'] not in k_phi:
        raise ParameterError(f"parameter 'k_phi' must be in {k_phi.text()} (or <= 0: the "
                             f"gait's default); got {v['k_phi']!r}")
    if never_grounds(v):  # no step of such a run could stand
        k_phi = v['k_phi'] if v['k_phi'] > 0 else 'the gait\'s'
        raise ParameterError(
            f"parameter 'k_phi' (with lift_phase={v['lift_phase']!r}, lift_windows="
            f"{v['lift_windows']!r}): the rule grounds no link at any step (k_phi={k_phi}, "
            f"gait {v['gait']}, alpha={v['alpha']!r}): no equilibrium; raise k_phi toward 1 "
            f"or choose another lifting pattern")
