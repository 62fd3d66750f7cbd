"""Multi-objective search of one gait's speed-efficiency front in one environment, within a
budget of simulations, on the sweep's executor, table format and resume.

The search asks a sampler for a batch of parameter sets, runs them as sweep cases
(`sweep.run_sweep`: local processes or Dask, one fsync'd CSV row each), reads the objectives
back from the table and tells the sampler (`samplers`). Objectives: log10 speed and log10
efficiency, both maximised; a case that is infeasible or failed is a constraint violation.
The samplers are deterministic given the seed and the told values, and the told values are
always the ones read from the table, so a search killed at any point replays its batches on
restart, skips the rows already there and continues exactly where a run without the kill
would be.

Search spaces: ``paper`` mode (one of the three gaits with the paper's grounding criteria)
searches (omega, alpha); ``pattern`` mode searches (omega, alpha) jointly with a lifting
pattern of `lifting_patterns` (k_phi, direction test, phase offset, windows per wave).
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import math
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from snake_model.fields import RANGES
from snake_model.gait.grounding import K_PHI

from snake_study.hypervolume import plausible
from snake_study.samplers import SAMPLERS
from snake_study.sweep import (
    DEFAULTS,
    MAX_SEED,
    PROGRESS_INTERVAL_S,
    CsvTable,
    case_id,
    dask_executor,
    kill_workers,
    local_pool,
    read_table,
    run_sweep,
)
from snake_study.sweep_table import table_lock

METHODS = ("optuna", "hybrid", "pymoo", "random")
NEEDS = {"optuna": "optuna", "hybrid": "optuna", "pymoo": "pymoo"}  # method -> module
SEARCHES = ("lateral_undulation", "sidewinding", "sinus_lifting", "pattern")
OMEGA_RANGE = (0.01, 50.0)  # rad/s, the paper's sampling range
ALPHA_RANGE = (0.01, 1.4)  # rad
K_PHI_RANGE = (0.5, 1.0)
K_PHI_OVERSHOOT = 0.1  # k_phi is searched this far above its range and clipped to it, so
# that the top of the range (k_phi = 1, the paper's sidewinding threshold) has a finite share
WINDOWS_MAX = 2
BATCH = 10
MAX_BUDGET = 100_000  # simulations of one search at most (about a day on this machine)
MAX_BATCH = 1000


@dataclass(frozen=True)
class Variable:
    """One search variable: ``kind`` float, log (searched in log10), int, or bool."""

    name: str
    lo: float
    hi: float
    kind: str = "float"

    def decode(self, u: float) -> float | int | bool:
        """The value at unit coordinate u in [0, 1]."""
        u = min(max(float(u), 0.0), 1.0)
        if self.kind == "log":
            return float(10 ** (math.log10(self.lo) + u * (math.log10(self.hi) -
                                                           math.log10(self.lo))))
        if self.kind == "int":
            return int(min(self.hi, self.lo + math.floor(u * (self.hi - self.lo + 1))))
        if self.kind == "bool":
            return u >= 0.5
        return float(self.lo + u * (self.hi - self.lo))

    def encode(self, x: float | int | bool) -> float:
        """The unit coordinate of value x (inverse of `decode`; an int or bool: its cell's
        middle)."""
        if self.kind == "bool":
            return 0.75 if x else 0.25
        if self.kind == "int":
            return (int(x) - self.lo + 0.5) / (self.hi - self.lo + 1)
        if self.kind == "log":
            return (math.log10(x) - math.log10(self.lo)) / (math.log10(self.hi) -
                                                           math.log10(self.lo))
        return (float(x) - self.lo) / (self.hi - self.lo)


@dataclass(frozen=True)
class Search:
    """What one optimisation run searches, where, and how."""

    search: str  # a gait (paper criteria) or "pattern"
    env: str
    c_xo: float
    c_yo: float
    method: str = "optuna"
    budget: int = 150
    seed: int = 0
    batch: int = BATCH
    omega_range: tuple[float, float] = OMEGA_RANGE
    alpha_range: tuple[float, float] = ALPHA_RANGE
    k_phi_range: tuple[float, float] = K_PHI_RANGE
    windows_max: int = WINDOWS_MAX
    fixed: Mapping[str, Any] = field(default_factory=dict)  # T, links, periods, end_links

    def __post_init__(self) -> None:
        if self.search not in SEARCHES:
            raise ValueError(f"search must be one of {', '.join(SEARCHES)}; got {self.search!r}")
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(METHODS)}; got {self.method!r}")
        for name, value, hi in (("budget", self.budget, MAX_BUDGET),
                                 ("batch", self.batch, MAX_BATCH), ("seed", self.seed, MAX_SEED)):
            lo = 0 if name == "seed" else 1
            if not (isinstance(value, int) and lo <= value <= hi):
                raise ValueError(f"{name} must be an integer in [{lo}, {hi}]; got {value!r}")
        for name, (lo, hi), (rlo, rhi) in (("omega", self.omega_range, RANGES["omega"]),
                                           ("k_phi", self.k_phi_range, RANGES["k_phi"])):
            if not (math.isfinite(lo) and math.isfinite(hi) and rlo <= lo < hi <= rhi):
                raise ValueError(f"{name}_range must satisfy {rlo:g} <= LO < HI <= {rhi:g} "
                                 f"(the engine's range, fields.RANGES); got {lo:g} {hi:g}")

    def settings(self) -> dict[str, Any]:
        """Every setting that shapes a row of the table (the budget only says how many)."""
        return {"search": self.search, "env": self.env, "c_xo": self.c_xo, "c_yo": self.c_yo,
                "method": self.method, "seed": self.seed, "batch": self.batch,
                "omega_range": list(self.omega_range), "alpha_range": list(self.alpha_range),
                "k_phi_range": list(self.k_phi_range), "windows_max": self.windows_max,
                "fixed": dict(sorted(self.fixed.items()))}

    @property
    def variables(self) -> tuple[Variable, ...]:
        base = (Variable("omega", *self.omega_range, kind="log"),
                Variable("alpha", *self.alpha_range))
        if self.search != "pattern":
            return base
        lo, hi = self.k_phi_range
        return base + (Variable("k_phi", lo, hi + K_PHI_OVERSHOOT * (hi - lo)),
                       Variable("phase", 0.0, 2 * math.pi),
                       Variable("direction", 0, 1, kind="bool"),
                       Variable("windows", 1, self.windows_max, kind="int"))

    def case(self, params: Mapping[str, Any], trial: int) -> dict[str, Any]:
        """The sweep case (with case_id) of one proposal."""
        from snake_model.gait.lifting_patterns import LiftingPattern
        from snake_model.gait.rules import grounding_rule
        if self.search == "pattern":
            k_phi = min(float(params["k_phi"]), self.k_phi_range[1])
            pattern = LiftingPattern(k_phi, bool(params["direction"]),
                                     float(params["phase"]) % (2 * math.pi),
                                     int(params["windows"]))
            gait = pattern.gait
        else:
            gait = self.search
            rule = grounding_rule(gait)
            pattern = rule if isinstance(rule, LiftingPattern) else None
        case = {"gait": gait, "env": self.env, "c_xo": self.c_xo, "c_yo": self.c_yo,
                "omega": float(params["omega"]), "alpha": float(params["alpha"]),
                **DEFAULTS, **self.fixed,
                "k_phi": pattern.k_phi if pattern else K_PHI[gait],
                "phase": pattern.phase if pattern else 0.0,
                "windows": pattern.windows if pattern else 1,
                "pattern": "paper" if pattern is None or pattern.is_paper else "family",
                "search": self.search, "method": self.method, "seed": self.seed,
                "trial": trial}
        case["case_id"] = case_id(case)
        return case


def objectives(row: Mapping[str, str]) -> tuple[float, float] | None:
    """(log10 speed, log10 efficiency) of a table row; None when it is not a feasible run."""
    try:
        s, e = float(row["speed"]), float(row["efficiency"])
    except (KeyError, TypeError, ValueError):
        return None
    if row.get("status") != "ok" or not plausible(s, e):  # 1e308 is no result
        return None
    return math.log10(s), math.log10(e)


# --------------------------------------------------------------------------- evaluation


def evaluate(gait: str, alpha: float, omega: float, c_xo: float, c_yo: float, T: float = 2.0,
             links: int = 16, periods: float = 2.1, end_links: str = "serpenoid",
             k_phi: float | None = None, phase: float = 0.0, windows: int = 1,
             energy_reading: str = DEFAULTS["energy_reading"], friction: str = "viscous",
             slip_speed: float | None = None, integrator: str | None = None,
             steps_per_period: int | None = None, **_: Any) -> dict[str, Any]:
    """Simulate one case (on its friction law, viscous by default, and its integrator and
    steps per period, the law's by default: snake_model.fields.run_integrator); a lifting
    pattern that
    cannot stand somewhere in the period is a row with status infeasible (and the phase and
    reason), without a simulation."""
    from snake_model.engine.case import Case, PatternCase
    from snake_model.engine.simulation import simulate
    from snake_model.gait.lifting_patterns import feasibility
    from snake_model.spec import GAIT_TABLE
    kw = {"gait": gait, "alpha": alpha, "omega": omega, "c_xo": c_xo, "c_yo": c_yo, "T": T,
          "links": links, "periods": periods, "end_links": end_links,
          "energy_reading": energy_reading, "friction": friction,
          **({} if slip_speed is None else {"slip_speed": float(slip_speed)}),
          "integrator": integrator,
          "steps_per_period": None if steps_per_period is None else int(steps_per_period)}
    if not GAIT_TABLE[gait].lifts:
        return simulate(Case(**kw)).summary()
    case = PatternCase(**kw, k_phi=k_phi, phase=float(phase), windows=int(windows))
    screen = feasibility(case.pattern, alpha, T, links, end_links)
    if not screen.feasible:
        return {"status": "infeasible", "infeasible_psi": screen.psi,
                "error": f"pre-screen: {screen.reason} at psi = {screen.psi:.6g} rad"}
    return simulate(case).summary()


# --------------------------------------------------------------------------- runner


def _coerce(v: str) -> Any:
    try:
        return float(v)
    except ValueError:
        return v


def settings_path(path: str | os.PathLike[str]) -> Path:
    """The search settings beside a table: TABLE.csv -> TABLE.csv.search.json."""
    return Path(path).with_name(Path(path).name + ".search.json")


def check_table(search: Search, path: str | os.PathLike[str]) -> None:
    """Refuse a table of another search: every setting that shapes a row must be the one the
    table was started with (its .search.json; older tables: the rows' own columns)."""
    if not Path(path).exists() or not CsvTable(path).done:
        return
    want = json.loads(json.dumps(search.settings()))
    side = settings_path(path)
    if side.exists():
        try:
            got = json.loads(side.read_text())
        except (OSError, ValueError) as exc:
            raise ValueError(f"{side}: not readable search settings ({exc})") from None
    else:
        first = read_table(path)[0]
        got = {**want, **{k: _coerce(first.get(k, "")) for k in ("search", "env", "method")},
               "seed": _coerce(first.get("seed", "")),
               "fixed": {k: _coerce(first.get(k, "")) if isinstance(v, int | float)
                         else first.get(k, "") for k, v in want["fixed"].items()}}
        want = {**want, "seed": float(search.seed),
                "fixed": {k: float(v) if isinstance(v, int | float) else v
                          for k, v in want["fixed"].items()}}
    diff = sorted(k for k in set(want) | set(got) if want.get(k) != got.get(k))
    if diff:
        what = ", ".join(f"{k} {got.get(k)!r} (now {want.get(k)!r})" for k in diff)
        raise ValueError(f"{path} holds another search: {what}; use a new --out")


def run_optimize(
    search: Search,
    table_path: str | os.PathLike[str],
    workers: int | None = None,
    scheduler: str | None = None,
    executor: cf.Executor | None = None,
    run: Callable[..., Mapping[str, Any]] | None = None,
    progress: bool = True,
) -> dict[str, int]:
    """Run ``search`` into ``table_path`` (resumed); returns counts: total (the budget),
    skipped (already in the table), done (this call), errors, infeasible."""
    with table_lock(table_path):  # one lock for the whole search, every batch
        check_table(search, table_path)
        sampler = SAMPLERS[search.method](search)
        closer: Callable[[], None] | None = None
        if executor is None:
            if scheduler is not None:
                executor, closer = dask_executor(scheduler)
            else:
                executor = local_pool(workers)
                closer = executor.shutdown
        side = settings_path(table_path)
        if not side.exists() or not (Path(table_path).exists() and CsvTable(table_path).done):
            side.write_text(json.dumps(search.settings()) + "\n")  # what the rows come from
        try:
            return _search(search, sampler, table_path, executor, run, progress)
        except BaseException:
            if closer is not None:
                kill_workers(executor)  # our own pool: its workers go now
                closer = None
            raise
        finally:
            if closer is not None:
                closer()


def _search(search: Search, sampler: Any, table_path: str | os.PathLike[str],
            executor: cf.Executor, run: Callable[..., Mapping[str, Any]] | None,
            progress: bool) -> dict[str, int]:
    stats = {"total": search.budget, "skipped": 0, "done": 0, "errors": 0, "infeasible": 0}
    done = len(CsvTable(table_path).done) if Path(table_path).exists() else 0
    from tqdm import tqdm  # the sweep's progress bar: a bar on a terminal, else plain lines

    bar = tqdm(total=search.budget, initial=min(done, search.budget), unit="sim",
               desc="optimize", disable=not progress,
               mininterval=0.1 if sys.stderr.isatty() else PROGRESS_INTERVAL_S)
    trial = 0
    try:
        while trial < search.budget:
            params = sampler.ask(min(search.batch, search.budget - trial))
            cases = [search.case(p, trial + i) for i, p in enumerate(params)]
            st = run_sweep(cases, table_path, executor=executor, run=run or evaluate,
                           progress=False, chunk_size=1, locked=True)
            rows = {r["case_id"]: r for r in read_table(table_path)}
            got = [rows[c["case_id"]] for c in cases]
            stats["skipped"] += st["skipped"]
            stats["done"] += st["done"]
            stats["errors"] += sum(r.get("status") == "error" for r in got)
            stats["infeasible"] += sum(r.get("status") == "infeasible" for r in got)
            sampler.tell(params, [objectives(r) for r in got])
            bar.update(st["done"])
            trial += len(cases)
    finally:
        bar.close()
    return stats


def search_rows(rows: Sequence[Mapping[str, str]]) -> list[dict[str, Any]]:
    """Table rows with numeric cells as numbers (for reports)."""
    return [{k: _coerce(v) for k, v in r.items()} for r in rows]
