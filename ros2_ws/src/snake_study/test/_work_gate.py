"""Bounded work and known points for the tests, instead of clocks.

``integration_steps()``: counts the RK4 steps the offline engine integrates inside the block
(the engine's one integration loop, snake_model.engine.simulation.rk4_steps), so a test says
"refused without simulating" as 0 steps, not as "returned within a second".

``claim_or_block(case)``: the gate of kill-midway tests. The cases of SNAKE_TEST_GATE_N
kinematics groups (cases that differ in friction only: a sweep never splits one across its
chunks) pass, each group claiming one token (a file made with O_EXCL in SNAKE_TEST_GATE, safe
across processes); the case of any further group waits there until the test kills it. So the
cases of exactly N groups finish, the run cannot finish before the kill, and the test waits for
their rows: a known point, not a hope that the child is still running.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import time
from pathlib import Path

import pytest


@contextlib.contextmanager
def integration_steps():
    import snake_model.engine.simulation as engine
    count = {"steps": 0, "calls": 0}
    real = engine.rk4_steps

    def counted(dyn, y, h, steps, *rest):
        count["steps"] += int(steps)
        count["calls"] += 1
        return real(dyn, y, h, steps, *rest)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(engine, "rk4_steps", counted)
        yield count


def gate_env(folder: Path, n: int) -> dict[str, str]:
    folder.mkdir(parents=True, exist_ok=True)
    return {"SNAKE_TEST_GATE": str(folder), "SNAKE_TEST_GATE_N": str(n)}


def claim_or_block(case: dict) -> None:
    folder, n = os.environ.get("SNAKE_TEST_GATE"), int(os.environ.get("SNAKE_TEST_GATE_N", 0))
    if not folder:
        return
    from snake_study.sweep import kinematics_key
    group = Path(folder) / ("group-" + hashlib.sha1(kinematics_key(case).encode()).hexdigest())
    if group.exists():  # a group that has its token (one worker runs a whole group)
        return
    for i in range(n):
        try:
            os.close(os.open(Path(folder) / f"token-{i}", os.O_CREAT | os.O_EXCL | os.O_WRONLY))
            group.touch()
            return
        except FileExistsError:
            continue
    while True:  # past the gate: wait here to be killed
        time.sleep(1.0)


def wait_for_rows(path: Path, n: int, proc, limit_s: float = 120.0) -> None:
    """Until the table at ``path`` holds n data rows (the known point); the child must still
    be running then (it cannot finish past the gate). limit_s only guards against a hang."""
    deadline = time.monotonic() + limit_s
    while True:
        rows = path.read_text().count("\n") - 1 if path.exists() else -1
        if rows >= n:
            break
        assert proc.poll() is None, f"the child exited {proc.returncode} before {n} rows"
        assert time.monotonic() < deadline, f"hang: {rows} of {n} rows after {limit_s} s"
        time.sleep(0.02)
    assert proc.poll() is None, "the child finished: it should be held at the gate"
