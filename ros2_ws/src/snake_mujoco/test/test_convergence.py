"""The limit where both models must agree: lateral undulation (every link grounded, p = m g),
low omega, the viscous law. As the step, the contact softness (time constant 2 dt) and the
servos' stiffness (bandwidth 0.05 / dt) shrink together, the 3D speed and efficiency approach
the planar engine's. The gap is first order in dt: it halves with every halving (measured,
speed / efficiency / E_yaw against the planar engine: +6.1e-3 / +2.3e-3 / +3.7e-3 at 2 ms,
+3.0e-3 / +1.2e-3 / +1.9e-3 at 1 ms, +1.5e-3 / +5.9e-4 / +9.2e-4 at 0.5 ms, +3.8e-4 / +1.5e-4
/ +2.3e-4 at 0.125 ms): MuJoCo's semi-implicit Euler step against the planar engine's RK4 (the
servos' tracking error, 9e-6 rad RMS at 1 ms, shrinks faster). Nothing else is left over:
with every link grounded on a flat floor p = m g, as in the planar model."""

import pytest
from snake_model.engine.case import Case
from snake_model.engine.simulation import simulate as simulate_planar
from snake_mujoco.engine import Options3D
from snake_mujoco.model import ModelOptions
from snake_mujoco.simulation import simulate

CASE = Case("lateral_undulation", 1.0, 1.0, 0.1, 0.5, periods=1.0)
LADDER = (2e-3, 1e-3, 5e-4)  # [s]


def ladder_options(dt: float) -> Options3D:
    """The 3D model refined together: step dt, contact time constant 2 dt, servo 0.05/dt Hz."""
    return Options3D(model=ModelOptions(dt=dt, timeconst=2 * dt, servo_hz=0.05 / dt))


@pytest.mark.slow
def test_lateral_undulation_converges_to_the_planar_engine() -> None:
    planar = simulate_planar(CASE)
    gaps = []
    for dt in LADDER:
        s = simulate(CASE, ladder_options(dt)).summary()
        gaps.append((abs(s["speed"] / planar.speed - 1), abs(s["efficiency"] / planar.efficiency
                                                               - 1)))
    for (sp0, ef0), (sp1, ef1) in zip(gaps[:-1], gaps[1:], strict=True):
        assert 0.4 < sp1 / sp0 < 0.6 and 0.4 < ef1 / ef0 < 0.6, gaps  # first order
    sp, ef = gaps[-1]
    assert sp < 2e-3 and ef < 1e-3, gaps
