"""Writes engine_reference.csv: 200 random cases across gaits, end-link conventions and the
eight environments, simulated by the engine of the commit named in the file's first line.

    python make_engine_reference.py COMMIT > engine_reference.csv

with that commit's packages first on PYTHONPATH (e.g. unpacked by `git archive COMMIT`).

test_engine_reference.py checks that today's engine gives the same figures to 1e-9.
"""

import csv
import sys

import numpy as np
from snake_model.engine.simulation import Case, simulate

GAITS = ("lateral_undulation", "sidewinding", "sinus_lifting")
END_LINKS = ("serpenoid", "zero", "single")
ENVS = {"a": (0.01, 0.03), "b": (0.1, 0.3), "c": (0.01, 0.04), "d": (0.1, 0.4),
        "e": (0.01, 0.05), "f": (0.1, 0.5), "g": (0.01, 0.1), "h": (0.1, 1.0)}
FIELDS = ("gait", "end_links", "env", "alpha", "omega", "speed", "efficiency", "E_yaw",
          "E_pitch", "steps", "infeasible_steps")


def cases(count: int = 200, seed: int = 7):
    rng = np.random.default_rng(seed)
    for i in range(count):
        gait = GAITS[i % 3]
        end_links = END_LINKS[(i // 3) % 3]
        env = "abcdefgh"[(i // 9) % 8]
        alpha = float(rng.uniform(0.05, 1.9))
        omega = float(np.exp(rng.uniform(np.log(0.3), np.log(30.0))))
        yield gait, end_links, env, alpha, omega


def main() -> None:
    out = csv.writer(sys.stdout, lineterminator="\n")
    sys.stdout.write(f"# engine reference made by commit {sys.argv[1]}\n")
    out.writerow(FIELDS)
    for gait, end_links, env, alpha, omega in cases():
        r = simulate(Case(gait, alpha, omega, *ENVS[env], end_links=end_links))
        out.writerow((gait, end_links, env, repr(alpha), repr(omega), repr(r.speed),
                      repr(r.efficiency), repr(r.E_yaw), repr(r.E_pitch), r.steps,
                      r.infeasible_steps))


if __name__ == "__main__":
    main()
