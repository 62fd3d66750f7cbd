"""The samplers of `optimize`: ask a batch of parameter sets, tell their objectives.

Each is deterministic given the search's seed and the values told, so a search replayed from
its table asks the same batches again. A told value is (log10 speed, log10 efficiency), both
maximised, or None for a case that is infeasible or failed (a constraint violation).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from snake_study.pareto import pareto_front
from snake_study.sweep import sample_cases

if TYPE_CHECKING:
    from snake_study.optimize import Search, Variable
INFEASIBLE = -10.0  # objective value told for a violating case (log10 units: far below all)
HYBRID_GAMMA = 0.3  # share of the trials MOTPE models as good in the hybrid (optuna: 0.1)
REFINE = 40  # the hybrid's last trials, spent on the front's ends and gaps
STEP = 0.02  # the first compass step at the front's ends, on the unit cube


class RandomSampler:
    """The paper's sampling: (omega, alpha) uniform (omega linear, as `sweep.sample_cases`),
    pattern variables uniform; PCG64(seed)."""

    def __init__(self, search: Search) -> None:
        self.vars = search.variables
        self.pairs = sample_cases(search.budget, search.seed, search.omega_range,
                                  search.alpha_range)
        self.rng = np.random.Generator(np.random.PCG64([search.seed, 1]))
        self.next = 0

    def ask(self, k: int) -> list[dict[str, Any]]:
        out = []
        for omega, alpha in self.pairs[self.next:self.next + k]:
            u = self.rng.random(len(self.vars))
            p = {v.name: v.decode(x) for v, x in zip(self.vars, u, strict=True)}
            p.update(omega=omega, alpha=alpha)
            out.append(p)
        self.next += k
        return out

    def tell(self, params: list[dict[str, Any]], values: list[tuple[float, float] | None]) -> None:
        pass


class PymooSampler:
    """NSGA-II (pymoo 0.6) through its ask-and-tell interface, on the unit cube; a violating
    case has the constraint G = 1."""

    def __init__(self, search: Search) -> None:
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.core.problem import Problem

        self.vars = search.variables
        problem = Problem(n_var=len(self.vars), n_obj=2, n_ieq_constr=1, xl=0.0, xu=1.0)
        self.algorithm = NSGA2(pop_size=2 * search.batch, n_offsprings=search.batch,
                               eliminate_duplicates=True)
        self.algorithm.setup(problem, seed=search.seed, verbose=False)
        self.queue: list[Any] = []  # individuals asked but not yet handed out
        self.pop: Any = None
        self.values: list[tuple[float, float] | None] = []

    def ask(self, k: int) -> list[dict[str, Any]]:
        if not self.queue:
            self.pop = self.algorithm.ask()
            self.queue, self.values = list(self.pop), []
        batch, self.queue = self.queue[:k], self.queue[k:]
        return [{v.name: v.decode(x) for v, x in zip(self.vars, ind.X, strict=True)}
                for ind in batch]

    def tell(self, params: list[dict[str, Any]], values: list[tuple[float, float] | None]) -> None:
        self.values += values
        if self.queue:
            return  # the population is told once complete
        from pymoo.core.evaluator import Evaluator
        from pymoo.problems.static import StaticProblem

        F = np.array([[-v[0], -v[1]] if v else [-INFEASIBLE, -INFEASIBLE]
                      for v in self.values])
        G = np.array([[-1.0] if v else [1.0] for v in self.values])
        Evaluator().eval(StaticProblem(self.algorithm.problem, F=F, G=G), self.pop)
        self.algorithm.tell(infills=self.pop)


class OptunaSampler:
    """Optuna's multi-objective TPE (MOTPE) with the constraint of a violating case, asked a
    batch of trials at a time (optuna's defaults, or ``gamma``: the share of the trials
    modelled as good)."""

    def __init__(self, search: Search, gamma: float | None = None) -> None:
        import warnings

        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        self.optuna = optuna
        self.vars = search.variables
        kw: dict[str, Any] = {}
        if gamma is not None:
            g = float(gamma)
            kw["gamma"] = lambda n: math.ceil(g * n)
        with warnings.catch_warnings():  # optuna 4.9 deprecated `gamma` (kept up to 6.0)
            warnings.filterwarnings("ignore", "`gamma` has been deprecated", FutureWarning)
            sampler = optuna.samplers.TPESampler(
                seed=search.seed, multivariate=True,
                n_startup_trials=min(20, max(2 * search.batch, 10)), **kw)
        self.study = optuna.create_study(directions=["maximize", "maximize"], sampler=sampler)
        self.trials: list[Any] = []

    def _suggest(self, trial: Any, v: Variable) -> Any:
        if v.kind == "bool":
            return trial.suggest_categorical(v.name, [False, True])
        if v.kind == "int":
            return trial.suggest_int(v.name, int(v.lo), int(v.hi))
        hi = math.nextafter(v.hi, -math.inf) if v.name == "phase" else v.hi
        return trial.suggest_float(v.name, v.lo, hi, log=v.kind == "log")

    def ask(self, k: int) -> list[dict[str, Any]]:
        self.trials = [self.study.ask() for _ in range(k)]
        return [{v.name: self._suggest(t, v) for v in self.vars} for t in self.trials]

    def tell(self, params: list[dict[str, Any]], values: list[tuple[float, float] | None]) -> None:
        for trial, v in zip(self.trials, values, strict=True):
            trial.set_constraint("infeasible", 0.0 if v else 1.0)
            self.study.tell(trial, list(v) if v else [INFEASIBLE, INFEASIBLE])


class HybridSampler:
    """MOTPE (`OptunaSampler`, gamma HYBRID_GAMMA) for the first budget - REFINE trials, then
    a refinement of the front found so far, batch by batch:

    - its two ends (the most efficient and the fastest point) by compass search: each end
      +- a step along one continuous variable on the unit cube, the variable cycling batch
      by batch and the step STEP halved after each cycle;
    - its gaps by bisection: the midpoint, on the unit cube, of two neighbours on the front,
      the gap with the largest staircase area (dx * dy in the objectives) first, each pair
      once.

    A point already tried is not proposed again; where the batch is not full MOTPE proposes.
    Every trial is a trial of the optuna study (refinements by `Study.enqueue_trial`)."""

    def __init__(self, search: Search, refine: int = REFINE) -> None:
        self.tpe = OptunaSampler(search, gamma=HYBRID_GAMMA)
        self.vars = search.variables
        self.axes = [i for i, v in enumerate(self.vars) if v.kind in ("float", "log")]
        self.start = max(0, search.budget - refine)  # trials before the refinement
        self.asked = 0
        self.batches = 0  # refinement batches so far
        self.seen: list[tuple[np.ndarray, tuple[float, float]]] = []  # (unit point, objectives)
        self.tried: set[tuple[float, ...]] = set()

    def _new(self, u: np.ndarray, out: list[np.ndarray]) -> None:
        key = tuple(np.round(u, 12))
        if key not in self.tried:
            self.tried.add(key)
            out.append(u)

    def _refine(self, k: int) -> list[dict[str, Any]]:
        if k <= 0 or len(self.seen) < 2:
            return []
        f = np.array([y for _, y in self.seen])
        idx = pareto_front(f[:, 0], f[:, 1])  # log speed ascending, log efficiency descending
        out: list[np.ndarray] = []
        t, self.batches = self.batches, self.batches + 1
        axis = self.axes[t % len(self.axes)]
        step = STEP / 2 ** (t // len(self.axes))
        for end in (self.seen[idx[0]][0], self.seen[idx[-1]][0]):
            for sign in (1.0, -1.0):
                u = end.copy()
                u[axis] = min(1.0, max(0.0, u[axis] + sign * step))
                if u[axis] != end[axis]:
                    self._new(u, out)
        gaps = sorted(((f[b, 0] - f[a, 0]) * (f[a, 1] - f[b, 1]), j)
                      for j, (a, b) in enumerate(zip(idx[:-1], idx[1:], strict=True)))
        for _, j in reversed(gaps):  # largest area first; a tie: the faster pair first
            if len(out) >= k:
                break
            self._new((self.seen[idx[j]][0] + self.seen[idx[j + 1]][0]) / 2, out)
        return [{v.name: v.decode(x) for v, x in zip(self.vars, u, strict=True)}
                for u in out[:k]]

    def ask(self, k: int) -> list[dict[str, Any]]:
        for p in self._refine(min(k, max(0, self.asked + k - self.start))):
            self.tpe.study.enqueue_trial(p)
        self.asked += k
        return self.tpe.ask(k)

    def tell(self, params: list[dict[str, Any]], values: list[tuple[float, float] | None]) -> None:
        self.tpe.tell(params, values)
        for p, y in zip(params, values, strict=True):
            if y is not None:
                self.seen.append((np.array([v.encode(p[v.name]) for v in self.vars]), y))


SAMPLERS: dict[str, Callable[[Search], Any]] = {
    "random": RandomSampler, "pymoo": PymooSampler, "optuna": OptunaSampler,
    "hybrid": HybridSampler}
