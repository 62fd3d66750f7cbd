"""Offline engine benchmark: the compiled engine beside the numpy engine it replaced (commit
BASELINE, unpacked from git into a temporary folder), measured in one run, alternating.

- in-process: each gait's check case (alpha 1, omega 5, env f) after warm-up, wall and CPU;
- the equilibrium solve along the check case (what the torque node does per step);
- cost growth: engine CPU time per simulated second for n = 4, 8, 16, 32, 64 (each gait), with
  the RK4 steps and mask pieces of each case (more links: more mask switches per period, each
  a piece boundary, so more steps and more equilibrium rows);
- the whole `simulate` process from a shell (env.sh sourced), first run and later runs.

Run: `make bench` (or `python bench/bench_offline.py [ROUNDS]` after `source scripts/env.sh`).
`--against-tree DIR` measures the compiled engine of another built checkout (its package
sources with the kernels setup.sh copied beside them, e.g. /work/main) instead of the numpy
engine: a side-by-side of two compiled engines, alternating.
Targets: check case <= 25 ms, whole process <= 0.3 s, solve <= 20 us,
n = 64 within 4x of n = 16. Medians; this machine is shared and noisy.
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from _baseline import BASELINE, baseline_tree

ROOT = Path(__file__).resolve().parents[1]
GAITS = ("lateral_undulation", "sidewinding", "sinus_lifting")
LINKS = (4, 8, 16, 32, 64)
CHECK = ["--alpha", "1", "--omega", "5", "--env", "f"]

WORKER = r"""
import json, statistics, sys, time
import numpy as np
from snake_model.gait.rules import serpenoid_mask
from snake_model.gait.serpenoid import serpenoid
from snake_model.engine.simulation import Case, simulate
from snake_model.physics.statics import EquilibriumSolver
GAITS, LINKS, REPEATS = json.loads(sys.argv[1])
out = {"check": {}, "cpu": {}, "per_sim_s": {}, "steps": {}}
for gait in GAITS:
    case = Case(gait, 1.0, 5.0, 0.1, 0.5)
    simulate(case)
    walls, cpus = [], []
    for _ in range(REPEATS):
        w, c = time.perf_counter(), time.process_time()
        simulate(case)
        walls.append(time.perf_counter() - w)
        cpus.append(time.process_time() - c)
    out["check"][gait] = statistics.median(walls)
    out["cpu"][gait] = statistics.median(cpus)
    for n in LINKS:
        case = Case(gait, 0.9 * min(1.0, n / 16), 5.0, 0.1, 0.5, links=n, periods=1.0)
        res = simulate(case)
        pieces = len(case.breakpoints()) - 1 if hasattr(case, "breakpoints") else None
        out["steps"][f"{gait}/{n}"] = [getattr(res, "steps", None), pieces]
        cpus = []
        for _ in range(max(1, REPEATS // 2)):
            c = time.process_time()
            simulate(case)
            cpus.append(time.process_time() - c)
        out["per_sim_s"][f"{gait}/{n}"] = statistics.median(cpus) / case.t_end
case = Case("sidewinding", 1.0, 5.0, 0.1, 0.5)
solver = EquilibriumSolver(16, case.robot.m, case.robot.l, case.robot.g)
times = []
for psi in np.linspace(0.0, 2 * np.pi, 400, endpoint=False):
    phi, phi_dot, _ = serpenoid(psi, case.omega, case.alpha, case.T, 16)
    mask = serpenoid_mask(psi, case.alpha, case.T, 16, case.gait, case.k, case.end_links)
    t0 = time.perf_counter()
    solver.solve(phi, mask, phi_dot)
    times.append(time.perf_counter() - t0)
out["solve_us"] = statistics.median(times) * 1e6
print(json.dumps(out))
"""


def measure(env: dict, repeats: int) -> dict:
    args = json.dumps([GAITS, LINKS, repeats])
    out = subprocess.run([sys.executable, "-c", WORKER, args], env=env, check=True,
                         capture_output=True, text=True)
    return json.loads(out.stdout)


def process_times(env: dict, command: list[str], runs: int) -> list[float]:
    script = ("import subprocess, sys, time\n"
              "t = time.perf_counter()\n"
              "subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL)\n"
              "print(time.perf_counter() - t)\n")
    times = []
    for _ in range(runs):
        out = subprocess.run([sys.executable, "-c", script, *command], env=env, check=True,
                             capture_output=True, text=True)
        times.append(float(out.stdout))
    return times


def ratio_line(name: str, new: float, old: float | None, unit: str, target: float | None,
               scale: float = 1.0) -> None:
    old_s = f"{old * scale:10.2f}" if old is not None else f"{'-':>10s}"
    ratio = f"{old / new:7.1f}x" if old is not None else f"{'':>8s}"
    verdict = ""
    if target is not None:
        verdict = f"  target {target * scale:g} {unit}: {'meets' if new <= target else 'MISSES'}"
    print(f"  {name:44s} {new * scale:10.2f} {old_s} {ratio}{verdict}")


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser(description="offline engine benchmark (make bench)")
    ap.add_argument("rounds", nargs="?", type=int, default=2,
                    metavar="ROUNDS", help="alternating rounds of both engines, 1-100 (2)")
    ap.add_argument("--against-tree", metavar="DIR",
                    help="a built checkout whose compiled engine is the 'before' column")
    args = ap.parse_args()
    rounds = args.rounds
    if not 1 <= rounds <= 100:
        ap.error(f"ROUNDS must be in [1, 100]; got {rounds}")
    if args.against_tree:
        side_by_side(Path(args.against_tree), rounds)
        return
    with tempfile.TemporaryDirectory() as tmp:
        old_env = baseline_tree(Path(tmp))
        new_env = dict(os.environ)
        new_runs, old_runs = [], []
        for _ in range(rounds):  # alternate: both engines see the same machine
            new_runs.append(measure(new_env, 9))
            if old_env is not None:
                old_runs.append(measure(old_env, 5))
        exe = ROOT / "ros2_ws/install/snake_gait_controller/lib/snake_gait_controller/simulate"
        new_cmd = [str(exe), "--gait", "sidewinding", *CHECK]
        first = process_times(new_env, new_cmd, 1)[0]
        new_proc, old_proc = [], []
        for _ in range(5):
            new_proc += process_times(new_env, new_cmd, 1)
            if old_env is not None:
                old_proc += process_times(old_env, [sys.executable, "-m",
                                                    "snake_study.cli.simulate",
                                                    "--gait", "sidewinding", *CHECK], 1)

    def med(runs: list[dict], *keys: str) -> float | None:
        if not runs:
            return None
        vals = []
        for r in runs:
            v = r
            for k in keys:
                v = v[k]
            vals.append(v)
        return statistics.median(vals)

    print(f"offline engine: compiled (this tree) vs numpy engine of commit {BASELINE}; medians "
          f"over {rounds} alternating rounds")
    print(f"  {'figure':44s} {'now':>10s} {'before':>10s} {'ratio':>8s}")
    for gait in GAITS:
        ratio_line(f"check case, {gait} [ms]", med(new_runs, "check", gait),
                   med(old_runs, "check", gait), "ms", 0.025, 1e3)
        ratio_line("  CPU time [ms]", med(new_runs, "cpu", gait), med(old_runs, "cpu", gait),
                   "ms", None, 1e3)
    ratio_line("equilibrium solve, median [us]", med(new_runs, "solve_us"),
               med(old_runs, "solve_us"), "us", 20.0)
    ratio_line("whole `simulate` process, median [s]", statistics.median(new_proc),
               statistics.median(old_proc) if old_proc else None, "s", 0.3)
    print(f"  first `simulate` process {first:.3f} s, later runs {min(new_proc):.3f}-"
          f"{max(new_proc):.3f} s (kernels compiled at set-up, nothing compiled at start)")
    print("cost growth: engine CPU time per simulated second [ms/s] (alpha 0.9 min(1, n/16), "
          "omega 5, env f, one period)")
    print(f"  {'gait':20s}" + "".join(f"{'n=' + str(n):>16s}" for n in LINKS)
          + f"{'64 vs 16':>10s}")
    for gait in GAITS:
        cells, row_new = "", {}
        for n in LINKS:
            new = med(new_runs, "per_sim_s", f"{gait}/{n}")
            old = med(old_runs, "per_sim_s", f"{gait}/{n}")
            row_new[n] = new
            cells += f"{new * 1e3:8.1f}" + (f" ({old * 1e3:5.0f})" if old else " " * 8)
        growth = row_new[64] / row_new[16]
        print(f"  {gait:20s}{cells}{growth:9.1f}x  (target <= 4x: "
              f"{'meets' if growth <= 4 else 'MISSES'})")
    print("  (in brackets: the numpy engine)")
    print("  RK4 steps / mask pieces of each case (this tree):")
    for gait in GAITS:
        counts = [new_runs[0]["steps"][f"{gait}/{n}"] for n in LINKS]
        print(f"  {gait:20s}" + "".join(f"{f'{steps} / {pieces}':>16s}"
                                        for steps, pieces in counts))


def tree_env(tree: Path) -> dict:
    """The environment that imports the packages (sources and copied kernels) of ``tree``."""
    env = dict(os.environ)
    src = [str(p) for p in sorted((tree / "ros2_ws/src").iterdir()) if (p / p.name).is_dir()]
    env["PYTHONPATH"] = os.pathsep.join([*src, env.get("PYTHONPATH", "")])
    return env


def side_by_side(tree: Path, rounds: int) -> None:
    """This tree's compiled engine beside ``tree``'s, alternating, medians of every round."""
    envs = {"this tree": tree_env(ROOT), str(tree): tree_env(tree)}
    runs: dict[str, list[dict]] = {k: [] for k in envs}
    for _ in range(rounds):
        for name, env in envs.items():
            runs[name].append(measure(env, 9))
    print(f"offline engine, compiled: this tree ({ROOT}) vs {tree}; medians over {rounds} "
          "alternating rounds (9 runs each)")
    print(f"  {'figure':44s} {'this tree':>10s} {'other':>10s} {'ratio':>8s}")
    new, old = runs["this tree"], runs[str(tree)]
    for gait in GAITS:
        ratio_line(f"check case, {gait} [ms]", statistics.median(r["check"][gait] for r in new),
                   statistics.median(r["check"][gait] for r in old), "ms", None, 1e3)
        ratio_line("  CPU time [ms]", statistics.median(r["cpu"][gait] for r in new),
                   statistics.median(r["cpu"][gait] for r in old), "ms", None, 1e3)
        for n in LINKS:
            key = f"{gait}/{n}"
            ratio_line(f"  CPU per simulated second, n = {n} [ms/s]",
                       statistics.median(r["per_sim_s"][key] for r in new),
                       statistics.median(r["per_sim_s"][key] for r in old), "ms/s", None, 1e3)
    print("  (ratio: other / this tree; above 1 means this tree is faster)")


if __name__ == "__main__":
    main()
