"""The two engines side by side: each gait's check case (alpha 1, omega 5, env f,
2.1 periods) through the planar engine and through the 3D model on MuJoCo, in process (after a
warm-up, medians of ROUNDS, wall and CPU, and the 3D time per MuJoCo step), and the whole
`simulate [--engine mujoco]` process from a shell (env.sh sourced), medians. Targets: the 3D
check case through `simulate --engine mujoco` at most 1 s as a whole process. This machine is
shared: the load average is printed with the figures.

Run: `make bench` (or `python bench/bench_engines.py [ROUNDS]` after `source scripts/env.sh`).
"""

import os
import statistics
import subprocess
import sys
import time

GAITS = ("lateral_undulation", "sidewinding", "sinus_lifting")


def in_process(rounds: int) -> None:
    from snake_model.engine.case import Case
    from snake_model.engine.simulation import simulate as simulate_planar
    from snake_mujoco.simulation import simulate as simulate_3d

    print(f"{'gait':20s} {'planar wall':>12s} {'3D wall':>10s} {'3D CPU':>9s} "
          f"{'3D us/step':>11s} {'speed 2D':>9s} {'speed 3D':>9s}")
    for gait in GAITS:
        case = Case(gait, 1.0, 5.0, 0.1, 0.5)
        figures = {}
        for name, fn in (("planar", simulate_planar), ("3d", simulate_3d)):
            result = fn(case)  # warm-up
            walls, cpus = [], []
            for _ in range(rounds):
                w, c = time.perf_counter(), time.process_time()
                fn(case)
                walls.append(time.perf_counter() - w)
                cpus.append(time.process_time() - c)
            figures[name] = (statistics.median(walls), statistics.median(cpus), result)
        w3, c3, r3 = figures["3d"]
        print(f"{gait:20s} {1e3 * figures['planar'][0]:9.1f} ms {1e3 * w3:7.0f} ms "
              f"{1e3 * c3:6.0f} ms {1e6 * w3 / r3.steps:8.0f} us {figures['planar'][2].speed:9.4f}"
              f" {r3.speed:9.4f}")


def whole_process(rounds: int) -> None:
    base = [sys.executable, "-m", "snake_study.cli.simulate", "--gait", "sidewinding",
            "--alpha", "1", "--omega", "5", "--env", "f", "--json"]
    for label, extra in (("planar", []), ("mujoco", ["--engine", "mujoco"])):
        walls = []
        for _ in range(rounds):
            w = time.perf_counter()
            subprocess.run(base + extra, check=True, stdout=subprocess.DEVNULL)
            walls.append(time.perf_counter() - w)
        print(f"whole `simulate --engine {label}` (check case, sidewinding): median "
              f"{statistics.median(walls):.2f} s, min {min(walls):.2f} s of {rounds}")


def main() -> int:
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    in_process(rounds)
    whole_process(rounds)
    print(f"load average {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
