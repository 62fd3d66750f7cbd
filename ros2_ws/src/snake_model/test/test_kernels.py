"""The compiled kernels (Cython, pure-Python mode): compiled where set-up built them, and the
same file run as plain Python (the debugging mode) gives the same simulation."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from snake_model.physics import dynamics, integrator, kernel_stamp, l1qp, statics_chain, statics_kkt

# Every module snake_model/setup.py compiles (its KERNELS list).
KERNELS = (dynamics, statics_chain, statics_kkt, integrator, l1qp)
SRC = Path(__file__).resolve().parents[1] / "snake_model" / "physics"

# Each kernel called directly on one irregular case (no symmetric angles, no zero rates, five
# of eleven links lifted, friction that differs per link and per direction), so that every
# term of every kernel moves the output: a coefficient changed in one of them shows as a
# difference far above rounding. Then a short simulation, which runs them all together.
RUN = """
import json, sys
import numpy as np
import snake_model.physics.dynamics as d
import snake_model.physics.statics_chain as c
import snake_model.physics.statics_kkt as s
import snake_model.physics.integrator as i
import snake_model.physics.l1qp as lq
from snake_model.physics.robot import Robot
from snake_model.physics.statics import EquilibriumSolver, equilibrium_residual
from snake_model.physics.tracking import Contact, closed_loop
from snake_model.engine.simulation import Case, simulate

out = {"compiled": [d.COMPILED, c.COMPILED, s.COMPILED, i.COMPILED, lq.COMPILED]}
n = 11
rng = np.random.default_rng(7)
robot = Robot(n=n)
q = np.concatenate(([0.31, -0.17, 0.43], 0.6 * rng.uniform(-1, 1, n - 1)))
q_dot = rng.uniform(-0.8, 0.8, n + 2)
cx, cy, ct = (rng.uniform(0.05, 0.6, n) for _ in range(3))
H, W, C = d.equations_of_motion(q, q_dot, cx, cy, ct, robot)
tau, w_ddot = d.computed_torque(H, W, C, rng.uniform(-2, 2, n - 1))
out["dynamics"] = [H.ravel().tolist(), W.tolist(), C.tolist(), tau.tolist(), w_ddot.tolist(),
                   d.base_velocity_at_rest(q, q_dot[3:], robot).tolist(),
                   d.friction_bar(np.cumsum(q[2:]), robot.l, cx, cy, ct,
                                  q_dot).tolist()]
phi = q[3:]
grounded = np.array([1, 1, 0, 0, 1, 1, 1, 0, 1, 0, 1], dtype=bool)
eq = EquilibriumSolver(n, robot.m, robot.l).solve(phi, grounded)
out["statics_kkt"] = [float(eq.solved), eq.p.tolist(), eq.tau_hat.tolist(),
                      eq.n_roll.tolist(), eq.f.tolist()]
k = n - 1
cs, sn = np.cos(phi), np.sin(phi)
t_in = rng.uniform(-0.5, 0.5, k)
n_roll, f, p, ends = np.zeros(k), np.zeros(k), np.zeros(n), np.zeros(2)
c.walk(cs, sn, t_in, robot.m * robot.g, robot.l, n_roll, f, p, ends)
res = c.residual(cs, sn, grounded.astype(np.uint8), n_roll * 1.01, t_in, f, p,
                 robot.m * robot.g, robot.l)
out["statics_chain"] = [n_roll.tolist(), f.tolist(), p.tolist(), ends.tolist(), res,
                        equilibrium_residual(phi, grounded, (eq.p, eq.tau_hat, eq.n_roll, eq.f),
                                             robot.m, robot.l, robot.g)]
y = np.concatenate((q, q_dot))
ref = (phi + 0.05, 0.3 * np.ones(k), -0.2 * np.ones(k))
dy, tau_cl = closed_loop(y, ref, Contact(cx, cy, ct, cx * 1e-3), robot, 20.0, 3.0)
out["closed_loop"] = [dy.tolist(), tau_cl.tolist()]
r = simulate(Case("sidewinding", 1.0, 5.0, 0.1, 0.5, periods=0.15))
cr = simulate(Case("sidewinding", 1.0, 5.0, 0.1, 0.5, periods=0.05, friction="coulomb",
                   slip_speed=1e-2, integrator="rk4"))
out["integrator"] = [r.speed, r.E_yaw, r.E_pitch, r.steps]
out["coulomb"] = [cr.speed, cr.E_yaw, cr.steps]
L = rng.normal(size=(3, 3))
gq = rng.normal(size=(9, 3))
xq, Sq = rng.normal(size=3), np.full(3, -1, dtype=np.intp)
itq = lq.solve(L @ L.T + 0.1 * np.eye(3), rng.normal(size=3), gq, 0.01 * rng.normal(size=9),
               rng.uniform(0.1, 2.0, 9), xq, Sq, 0, 1e-11, 200)
sv = simulate(Case("sinus_lifting", 1.0, 5.0, 0.1, 0.5, periods=0.1, friction="coulomb",
                   integrator="set-valued", steps_per_period=128))
out["l1qp"] = [xq.tolist(), Sq.tolist(), itq, sv.speed, sv.E_yaw]
print(json.dumps(out))
"""

# Rounding of one kernel's floating point in C against the same in Python: well under this.
# A changed coefficient (2.0 for 2.01 anywhere, say) moves outputs by 1e-4 or more.
REL = 1e-9


def _run(path_first: Path | None) -> dict:
    env = dict(os.environ)
    if path_first is not None:
        env["PYTHONPATH"] = f"{path_first}{os.pathsep}{env.get('PYTHONPATH', '')}"
    # cwd: ``python -c`` puts its working directory first on sys.path, ahead of PYTHONPATH (run
    # from a package folder, as colcon test does, that is the sources with their .so)
    out = subprocess.run([sys.executable, "-c", RUN], env=env, capture_output=True, text=True,
                         timeout=300, cwd=path_first)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout)


def _pure_copy(tmp_path: Path, plant: tuple[str, str, str] | None = None) -> Path:
    """The package sources without compiled modules; ``plant`` (file, old, new) edits one."""
    shutil.copytree(SRC.parent, tmp_path / "snake_model",
                    ignore=shutil.ignore_patterns("*.so", "*.c", "*.build.json", "__pycache__"))
    if plant is not None:
        name, old, new = plant
        path = tmp_path / "snake_model" / "physics" / name
        text = path.read_text()
        assert text.count(old) == 1, (name, old)
        path.write_text(text.replace(old, new))
    return tmp_path


def _differences(a: dict, b: dict) -> list[str]:
    bad = []
    for key in a:
        if key == "compiled":
            continue
        x = np.concatenate([np.ravel(np.asarray(v, dtype=float)) for v in a[key]])
        y = np.concatenate([np.ravel(np.asarray(v, dtype=float)) for v in b[key]])
        scale = max(1.0, float(np.max(np.abs(x))))
        err = float(np.max(np.abs(x - y))) / scale
        if not err <= REL:
            bad.append(f"{key}: max relative difference {err:.3g}")
    return bad


@pytest.fixture(scope="module")
def compiled_run() -> dict:
    return _run(None)


def test_every_compiled_kernel_is_compared():
    """The comparison covers exactly the modules setup.py compiles."""
    setup = (SRC.parents[1] / "setup.py").read_text()
    listed = setup.split("KERNELS = [", 1)[1].split("]", 1)[0]
    names = {name.strip(" '\"").split(".")[-1] for name in listed.split(",")}
    assert names == {m.__name__.rsplit(".", 1)[-1] for m in KERNELS}


def test_kernels_are_compiled_where_built():
    built = {p.name.split(".")[0] for p in SRC.glob("*.so")}
    if not built:
        pytest.skip("no compiled kernels beside the sources (run scripts/setup.sh)")
    for module in KERNELS:
        assert module.COMPILED, module.__name__
    assert kernel_stamp.problems(SRC) == []


def test_pure_python_mode_gives_the_same_results(tmp_path, compiled_run):
    """The kernel sources without their compiled modules, first on the path, run as Python."""
    plain = _run(_pure_copy(tmp_path))
    assert plain["compiled"] == [False] * len(KERNELS)
    assert plain["integrator"][3] == compiled_run["integrator"][3]  # steps
    assert plain["coulomb"][2] == compiled_run["coulomb"][2]  # the Coulomb law's steps
    assert _differences(compiled_run, plain) == []


# One coefficient per kernel, changed by 1 % or less in the pure copy: the comparison must see it.
PLANTS = [
    ("dynamics.py", "f = self.m * (2.0 * (n - 1 - i) + 1.0)",
     "f = self.m * (2.0 * (n - 1 - i) + 1.01)"),
    ("statics_chain.py", "w[0], w[1] = self.s[g - 1] / self.l if g > 0 else 0.0, -2.0",
     "w[0], w[1] = self.s[g - 1] / self.l if g > 0 else 0.0, -2.02"),
    ("statics_chain.py", "p[k] = mg + f_lo", "p[k] = 1.001 * mg + f_lo"),
    ("integrator.py", "y[b, m] += h / 6.0 * (", "y[b, m] += h / 6.01 * ("),
    ("l1qp.py", "M[i, j] = A[i, j]", "M[i, j] = 1.01 * A[i, j]"),
]


@pytest.mark.slow
@pytest.mark.parametrize("plant", PLANTS, ids=["dynamics", "chain_row", "chain_walk", "rk4",
                                                    "l1qp"])
def test_comparison_sees_a_changed_coefficient(tmp_path, compiled_run, plant):
    """The test above must be able to fail: a kernel edited without a rebuild (what the pure
    copy with one planted change stands for) differs from the compiled one."""
    if not any(m.COMPILED for m in KERNELS):
        pytest.skip("no compiled kernels to compare with")
    plain = _run(_pure_copy(tmp_path, plant))
    assert _differences(compiled_run, plain) != []


def test_stale_kernel_is_reported(tmp_path):
    """kernel_stamp: a .so whose source changed, whose record is missing, or which is not the
    .so its record describes is reported; a matching one is not."""
    src, so = tmp_path / "k.py", tmp_path / "k.cpython-311-x86_64-linux-gnu.so"
    src.write_text("x = 1\n")
    so.write_bytes(b"\x7fELF built from x = 1")
    assert len(kernel_stamp.problems(tmp_path)) == 1  # no record
    kernel_stamp.write(so, src)
    assert kernel_stamp.problems(tmp_path) == []
    (tmp_path / "k.pxd").write_text("cdef int y\n")
    assert "different k.py" in kernel_stamp.problems(tmp_path)[0]
    (tmp_path / "k.pxd").unlink()
    src.write_text("x = 2\n")
    assert "different k.py" in kernel_stamp.problems(tmp_path)[0]
    src.write_text("x = 1\n")
    assert kernel_stamp.problems(tmp_path) == []
    so.write_bytes(b"\x7fELF another build")
    assert "not the .so" in kernel_stamp.problems(tmp_path)[0]


def test_kernels_take_read_only_arrays():
    """Arrays that wrap a message's buffer are read-only: the wrappers copy them."""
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
