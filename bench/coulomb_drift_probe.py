"""Where an epsilon drift of the implicit Coulomb step lives: one check case (alpha 1, omega 5,
environment f), recording per step (in the engine's order) the extrapolated eq-41 increments per
joint (work, heat) and, per backward-Euler solve, the end slips of every friction component, its
weight (mu p), the solver's iterations, the torques and (set-valued step) the dimension of the
undetermined stuck forces. Saves an npz for comparison of two runs step by step.

Run: `python bench/coulomb_drift_probe.py GAIT EPSILON STEPS_PER_PERIOD OUT.npz [SELECTION]`,
EPSILON 0 for the set-valued step (implicit.SetValuedCoulomb, SELECTION regularised|min-norm).
docs/model.md ("The epsilon -> 0 limit") quotes its comparisons."""
import sys
import time

import numpy as np
from snake_model.engine import simulation as sim
from snake_model.engine.case import Case
from snake_model.physics import friction, implicit

friction.SLIP_SPEED_RANGE = (1e-14, 1.0)
gait, eps, steps, out = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
selection = sys.argv[5] if len(sys.argv) > 5 else "regularised"
limit = eps == 0.0
steppers = []
if limit:
    def make(dyn, robot, _eps):
        st = implicit.SetValuedCoulomb(dyn, robot, selection)
        steppers.append(st)
        return st
    sim.ImplicitCoulomb = make
    eps = 1e-7  # the case's (unused) slip speed
calls = []          # per extrapolated_integral call: per-step increments (n_sub, B, k)
solves = []         # per euler_step: slips (3n,), weights (3n,), iterations
pieces = []

orig_ei = sim.extrapolated_integral


def ei(values, h):
    calls.append(h * (values[:, 1] + values[:, 2] - values[:, 0]))
    return orig_ei(values, h)


sim.extrapolated_integral = ei
orig_piece = sim._implicit_piece


def piece(steppers, stages, y, t0, t1, n_sub, *a):
    pieces.append((t0, t1, n_sub))
    return orig_piece(steppers, stages, y, t0, t1, n_sub, *a)


sim._implicit_piece = piece
orig_euler = (implicit.SetValuedCoulomb if limit else implicit.ImplicitCoulomb).euler_step


def euler(self, q, q_dot, h, phi_mid, phi_end, phi_dot_end, cx, cy, ct, guess=None):
    count = (lambda: self.limit.iterations) if limit else (lambda: self.stats.iterations)
    it0 = count()
    qe, v, tau = orig_euler(self, q, q_dot, h, phi_mid, phi_end, phi_dot_end, cx, cy, ct, guess)
    G = implicit.slip_map(qe, self.robot)
    w = np.concatenate((cx, cy, ct / self.robot.l))
    solves.append((G @ v, w, getattr(self, 'undetermined', 0), count() - it0, tau))
    return qe, v, tau


(implicit.SetValuedCoulomb if limit else implicit.ImplicitCoulomb).euler_step = euler
t = time.process_time()
case = Case(gait, 1.0, 5.0, 0.1, 0.5, friction="coulomb", slip_speed=eps,
            integrator="implicit", steps_per_period=steps)
stepper_stats = []
r = sim.simulate(case)
print(gait, eps, steps, "speed", r.speed, "eff", r.efficiency, "E_yaw", r.E_yaw,
      "CPU", time.process_time() - t)
work = np.concatenate(calls[0::3])[:, 0]
heat = np.concatenate(calls[1::3])[:, 0]
tt = np.concatenate([t0 + (t1 - t0) / n * np.arange(n) for t0, t1, n in pieces])
slips = np.array([s[0] for s in solves])
weights = np.array([s[1] for s in solves])
undet = np.array([s[2] for s in solves])
iters = np.array([s[3] for s in solves])
taus = np.array([s[4] for s in solves])
np.savez(out, work=work, heat=heat, t=tt, slips=slips, weights=weights, iters=iters, taus=taus,
         undet=undet,
         E=[r.speed, r.efficiency, r.E_yaw])
print("sum work", work.sum(), "heat", heat.sum(), "max iters", iters.max(),
      "at cap", int((iters >= implicit.NEWTON_MAX).sum()))
if limit:
    print("limit stats", steppers[0].limit)
