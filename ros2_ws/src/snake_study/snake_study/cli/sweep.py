"""``sweep``: run the sec V.D parameter sweep into a resumable CSV table."""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from snake_model.fields import RANGES
from snake_model.spec import END_LINKS, ENV_NAMES, GAITS, LINKS_RANGE, alpha_max

from snake_study.cli.common import (
    Parser,
    add_study_options,
    check_scheduler,
    friction_options,
    run_hook,
    writable_file,
)
from snake_study.sweep import (
    DEFAULT_FRICTION,
    DEFAULTS,
    ENGINES,
    MAX_SEED,
    CsvTable,
    TableError,
    TableLockedError,
    plan,
    read_table,
    run_sweep,
    sample_cases,
)


def _names(values: list[str] | None, default: Sequence[str]) -> list[str]:
    """Space- and/or comma-separated names, de-duplicated in order; default if none given."""
    out = [v.strip() for item in values or [] for v in item.split(",") if v.strip()]
    return list(dict.fromkeys(out)) or list(default)


def build_parser() -> argparse.ArgumentParser:
    wlo, whi = RANGES["omega"]
    p = Parser(prog="sweep", description=__doc__)
    p.add_argument("--out", required=True, metavar="TABLE.csv", help="CSV table (resumed)")
    p.add_argument("--samples", type=int, default=1500, help="(omega, alpha) samples (1500)")
    p.add_argument("--seed", type=int, default=0, help="PCG64 seed (0)")
    p.add_argument("--gaits", nargs="+", metavar="GAIT", help=f"subset of {', '.join(GAITS)}")
    p.add_argument("--envs", nargs="+", metavar="ENV", help="environments, e.g. a,b,c (all)")
    p.add_argument("--omega-range", nargs=2, type=float, default=(0.01, 50.0),
                   metavar=("LO", "HI"),
                   help=f"omega range in rad/s, within [{wlo:g}, {whi:g}] (0.01 50)")
    p.add_argument("--alpha-range", nargs=2, type=float, default=(0.01, 1.4),
                   metavar=("LO", "HI"), help="alpha range in rad (0.01 1.4)")
    p.add_argument("--omega-log", action="store_true", help="sample omega log-uniformly")
    p.add_argument("--grid", action="store_true", help="regular grid of ~SAMPLES points")
    p.add_argument("--chunk-size", type=int, help="cases per task (auto)")
    p.add_argument("--engine", choices=ENGINES, default="planar",
                   help="planar (default) or mujoco (the 3D model; an engine column tells them "
                   "apart in one table)")
    add_study_options(p, DEFAULTS, "simulate function to call instead of the physics (testing)")
    return p


MAX_SAMPLES = 1_000_000


def _validate(p: argparse.ArgumentParser, a: argparse.Namespace) -> None:
    T = DEFAULTS["T"]
    if not 1 <= a.samples <= MAX_SAMPLES:
        p.error(f"--samples must be an integer in [1, {MAX_SAMPLES}]; got {a.samples}")
    if not 0 <= a.seed <= MAX_SEED:
        p.error(f"--seed must be an integer in [0, {MAX_SEED}]; got {a.seed}")
    if not LINKS_RANGE[0] <= a.links <= LINKS_RANGE[1]:
        p.error(f"--links must be an integer in [{LINKS_RANGE[0]}, {LINKS_RANGE[1]}]; "
                f"got {a.links}")
    plo, phi = RANGES["periods"]
    if not plo <= a.periods <= phi:
        p.error(f"--periods must be > 0 and in [{plo:g}, {phi:g}]; got {a.periods}")
    if a.end_links not in END_LINKS:
        p.error(f"--end-links must be one of {', '.join(END_LINKS)}; got {a.end_links!r}")
    wlo, whi = a.omega_range
    lo, hi = RANGES["omega"]
    if not lo <= wlo < whi <= hi:
        p.error(f"--omega-range must satisfy {lo:g} <= LO < HI <= {hi:g} (rad/s); "
                f"got {wlo:g} {whi:g}")
    alo, ahi = a.alpha_range
    amax = alpha_max(a.links, T)
    if not 0 < alo < ahi < amax:
        p.error(f"--alpha-range must satisfy 0 < LO < HI < links/(4T) = {amax:g} (rad); "
                f"got {alo:g} {ahi:g}")
    if a.workers is not None and not 1 <= a.workers <= 1024:
        p.error(f"--workers must be an integer in [1, 1024]; got {a.workers}")
    if a.chunk_size is not None and a.chunk_size < 1:
        p.error(f"--chunk-size must be an integer >= 1; got {a.chunk_size}")
    check_scheduler(p, a.scheduler)
    for opt, vals, allowed in (("--gaits", a.gaits, GAITS), ("--envs", a.envs, ENV_NAMES)):
        bad = [v for v in _names(vals, ()) if v not in allowed]
        if bad:
            p.error(f"--{opt[2:]} must be chosen from {', '.join(allowed)}; got {', '.join(bad)}")


def _check_cases(p: argparse.ArgumentParser, cases: list[dict]) -> None:
    """Every planned case as the engine would check it (ranges, step budget), before any run."""
    from snake_model.engine.case import Case
    for c in cases:
        try:
            # the 3D engine's friction is its own (snake_mujoco): checked as the planar default
            skip = ("case_id", "env", "engine", *(("friction",) if "engine" in c else ()))
            Case(**{k: v for k, v in c.items() if k not in skip})
        except ValueError as exc:
            p.error(f"case omega={c['omega']:g} alpha={c['alpha']:g} env {c['env']}: {exc}")


def _integration(row: Mapping[str, Any]) -> tuple[str, str, str]:
    """(law, integrator, steps per period) of a row or case, in the table's words: a row
    without the columns is RK4 at its default steps (the viscous law's rows, and Coulomb
    tables from before the columns)."""
    from snake_model.fields import run_integrator
    law = str(row.get("friction") or DEFAULT_FRICTION)
    integrator = str(row.get("integrator") or "rk4")
    steps = row.get("steps_per_period")
    steps = int(float(steps)) if steps not in (None, "") else run_integrator(law, integrator)[1]
    return law, integrator, str(steps)


def check_resumed(path: str, cases: list[dict]) -> None:
    """TableError where ``path`` holds rows of a law that the planned ``cases`` integrate
    otherwise (another integrator or other steps per period; a Coulomb table from before the
    integrator column is RK4's): one table, one way of integrating each law. The slip speed
    may differ (a table of regularised runs at several epsilon)."""
    if not Path(path).exists() or not CsvTable(path).done:
        return
    want = {_integration(c) for c in cases}
    got = {_integration(r) for r in read_table(path)}
    clash = sorted(g for g in got for w in want if g[0] == w[0] and g != w)
    if clash:
        law, integrator, steps = clash[0]
        now = next(w for w in want if w[0] == law)
        raise TableError(f"{path} holds {law} rows integrated by {integrator} at {steps} steps "
                         f"per period, not {now[1]} at {now[2]} as now; use a new --out")


def main(argv: Sequence[str] | None = None) -> int:
    """Parse, plan, check, run; returns the exit status (2 on bad values, 130 on Ctrl-C)."""
    p = build_parser()
    a = p.parse_args(argv)
    _validate(p, a)
    writable_file(p, "--out", a.out, make_folders=True)
    gaits = _names(a.gaits, GAITS)
    envs = _names(a.envs, ENV_NAMES)
    samples = sample_cases(a.samples, a.seed, tuple(a.omega_range), tuple(a.alpha_range),
                           omega_log=a.omega_log, grid=a.grid)
    # planar viscous cases keep the ids of the tables made before the engine and law were choices
    engine = (friction_options(p, a) if a.engine == "planar"
              else {"engine": "mujoco", "friction": a.friction})
    cases = plan(gaits, envs, samples, links=a.links, periods=a.periods,
                 end_links=a.end_links, energy_reading=a.energy_reading, **engine)
    run = run_hook(p, a.run)  # None: the real engine, batched over environments
    if run is None:
        _check_cases(p, cases)
    try:
        check_resumed(a.out, cases)
    except TableError as exc:
        p.error(f"--out: {exc}")
    try:
        stats = run_sweep(cases, a.out, workers=a.workers, scheduler=a.scheduler, run=run,
                          chunk_size=a.chunk_size, progress=not a.no_progress)
    except TableError as exc:
        p.error(f"--out: {exc}")
    except (TableLockedError, RuntimeError, OSError) as exc:
        print(f"sweep: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"sweep: interrupted; the finished rows are in {a.out} (rerun to resume)",
              file=sys.stderr, flush=True)
        sys.stdout.flush()
        # every row is fsync'd; exit now rather than join a pool whose workers were killed
        os._exit(128 + signal.SIGINT)
    print(f"sweep: {a.out}: {stats['total']} cases, {stats['skipped']} already done, "
          f"{stats['done']} run now ({stats['errors']} errors)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
