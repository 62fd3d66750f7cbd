"""Implicit Coulomb stepping (snake_model.physics.implicit): the figures of the check cases
(each gait, alpha 1, omega 5, environment f, 2.1 periods) as the slip speed epsilon shrinks at
a fine step, and as the step h shrinks at a small epsilon, with the limits estimated by
first-order Richardson extrapolation of the two finest (epsilon: the change from the last but
one to the last, times r / (1 - r), r their ratio; h: halving, so twice the change); and the
CPU cost of a check case against explicit RK4 at epsilon 1e-4.

Run: `python bench/implicit_convergence.py [eps|h|cost|converged|sl-deep|all]` or
`... limit [STEPS_PER_PERIOD]` after `source scripts/env.sh` (minutes each; `all` is about half
an hour). docs/model.md quotes it. `limit` sets the regularised law at epsilon 1e-6 .. 1e-9
against the set-valued step (integrator 'set-valued', the epsilon -> 0 limit itself) at the
same step, and `converged` the converged setting against it; `sl-deep` follows sinus-lifting
below the engine's slip-speed range (to 1e-9, the range widened for this script only).
"""

import sys
import time

from snake_model.engine.case import Case
from snake_model.engine.simulation import simulate
from snake_model.physics import friction
from snake_model.physics.implicit import CONVERGED_SLIP_SPEED, CONVERGED_STEPS_PER_PERIOD

GAITS = ("lateral_undulation", "sidewinding", "sinus_lifting")
FIGURES = ("speed", "efficiency", "E_yaw", "E_pitch")
EPS_LIST = (1e-4, 1e-5, 1e-6, 1e-7)  # at STEPS_FINE steps per period
STEPS_FINE = 512
EPS_H = 1e-6  # the h study's epsilon
STEPS_LIST = (128, 256, 512, 1024, 2048, 4096)


def run(gait: str, eps: float, steps: int | None, integrator: str = "implicit"):
    kw = {} if steps is None else {"steps_per_period": steps}
    t0 = time.process_time()
    r = simulate(Case(gait, 1.0, 5.0, 0.1, 0.5, friction="coulomb", slip_speed=eps,
                      integrator=integrator, **kw))
    return [getattr(r, f) for f in FIGURES], r.steps, time.process_time() - t0


def table(title: str, label: str, rows: list, limit: list) -> None:
    print(title + ": limit " + ", ".join(f"{k} {v:.6g}" for k, v in zip(FIGURES, limit,
                                                                       strict=True)))
    print(f"  {label:>9s} " + "".join(f"{k:>12s} {'rel.err':>8s}" for k in FIGURES)
          + f" {'steps':>7s} {'CPU s':>6s}")
    for x, figs, steps, cpu in rows:
        cells = "".join(f"{v:12.6g} {abs(v - lim) / abs(lim) if lim else 0.0:8.1e}"
                        for v, lim in zip(figs, limit, strict=True))
        print(f"  {x:9.3g} {cells} {steps:7d} {cpu:6.1f}", flush=True)


def eps_study(gait: str) -> None:
    rows = [(eps, *run(gait, eps, STEPS_FINE)) for eps in EPS_LIST]
    (e1, f1, *_), (e2, f2, *_) = rows[-2], rows[-1]
    r = e2 / e1
    limit = [b + (b - a) * r / (1 - r) for a, b in zip(f1, f2, strict=True)]
    table(f"{gait}, epsilon at h = T/{STEPS_FINE}", "epsilon", rows, limit)


def h_study(gait: str) -> None:
    rows = [(n, *run(gait, EPS_H, n)) for n in STEPS_LIST]
    f1, f2 = rows[-2][1], rows[-1][1]
    limit = [2.0 * b - a for a, b in zip(f1, f2, strict=True)]
    table(f"{gait}, steps per period at epsilon {EPS_H:g}", "T/h", rows, limit)


def cost(gait: str) -> None:
    figs, steps, cpu = run(gait, 1e-4, None, "rk4")
    print(f"{gait}: RK4 at epsilon 1e-4: {steps} steps, {cpu:.1f} CPU s; figures "
          + ", ".join(f"{k} {v:.6g}" for k, v in zip(FIGURES, figs, strict=True)), flush=True)


def converged(gait: str) -> None:
    """The converged setting against the set-valued step (the epsilon -> 0 limit) at the same
    step: the distance is the regularisation's alone."""
    figs, steps, cpu = run(gait, CONVERGED_SLIP_SPEED, CONVERGED_STEPS_PER_PERIOD)
    lim, _, cpu_lim, stats = run_limit(gait, CONVERGED_STEPS_PER_PERIOD)
    print(f"{gait}: implicit at epsilon {CONVERGED_SLIP_SPEED:g}, T/{CONVERGED_STEPS_PER_PERIOD}: "
          f"{steps} steps, {cpu:.1f} CPU s; figures (relative distance from the set-valued "
          f"step's, {cpu_lim:.1f} CPU s, {stats}) "
          + ", ".join(f"{k} {v:.8g} ({abs(v - w) / abs(w) if w else 0.0:.1e})"
                      for k, v, w in zip(FIGURES, figs, lim, strict=True)), flush=True)


def sl_deep() -> None:
    friction.SLIP_SPEED_RANGE = (1e-9, 1.0)  # this script only: below the engine's range
    for steps in (256, 512):
        for eps in (1e-7, 1e-8, 1e-9):
            figs, n, cpu = run("sinus_lifting", eps, steps)
            print(f"sinus_lifting T/{steps} epsilon {eps:g}: " + ", ".join(
                f"{k} {v:.6g}" for k, v in zip(FIGURES, figs, strict=True))
                + f" ({n} steps, {cpu:.1f} CPU s)", flush=True)


LIMIT_EPS = (1e-6, 1e-7, 1e-8, 1e-9)  # the regularised law against the set-valued step


def run_limit(gait: str, steps: int, selection: str = "regularised"):
    """The check case on the set-valued law (epsilon = 0, implicit.SetValuedCoulomb) with the
    stuck forces' ``selection``; the figures, steps, CPU s and the limit step's counts."""
    from snake_model.engine import simulation
    from snake_model.physics.implicit import SetValuedCoulomb

    made: list = []

    def make(dyn, robot):
        made.append(SetValuedCoulomb(dyn, robot, selection))
        return made[-1]

    keep, simulation.SetValuedCoulomb = simulation.SetValuedCoulomb, make
    try:
        figs, steps_run, cpu = run(gait, 1e-7, steps, "set-valued")
    finally:
        simulation.SetValuedCoulomb = keep
    return figs, steps_run, cpu, made[0].limit


def limit_study(gait: str, steps: int = STEPS_FINE) -> None:
    """The regularised law's figures at LIMIT_EPS against the set-valued step's (the
    epsilon -> 0 limit computed directly), all at T/steps; and the limit's figures under the
    other selection of the undetermined stuck forces (min-norm)."""
    friction.SLIP_SPEED_RANGE = (1e-9, 1.0)  # this script only: below the engine's range
    limit, n, cpu, stats = run_limit(gait, steps)
    alt, *_ = run_limit(gait, steps, "min-norm")
    rows = [(eps, *run(gait, eps, steps)) for eps in LIMIT_EPS]
    table(f"{gait}, epsilon at h = T/{steps} against the set-valued step", "epsilon", rows,
          limit)
    print(f"  set-valued: {n} steps, {cpu:.1f} CPU s, {stats}; min-norm selection: "
          + ", ".join(f"{k} {v:.8g} ({abs(v - w) / abs(w) if w else 0.0:.1e})"
                      for k, v, w in zip(FIGURES, alt, limit, strict=True)), flush=True)


def limit_h_study(gait: str = "sinus_lifting") -> None:
    """The set-valued step in h, under both selections of the undetermined stuck forces, and
    how many solves met them: whether the energies' scatter in h follows the degenerate
    instants a step grid happens to hit."""
    for steps in STEPS_LIST:
        reg, n, cpu, stats = run_limit(gait, steps)
        alt, *_ = run_limit(gait, steps, "min-norm")
        print(f"{gait} set-valued T/{steps}: " + ", ".join(
            f"{k} {v:.8g}" for k, v in zip(FIGURES, reg, strict=True))
            + f"; min-norm E_yaw {alt[2]:.8g} ({(alt[2] - reg[2]) / reg[2]:+.1e}); {n} steps, "
            f"{cpu:.1f} CPU s, {stats.indeterminate} undetermined solves", flush=True)


def main() -> None:
    what = sys.argv[1] if len(sys.argv) > 1 else "all"
    if what in ("sl-deep", "all"):
        sl_deep()
    if what == "limit-h":
        limit_h_study()
    if what == "limit":  # python bench/implicit_convergence.py limit [STEPS_PER_PERIOD]
        for gait in GAITS:
            limit_study(gait, int(sys.argv[2]) if len(sys.argv) > 2 else STEPS_FINE)
    for gait in GAITS:
        if what in ("converged", "all"):
            converged(gait)
        if what in ("eps", "all"):
            eps_study(gait)
        if what in ("h", "all"):
            h_study(gait)
        if what in ("cost", "all"):
            cost(gait)


if __name__ == "__main__":
    main()
