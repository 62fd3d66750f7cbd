"""``optimize``: search one gait's speed-efficiency front (or a lifting pattern's) in one
environment within a budget of simulations, into a resumable CSV table."""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import importlib.util
import os
import signal
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from snake_model.fields import RANGES
from snake_model.spec import END_LINKS, ENV_NAMES, alpha_max

from snake_study.cli.common import (
    Parser,
    add_study_options,
    check_scheduler,
    friction_options,
    run_hook,
    writable_file,
    writable_folder,
)
from snake_study.optimize import (
    ALPHA_RANGE,
    BATCH,
    K_PHI_RANGE,
    MAX_BATCH,
    MAX_BUDGET,
    MAX_SEED,
    METHODS,
    NEEDS,
    OMEGA_RANGE,
    SEARCHES,
    WINDOWS_MAX,
    Search,
    check_table,
    run_optimize,
)
from snake_study.sweep import DEFAULTS, dask_executor, kill_workers, local_pool
from snake_study.sweep_table import TableError, TableLockedError

MAX_WINDOWS = 4


def build_parser() -> argparse.ArgumentParser:
    p = Parser(prog="optimize", description=__doc__)
    p.add_argument("--out", required=True, metavar="TABLE.csv|DIR",
                   help="CSV table (resumed); a folder of GAIT-ENV-METHOD-SEED.csv tables when "
                        "several gaits or environments are given")
    p.add_argument("--gait", required=True, metavar="GAIT",
                   help=f"{'|'.join(SEARCHES)} (pattern: search the lifting-pattern family); "
                        "several, comma-separated, run one after the other")
    p.add_argument("--env", required=True, metavar="ENV",
                   help="environment a..h; several, comma-separated")
    p.add_argument("--method", default="optuna", help=f"{'|'.join(METHODS)} (optuna)")
    p.add_argument("--budget", type=int, default=150, help="simulations (150)")
    p.add_argument("--seed", type=int, default=0, help="sampler seed (0)")
    p.add_argument("--batch", type=int, default=BATCH, help=f"cases per ask ({BATCH})")
    p.add_argument("--omega-range", nargs=2, type=float, default=OMEGA_RANGE,
                   metavar=("LO", "HI"), help="omega range in rad/s (0.01 50)")
    p.add_argument("--alpha-range", nargs=2, type=float, default=ALPHA_RANGE,
                   metavar=("LO", "HI"), help="alpha range in rad (0.01 1.4)")
    p.add_argument("--k-phi-range", nargs=2, type=float, default=K_PHI_RANGE,
                   metavar=("LO", "HI"), help="k_phi range of the patterns (0.5 1)")
    p.add_argument("--windows-max", type=int, default=WINDOWS_MAX,
                   help=f"most lifting windows per wave searched ({WINDOWS_MAX})")
    add_study_options(p, DEFAULTS, "evaluate function to call instead of the physics (testing)")
    return p


def _names(text: str) -> list[str]:
    """Comma-separated names, de-duplicated in order."""
    return list(dict.fromkeys(v.strip() for v in text.split(",") if v.strip()))


def _validate(p: argparse.ArgumentParser, a: argparse.Namespace) -> None:
    T = DEFAULTS["T"]
    gaits, envs = _names(a.gait), _names(a.env)
    bad_g = [g for g in gaits if g not in SEARCHES] or ([] if gaits else [a.gait])
    bad_e = [e for e in envs if e not in ENV_NAMES] or ([] if envs else [a.env])
    checks = [
        (not bad_g, f"--gait must be chosen from {', '.join(SEARCHES)}; got {', '.join(bad_g)}"),
        (not bad_e, f"--env must be chosen from {', '.join(ENV_NAMES)}; got {', '.join(bad_e)}"),
        (a.method in METHODS, f"--method must be one of {', '.join(METHODS)}; got {a.method!r}"),
        (a.method not in NEEDS or importlib.util.find_spec(NEEDS[a.method]) is not None,
         f"--method {a.method} needs the Python package {NEEDS.get(a.method)!r}, which is not "
         f"installed (pip install {NEEDS.get(a.method)}); or use --method random"),
        (1 <= a.budget <= MAX_BUDGET,
         f"--budget must be an integer in [1, {MAX_BUDGET}]; got {a.budget}"),
        (0 <= a.seed <= MAX_SEED, f"--seed must be an integer in [0, {MAX_SEED}]; got {a.seed}"),
        (1 <= a.batch <= MAX_BATCH, f"--batch must be an integer in [1, {MAX_BATCH}]; "
         f"got {a.batch}"),
        (4 <= a.links <= 64, f"--links must be an integer in [4, 64]; got {a.links}"),
        (RANGES["periods"][0] <= a.periods <= RANGES["periods"][1],
         f"--periods must be > 0 and in [{RANGES['periods'][0]:g}, {RANGES['periods'][1]:g}]; "
         f"got {a.periods}"),
        (a.end_links in END_LINKS,
         f"--end-links must be one of {', '.join(END_LINKS)}; got {a.end_links!r}"),
        (RANGES["omega"][0] <= a.omega_range[0] < a.omega_range[1] <= RANGES["omega"][1],
         f"--omega-range must satisfy {RANGES['omega'][0]:g} <= LO < HI <= "
         f"{RANGES['omega'][1]:g} (rad/s); got {a.omega_range[0]:g} {a.omega_range[1]:g}"),
        (0 < a.alpha_range[0] < a.alpha_range[1] < alpha_max(a.links, T),
         f"--alpha-range must satisfy 0 < LO < HI < links/(4T) = {alpha_max(a.links, T):g} (rad); "
         f"got {a.alpha_range[0]:g} {a.alpha_range[1]:g}"),
        (RANGES["k_phi"][0] <= a.k_phi_range[0] < a.k_phi_range[1] <= RANGES["k_phi"][1],
         f"--k-phi-range must satisfy {RANGES['k_phi'][0]:g} <= LO < HI <= "
         f"{RANGES['k_phi'][1]:g}; got {a.k_phi_range[0]:g} {a.k_phi_range[1]:g}"),
        (1 <= a.windows_max <= MAX_WINDOWS,
         f"--windows-max must be an integer in [1, {MAX_WINDOWS}]; got {a.windows_max}"),
        (a.workers is None or 1 <= a.workers <= 1024,
         f"--workers must be an integer in [1, 1024]; got {a.workers}"),
    ]
    for ok, message in checks:
        if not ok:
            p.error(message)
    check_scheduler(p, a.scheduler)


def _executor(a: argparse.Namespace) -> tuple[cf.Executor, Callable[[], None]]:
    """One executor for every search of the call: a Dask client or local processes."""
    if a.scheduler is not None:
        return dask_executor(a.scheduler)
    ex = local_pool(a.workers)  # its workers die with this process (sweep.worker_init)
    return ex, ex.shutdown


def main(argv: Sequence[str] | None = None) -> int:
    """Parse, check, search; returns the exit status (2 on bad values, before any work)."""
    p = build_parser()
    a = p.parse_args(argv)
    _validate(p, a)
    from snake_model.physics.environments import environment
    run = run_hook(p, a.run)
    searches = [(g, e) for g in _names(a.gait) for e in _names(a.env)]
    out = Path(a.out)
    if len(searches) > 1 and out.suffix == ".csv":
        p.error(f"--out must be a folder when several gaits or environments are given; "
                f"got {a.out!r}")
    fixed = {"links": a.links, "periods": a.periods, "end_links": a.end_links,
             "energy_reading": a.energy_reading, **friction_options(p, a)}
    if len(searches) > 1:
        writable_folder(p, "--out", a.out)
    else:
        writable_file(p, "--out", a.out, make_folders=True)
    plans = []
    for gait, env in searches:
        path = out / f"{gait}-{env}-{a.method}-{a.seed}.csv" if len(searches) > 1 else out
        c_xo, c_yo = environment(env)
        try:
            search = Search(gait, env, c_xo, c_yo, method=a.method, budget=a.budget,
                            seed=a.seed, batch=a.batch, omega_range=tuple(a.omega_range),
                            alpha_range=tuple(a.alpha_range),
                            k_phi_range=tuple(a.k_phi_range), windows_max=a.windows_max,
                            fixed=fixed)
            check_table(search, path)
        except (ValueError, TableError) as exc:
            p.error(str(exc))
        plans.append((search, path))
    executor = None
    try:
        executor, closer = _executor(a)
        try:
            for search, path in plans:
                stats = run_optimize(search, path, executor=executor, run=run,
                                     progress=not a.no_progress)
                print(f"optimize: {path}: {stats['total']} cases, {stats['skipped']} already "
                      f"done, {stats['done']} run now ({stats['infeasible']} infeasible, "
                      f"{stats['errors']} errors)")
        except BaseException:
            kill_workers(executor)  # a local pool's workers go now; a Dask client closes
            closer = getattr(executor, "shutdown", None) if not isinstance(
                executor, cf.ProcessPoolExecutor) else None
            raise
        finally:
            if closer is not None:
                closer()
    except KeyboardInterrupt:
        print(f"optimize: interrupted; the finished rows are in {a.out} (rerun to resume)",
              file=sys.stderr, flush=True)
        sys.stdout.flush()
        os._exit(128 + signal.SIGINT)  # every row is fsync'd; no join of killed workers
    except TableError as exc:
        p.error(f"--out: {exc}")
    except (TableLockedError, RuntimeError, OSError, ValueError) as exc:
        print(f"optimize: error: {one_line(exc)}", file=sys.stderr)
        return 1
    return 0


def one_line(exc: BaseException) -> str:
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]


if __name__ == "__main__":
    sys.exit(main())
