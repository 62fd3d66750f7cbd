"""The limit where both models must agree: lateral undulation (every link grounded, p = m g),
low omega, the viscous law. As the step, the contact softness (time constant 2 dt) and the
servos' stiffness (bandwidth 0.05 / dt) shrink together, the 3D speed and efficiency approach
the planar engine's. The residual gap is first order in dt (MuJoCo's semi-implicit Euler
against the planar RK4, the friction's normal forces a step old) plus the servos' tracking lag
(no acceleration feed-forward), which shrinks with their stiffness."""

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
        assert sp1 < 0.6 * sp0 and ef1 < 0.8 * ef0, gaps  # shrinking with the step
    sp, ef = gaps[-1]
    assert sp < 2e-3 and ef < 1e-2, gaps
