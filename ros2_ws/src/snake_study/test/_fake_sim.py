"""Cheap deterministic stand-ins for simulate_summary (importable, so process pools pickle them)."""

from __future__ import annotations

import math
import time
from typing import Any

GAIT_GAIN = {"lateral_undulation": 1.0, "sidewinding": 1.7, "sinus_lifting": 1.3}


def fake_run(gait: str, alpha: float, omega: float, c_xo: float, c_yo: float, T: float = 2.0,
             links: int = 16, periods: float = 2.1, end_links: str = "serpenoid",
             energy_reading: str = "joint") -> dict[str, Any]:
    """Same signature and keys as the real simulate_summary; a speed/efficiency trade-off."""
    if not 0 < alpha < links / (4 * T) or omega <= 0:
        raise ValueError("alpha or omega out of range")
    g = GAIT_GAIN[gait]
    speed = 1e-3 * omega * math.sin(alpha) * (c_yo / c_xo) ** 0.3 * g
    e_yaw = 0.2 + omega * alpha**2 * (c_xo + c_yo)
    e_pitch = 0.0 if gait == "lateral_undulation" else 0.1 * g / (1 + omega)
    e_total = e_yaw + e_pitch
    t_end = periods * 2 * math.pi / omega
    dist = speed * t_end
    return {"speed": speed, "efficiency": dist / e_total, "E_total": e_total, "E_yaw": e_yaw,
            "E_pitch": e_pitch, "cm_start": [0.0, 0.0], "cm_end": [dist, dist / 3],
            "t_end": t_end, "steps": int(100 * periods), "infeasible_steps": 0, "status": "ok"}


def slow_run(**kw: Any) -> dict[str, Any]:
    """fake_run that takes 20 ms, for kill-and-resume tests."""
    time.sleep(0.02)
    return fake_run(**kw)


def flaky_run(**kw: Any) -> dict[str, Any]:
    """fake_run that raises for alpha > 1.0."""
    if kw["alpha"] > 1.0:
        raise RuntimeError("solver diverged\nat step 3")
    return fake_run(**kw)


def extra_key_run(**kw: Any) -> dict[str, Any]:
    """fake_run with one extra output key appearing only for sidewinding."""
    out = fake_run(**kw)
    if kw["gait"] == "sidewinding":
        out["n_grounded"] = 4
    return out


def gated_run(**kw: Any) -> dict[str, Any]:
    """fake_run behind the kill-midway gate (_work_gate.claim_or_block)."""
    from _work_gate import claim_or_block
    claim_or_block(kw)
    return fake_run(**kw)


def sleepy_run(**kw: Any) -> dict[str, Any]:
    """fake_run that takes 0.3 s, for tests that kill a scheduler mid-sweep."""
    time.sleep(0.3)
    return fake_run(**kw)
