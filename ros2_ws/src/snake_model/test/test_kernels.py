"""The compiled kernels (Cython, pure-Python mode): compiled where set-up built them, and the
same file run as plain Python (the debugging mode) gives the same simulation."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from snake_model.physics import dynamics, integrator, statics_kkt

KERNELS = (dynamics, integrator, statics_kkt)
SRC = Path(__file__).resolve().parents[1] / "snake_model" / "physics"

RUN = """
import json, sys
import snake_model.physics.dynamics as d
import snake_model.physics.statics_kkt as s
import snake_model.physics.integrator as i
from snake_model.engine.simulation import Case, simulate
r = simulate(Case("sidewinding", 1.0, 5.0, 0.1, 0.5, periods=0.15))
c = simulate(Case("sidewinding", 1.0, 5.0, 0.1, 0.5, periods=0.05, friction="coulomb",
                  slip_speed=1e-2))
print(json.dumps({"compiled": [d.COMPILED, s.COMPILED, i.COMPILED], "speed": r.speed,
                  "E_yaw": r.E_yaw, "E_pitch": r.E_pitch, "steps": r.steps,
                  "coulomb_speed": c.speed, "coulomb_E_yaw": c.E_yaw, "coulomb_steps": c.steps}))
"""


def _run(path_first: Path | None) -> dict:
    env = dict(os.environ)
    if path_first is not None:
        env["PYTHONPATH"] = f"{path_first}{os.pathsep}{env.get('PYTHONPATH', '')}"
    out = subprocess.run([sys.executable, "-c", RUN], env=env, capture_output=True, text=True,
                         timeout=300, check=True)
    return json.loads(out.stdout)


def test_kernels_are_compiled_where_built():
    built = {p.name.split(".")[0] for p in SRC.glob("*.so")}
    if not built:
        pytest.skip("no compiled kernels beside the sources (run scripts/setup.sh)")
    for module in KERNELS:
        assert module.COMPILED, module.__name__


def test_pure_python_mode_gives_the_same_run(tmp_path):
    """The kernel sources without their compiled modules, first on the path, run as Python."""
    shutil.copytree(SRC.parent, tmp_path / "snake_model",
                    ignore=shutil.ignore_patterns("*.so", "*.c", "__pycache__"))
    compiled, plain = _run(None), _run(tmp_path)
    assert plain["compiled"] == [False, False, False]
    assert plain["steps"] == compiled["steps"]
    assert plain["coulomb_steps"] == compiled["coulomb_steps"]
    for key in ("speed", "E_yaw", "E_pitch", "coulomb_speed", "coulomb_E_yaw"):
        assert plain[key] == pytest.approx(compiled[key], rel=1e-12), key


def test_kernels_take_read_only_arrays():
    """Arrays that wrap a message's buffer are read-only: the wrappers copy them."""
    import numpy as np
    from snake_model.physics.robot import Robot
    from snake_model.physics.statics import EquilibriumSolver, equilibrium_residual
    from snake_model.physics.tracking import Contact, closed_loop
    def frozen(a):
        a = np.array(a, dtype=a.dtype if hasattr(a, "dtype") else float)
        a.setflags(write=False)
        return a

    robot = Robot(n=8)
    phi = frozen(0.3 * np.sin(np.arange(7)))
    grounded = frozen(np.ones(8, dtype=bool))
    eq = EquilibriumSolver(8, robot.m, robot.l).solve(phi, grounded)
    assert eq.solved
    arrays = tuple(frozen(a) for a in (eq.p, eq.tau_hat, eq.n_roll, eq.f))
    assert equilibrium_residual(phi, grounded, arrays, robot.m, robot.l, robot.g) < 1e-9
    y = frozen(np.concatenate(([0.0, 0.0, 0.1], phi, np.zeros(10))))
    contact = Contact(*(frozen(a) for a in (eq.p, eq.p * 0.1, eq.p * 0.5, eq.p * 1e-4)))
    dy, tau = closed_loop(y, (phi, phi * 0, phi * 0), contact, robot, 1.0, 1.0)
    assert np.all(np.isfinite(dy)) and np.all(np.isfinite(tau))
