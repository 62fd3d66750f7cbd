"""Offline engine benchmark: wall time per simulation, integration steps and the median
equilibrium solve time, for the paper's check case and a slow lateral-undulation case.

Run: `make bench` (or `python bench/bench_offline.py` after `source scripts/env.sh`).
Target (issue 2): the check case in under 0.5 s on one core.
"""

import statistics
import time

import numpy as np
from snake_gait_controller.grounding import serpenoid_mask
from snake_gait_controller.serpenoid import serpenoid
from snake_gait_controller.simulation import Case, simulate
from snake_sim.environments import environment
from snake_sim.statics import EquilibriumSolver

CASES = {
    "check case: sidewinding alpha=1.0 omega=5 env f": Case("sidewinding", 1.0, 5.0,
                                                            *environment("f")),
    "lateral_undulation alpha=0.5 omega=0.5 env b": Case("lateral_undulation", 0.5, 0.5,
                                                         *environment("b")),
    "sinus_lifting alpha=1.0 omega=5 env f": Case("sinus_lifting", 1.0, 5.0, *environment("f")),
}
REPEATS = 5


def median_solve_time(case: Case, samples: int = 400) -> float:
    """Median wall time of one equilibrium solve along the case's gait."""
    r = case.robot
    solver = EquilibriumSolver(r.n, r.m, r.l, r.g)
    times = []
    for psi in np.linspace(0.0, 2 * np.pi, samples, endpoint=False):
        phi, phi_dot, _ = serpenoid(psi, case.omega, case.alpha, case.T, r.n)
        mask = serpenoid_mask(psi, case.alpha, case.T, r.n, case.gait, case.k, case.end_links)
        t0 = time.perf_counter()
        solver.solve(phi, mask, phi_dot)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    print(f"offline engine, best of {REPEATS} runs, one process (one core)")
    print(f"{'case':50s} {'wall [s]':>9s} {'steps':>6s} {'us/step':>8s} {'solve [us]':>10s}")
    for name, case in CASES.items():
        walls = []
        for _ in range(REPEATS):
            t0 = time.perf_counter()
            res = simulate(case)
            walls.append(time.perf_counter() - t0)
        best = min(walls)
        solve = median_solve_time(case) * 1e6
        print(f"{name:50s} {best:9.3f} {res.steps:6d} {best / res.steps * 1e6:8.0f} "
              f"{solve:10.0f}")
        if name.startswith("check case"):
            verdict = "meets" if best < 0.5 else "MISSES"
            print(f"  check case {best:.3f} s: {verdict} the 0.5 s target "
                  f"(ratio {best / 0.5:.2f} of the target)")


if __name__ == "__main__":
    main()
