"""Coulomb friction's slip speed epsilon: the figures of the check cases (each gait, alpha 1,
omega 5, environment f, 2.1 periods) as epsilon shrinks, and their distance from the
epsilon -> 0 limit, estimated by Richardson extrapolation of the two smallest epsilons
(first order: the change from 3 epsilon to epsilon, times 1/2).

Run: `python bench/epsilon_convergence.py [EPS,EPS,...]` after `source scripts/env.sh`
(minutes: the step is bound by epsilon, friction.friction_rate). docs/model.md quotes it.
"""

import sys
import time

from snake_model.engine.case import Case
from snake_model.engine.simulation import simulate

GAITS = ("lateral_undulation", "sidewinding", "sinus_lifting")
DEFAULT_EPS = (1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5)
FIGURES = ("speed", "efficiency", "E_yaw")


def main() -> None:
    eps_list = (tuple(float(e) for e in sys.argv[1].split(",")) if len(sys.argv) > 1
                else DEFAULT_EPS)
    print("epsilon convergence, check cases (alpha 1, omega 5, env f, mu_x 0.1, mu_y 0.5)")
    for gait in GAITS:
        rows = []
        for eps in eps_list:
            t0 = time.process_time()
            r = simulate(Case(gait, 1.0, 5.0, 0.1, 0.5, friction="coulomb", slip_speed=eps,
                              integrator="rk4"))
            rows.append((eps, [getattr(r, f) for f in FIGURES], r.steps,
                         time.process_time() - t0))
        (e1, f1, _, _), (e2, f2, _, _) = rows[-2], rows[-1]
        ratio = e2 / e1
        limit = [b + (b - a) * ratio / (1 - ratio) for a, b in zip(f1, f2, strict=True)]
        print(f"{gait}: limit (Richardson, first order) " + ", ".join(
            f"{k} {v:.6g}" for k, v in zip(FIGURES, limit, strict=True)))
        print(f"  {'epsilon':>9s} " + "".join(f"{k:>12s} {'rel.err':>8s}" for k in FIGURES)
              + f" {'steps':>9s} {'CPU s':>7s}")
        for eps, figs, steps, cpu in rows:
            cells = "".join(f"{v:12.6g} {abs(v - lim) / abs(lim):8.1e}"
                            for v, lim in zip(figs, limit, strict=True))
            print(f"  {eps:9.1e} {cells} {steps:9d} {cpu:7.1f}", flush=True)


if __name__ == "__main__":
    main()
