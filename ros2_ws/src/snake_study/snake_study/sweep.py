"""Parameter sweeps of the gait simulation: sampling, case plans, and a resumable runner.

``run_sweep`` streams one row per finished simulation into a sweep table (sweep_table.py:
fsync'd row by row, one writer at a time), and on restart
skips the case_ids already in the table (a half-written last line from a kill is dropped).
Work goes through any ``concurrent.futures``-style executor (local processes by default, a Dask
cluster with ``scheduler="tcp://HOST:PORT"``), in chunks of cases per task.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import ctypes
import hashlib
import json
import math
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from snake_model.spec import GAITS

from snake_study.sweep_table import (  # noqa: F401 - the table API, re-exported
    DEFAULT_FRICTION,
    INPUT_COLUMNS,
    OUTPUT_COLUMNS,
    CsvTable,
    TableError,
    TableLockedError,
    read_table,
    table_lock,
)

DEFAULTS: dict[str, Any] = {"T": 2.0, "links": 16, "periods": 2.1, "end_links": "serpenoid",
                            "energy_reading": "joint"}
RUN_KEYS: tuple[str, ...] = ("gait", "alpha", "omega", "c_xo", "c_yo")
PROGRESS_INTERVAL_S = 10.0  # least seconds between progress lines off a terminal

RunFn = Callable[..., Mapping[str, Any]]


ENGINES: tuple[str, ...] = ("planar", "mujoco")


def simulate_summary(**kwargs: Any) -> Mapping[str, Any]:
    """The real physics (``snake_model.engine.simulation.simulate_summary``, or with
    ``engine="mujoco"`` ``snake_mujoco.simulation.simulate_summary``), imported lazily."""
    if kwargs.get("engine", "planar") == "mujoco":
        from snake_mujoco.simulation import simulate_summary as real_3d
        return real_3d(**kwargs)
    from snake_model.engine.simulation import simulate_summary as real
    return {**real(**{k: v for k, v in kwargs.items() if k != "engine"}), "engine": "planar"}


def simulate_summaries(batch: list[dict[str, Any]]) -> list[Mapping[str, Any]]:
    """The real physics for cases that differ in friction only, integrated together (the
    planar engine; the 3D one runs them one by one)."""
    if batch and batch[0].get("engine", "planar") == "mujoco":
        return [simulate_summary(**kw) for kw in batch]
    from snake_model.engine.simulation import simulate_summaries as real
    return [{**out, "engine": "planar"}
            for out in real([{k: v for k, v in kw.items() if k != "engine"} for kw in batch])]


FRICTION_KEYS = ("case_id", "env", "c_xo", "c_yo")


def kinematics_key(case: Mapping[str, Any]) -> str:
    """What cases share when they differ in friction only: they can run as one batch."""
    return json.dumps({k: v for k, v in case.items() if k not in FRICTION_KEYS}, sort_keys=True)


# --------------------------------------------------------------------------- sampling / plan


def sample_cases(
    n: int,
    seed: int,
    omega_range: tuple[float, float] = (0.01, 50.0),
    alpha_range: tuple[float, float] = (0.01, 1.4),
    omega_log: bool = False,
    grid: bool = False,
) -> list[tuple[float, float]]:
    """``n`` (omega, alpha) pairs: uniform random (PCG64(seed)), or a regular ~n-point grid.

    ``omega_log`` samples / spaces omega uniformly in log. The same seed gives the same list.
    """
    if n < 1:
        raise ValueError(f"n must be >= 1; got {n}")
    (wlo, whi), (alo, ahi) = map(float, omega_range), map(float, alpha_range)
    for name, lo, hi in (("omega_range", wlo, whi), ("alpha_range", alo, ahi)):
        if not (0 < lo < hi and math.isfinite(hi)):
            raise ValueError(f"{name} must satisfy 0 < lo < hi; got ({lo}, {hi})")
    if grid:
        k = max(1, round(math.sqrt(n)))
        w = np.geomspace(wlo, whi, k) if omega_log else np.linspace(wlo, whi, k)
        a = np.linspace(alo, ahi, k)
        return [(float(wi), float(ai)) for wi in w for ai in a]
    rng = np.random.Generator(np.random.PCG64(seed))
    u = rng.random((n, 2))
    if omega_log:
        w = np.exp(np.log(wlo) + u[:, 0] * (np.log(whi) - np.log(wlo)))
    else:
        w = wlo + u[:, 0] * (whi - wlo)
    a = alo + u[:, 1] * (ahi - alo)
    return [(float(wi), float(ai)) for wi, ai in zip(w, a, strict=True)]


def case_id(case: Mapping[str, Any]) -> str:
    """First 16 hex chars of the sha1 of the case inputs as canonical JSON."""
    inputs = {k: v for k, v in case.items() if k != "case_id"}
    text = json.dumps(inputs, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def plan(
    gaits: Iterable[str],
    envs: Iterable[str] | Mapping[str, tuple[float, float]],
    samples: Iterable[tuple[float, float]],
    **fixed: Any,
) -> list[dict[str, Any]]:
    """One case dict per (gait, env, sample), with the simulation kwargs and a ``case_id``.

    ``envs`` are preset names (snake_model.physics.environments) or a mapping name -> (c_xo, c_yo);
    ``fixed`` overrides ``DEFAULTS`` (T, links, periods, end_links) or adds kwargs.
    """
    if isinstance(envs, Mapping):
        env_map = {str(k): (float(v[0]), float(v[1])) for k, v in envs.items()}
    else:
        from snake_model.physics.environments import environment
        env_map = {e: environment(e) for e in envs}
    params = {**DEFAULTS, **fixed}
    samples = list(samples)
    cases = []
    for gait in gaits:
        if gait not in GAITS:
            raise ValueError(f"gait must be one of {', '.join(GAITS)}; got {gait!r}")
        for env, (c_xo, c_yo) in env_map.items():
            for omega, alpha in samples:
                case = {"gait": gait, "env": env, "c_xo": c_xo, "c_yo": c_yo,
                        "omega": float(omega), "alpha": float(alpha), **params}
                case["case_id"] = case_id(case)
                cases.append(case)
    return cases


# --------------------------------------------------------------------------- rows / table


def _fmt(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    # one physical line per row, so a torn last line is always detectable
    return str(v).replace("\r", "\\r").replace("\n", "\\n")


def flatten(out: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested outputs to flat columns: 2/3-lists -> key_x, key_y(, key_z); others key_0...."""
    flat: dict[str, Any] = {}
    for k, v in out.items():
        key = f"{prefix}{k}"
        if isinstance(v, np.ndarray):
            v = v.tolist()
        if isinstance(v, Mapping):
            flat.update(flatten(v, key + "_"))
        elif isinstance(v, (list, tuple)):
            tags = "xyz" if len(v) in (2, 3) else [str(i) for i in range(len(v))]
            for t, x in zip(tags, v, strict=False):
                flat[f"{key}_{t}"] = x
        else:
            flat[key] = v
    return flat


def _kwargs(case: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in case.items() if k not in ("case_id", "env")}


def _row(case: Mapping[str, Any], out: Any) -> dict[str, str]:
    if not isinstance(out, Mapping):
        raise TypeError(f"run returned {type(out).__name__}, not a dict")
    res = flatten(out)
    row = {k: _fmt(v) for k, v in case.items()}
    row.update({k: _fmt(v) for k, v in res.items() if k not in case})
    row.setdefault("friction", DEFAULT_FRICTION)  # a viscous case names no law: the default
    return row


def _error_row(case: Mapping[str, Any], exc: Exception) -> dict[str, str]:
    return _row(case, {"status": "error", "error": f"{type(exc).__name__}: {exc}"})


def _run_chunk(run: RunFn | None, cases: list[dict[str, Any]]) -> list[dict[str, str]]:
    """Worker task: run each case (``run``), or each group of cases that differ in friction
    only as one batch (``run`` None: the real engine); a raising case becomes an error row."""
    rows = []
    if run is None:
        groups: dict[str, list[dict[str, Any]]] = {}
        for case in cases:
            groups.setdefault(kinematics_key(case), []).append(case)
        for group in groups.values():
            try:
                outs = simulate_summaries([_kwargs(c) for c in group])
                rows += [_row(c, o) for c, o in zip(group, outs, strict=True)]
            except Exception:  # noqa: BLE001 - isolate the failing case, one by one
                rows += _run_chunk(simulate_summary, group)
        return rows
    for case in cases:
        try:
            rows.append(_row(case, run(**_kwargs(case))))
        except Exception as exc:  # noqa: BLE001 - any simulation failure is data
            rows.append(_error_row(case, exc))
    return rows


# --------------------------------------------------------------------------- runner


def dask_executor(scheduler: str) -> tuple[cf.Executor, Callable[[], None]]:
    """A concurrent.futures executor on a Dask scheduler, and a closer for its client."""
    try:
        from distributed import Client
    except ImportError as exc:
        raise RuntimeError(
            "scheduler= needs Dask: install the 'dask' extra (pip install 'dask[distributed]')"
        ) from exc
    got: dict[str, Any] = {}

    def connect() -> None:
        try:
            got["client"] = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
        except BaseException as exc:  # noqa: BLE001 - OSError, TimeoutError, no Dask peer
            got["error"] = exc

    # a peer that accepts and never answers stalls Dask's handshake past its own timeout:
    # the connection gets a hard deadline (the thread is a daemon, left to the exit)
    t = threading.Thread(target=connect, name="dask-connect", daemon=True)
    t.start()
    t.join(SCHEDULER_TIMEOUT_S + 5.0)
    if t.is_alive():
        raise RuntimeError(f"cannot connect to the Dask scheduler at {scheduler}: no answer "
                           f"in {SCHEDULER_TIMEOUT_S + 5:g} s (is a Dask scheduler there?)")
    if "error" in got:
        exc = got["error"]
        raise RuntimeError(f"cannot connect to the Dask scheduler at {scheduler}: "
                           f"{type(exc).__name__}: {_first_line(exc)}") from None
    client = got["client"]
    return client.get_executor(), client.close


SCHEDULER_TIMEOUT_S = 20  # seconds to connect to a Dask scheduler


def _first_line(exc: BaseException) -> str:
    return (str(exc).strip().splitlines() or [""])[0][:200]


def _duration(case: Mapping[str, Any]) -> float:
    """The simulated time of a case in units of 2 pi (periods / omega): its cost, roughly,
    once omega is so low that friction, not the period, sets the step."""
    try:
        return float(case.get("periods", DEFAULTS["periods"])) / float(case["omega"])
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        return 0.0


def _chunks(cases: list[dict[str, Any]], size: int) -> list[list[dict[str, Any]]]:
    """Chunks of about ``size`` cases that never split a group of same-kinematics cases, the
    longest simulations first, so that no worker is left with a long one at the end."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for case in cases:
        groups.setdefault(kinematics_key(case), []).append(case)
    chunks: list[list[dict[str, Any]]] = [[]]
    for group in sorted(groups.values(), key=lambda g: -_duration(g[0])):
        if chunks[-1] and len(chunks[-1]) + len(group) > size:
            chunks.append([])
        chunks[-1].extend(group)
    return [c for c in chunks if c]


PR_SET_PDEATHSIG = 1
MAX_SEED = 2**32 - 1  # every seed of the study (PCG64 here, optuna's and pymoo's samplers)


def worker_init(parent: int) -> None:
    """A local worker dies with its sweep, however the sweep ends, and leaves Ctrl-C to it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent:  # the sweep died before prctl
        os._exit(1)


def _result(fut: cf.Future, executor: cf.Executor) -> list[dict[str, str]]:
    """A chunk's rows; a lost scheduler or broken pool is one RuntimeError line (the rows
    written so far stay in the table). The cases' own failures are rows already."""
    try:
        return fut.result()
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as exc:  # noqa: BLE001 - CancelledError, CommClosedError, ...
        where = "the local workers" if isinstance(executor, cf.ProcessPoolExecutor) else \
            "the Dask scheduler"
        raise RuntimeError(f"lost {where} ({type(exc).__name__}: {_first_line(exc)}); the rows "
                           "written so far are kept: rerun to resume") from None


def local_pool(workers: int | None) -> cf.ProcessPoolExecutor:
    """Local worker processes that die with their parent (worker_init), however it ends."""
    return cf.ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1,
                                  initializer=worker_init, initargs=(os.getpid(),))


def kill_workers(executor: cf.Executor) -> None:
    """Stop a local pool's workers now (Ctrl-C, an error): no wait on a broken pool."""
    if isinstance(executor, cf.ProcessPoolExecutor):
        _kill_workers(executor)
        executor.shutdown(wait=False, cancel_futures=True)


def _kill_workers(executor: cf.ProcessPoolExecutor) -> None:
    for proc in list((getattr(executor, "_processes", None) or {}).values()):
        with contextlib.suppress(OSError, AttributeError):
            proc.kill()


def run_sweep(
    cases: Sequence[Mapping[str, Any]],
    table_path: str | os.PathLike[str],
    executor: cf.Executor | None = None,
    workers: int | None = None,
    run: RunFn | None = None,
    progress: bool = True,
    scheduler: str | None = None,
    chunk_size: int | None = None,
    progress_interval: float = PROGRESS_INTERVAL_S,
    locked: bool = False,
) -> dict[str, int]:
    """Run every case not yet in ``table_path``, appending one row per finished simulation.

    ``run`` simulates one case from its keyword arguments; None (the default) is the real
    engine, which integrates the cases that differ in friction only as one batch.

    ``executor`` (not shut down here) wins over ``scheduler`` (a Dask address), which wins
    over a fresh ``ProcessPoolExecutor(workers or os.cpu_count())``. Returns counts: total,
    skipped (already in the table), done (this call), errors (this call). ``locked``: the
    caller holds the table's lock already (optimize: one lock for the whole search).
    """
    if locked:
        return _run_locked(cases, CsvTable(table_path), executor, workers, run, progress,
                           scheduler, chunk_size, progress_interval)
    with table_lock(table_path):
        return _run_locked(cases, CsvTable(table_path), executor, workers, run, progress,
                           scheduler, chunk_size, progress_interval)


def _run_locked(cases: Sequence[Mapping[str, Any]], table: CsvTable,
                executor: cf.Executor | None, workers: int | None, run: RunFn | None,
                progress: bool, scheduler: str | None, chunk_size: int | None,
                progress_interval: float) -> dict[str, int]:
    seen: set[str] = set()
    todo: list[dict[str, Any]] = []
    for c in cases:
        cid = c.get("case_id") or case_id(c)
        if cid in seen:
            continue
        seen.add(cid)
        if cid not in table.done:
            todo.append({**c, "case_id": cid})
    stats = {"total": len(seen), "skipped": len(seen) - len(todo), "done": 0, "errors": 0}
    if not todo:
        table.close()
        return stats
    nw = workers or os.cpu_count() or 1
    size = chunk_size or max(1, min(32, len(todo) // (nw * 16)))
    closer: Callable[[], None] | None = None
    if executor is None:
        if scheduler is not None:
            executor, closer = dask_executor(scheduler)
        else:
            pool = local_pool(nw)
            executor, closer = pool, pool.shutdown
    from tqdm import tqdm

    bar = tqdm(total=stats["total"], initial=stats["skipped"], unit="sim", desc="sweep",
               disable=not progress, mininterval=0.1 if sys.stderr.isatty() else progress_interval)
    pending = iter(_chunks(todo, size))
    window = max(2, 4 * nw)
    inflight: set[cf.Future] = set()
    try:
        while True:
            for chunk in pending:
                inflight.add(executor.submit(_run_chunk, run, chunk))
                if len(inflight) >= window:
                    break
            if not inflight:
                break
            finished, inflight = cf.wait(inflight, return_when=cf.FIRST_COMPLETED)
            for fut in finished:
                for row in _result(fut, executor):
                    table.append(row)
                    stats["done"] += 1
                    stats["errors"] += row.get("status") == "error"
                bar.update(len(_result(fut, executor)))
    except BaseException:  # Ctrl-C, a failing table: stop the local workers now
        if isinstance(executor, cf.ProcessPoolExecutor) and closer is not None:
            _kill_workers(executor)  # their futures fail as the pool breaks: no cancel
            executor.shutdown(wait=False, cancel_futures=True)
            closer = None  # a broken pool's feeder may never drain: do not wait on it
        else:
            for fut in inflight:
                fut.cancel()
        raise
    finally:
        bar.close()
        table.close()
        if closer is not None:
            closer()
    return stats
