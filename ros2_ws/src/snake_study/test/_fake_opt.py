"""A cheap deterministic stand-in for optimize.evaluate (importable, so pools pickle it)."""

from __future__ import annotations

import math
import time
from typing import Any


def fake_evaluate(gait: str, alpha: float, omega: float, c_xo: float, c_yo: float,
                  phase: float = 0.0, k_phi: float = 1.0, **_: Any) -> dict[str, Any]:
    """A speed-efficiency trade-off in (omega, alpha); infeasible for k_phi < 0.6."""
    if k_phi < 0.6:
        return {"status": "infeasible", "error": "pre-screen: fewer than 3 grounded links"}
    speed = 1e-2 * omega ** 0.8 * math.sin(alpha) * (1.0 + 0.1 * math.cos(phase))
    eff = 0.5 / (1.0 + omega * alpha ** 2) * (c_yo / c_xo) ** 0.2
    return {"status": "ok", "speed": speed, "efficiency": eff, "E_total": 1.0, "E_yaw": 1.0,
            "E_pitch": 0.0, "steps": 10, "infeasible_steps": 0}


def slow_evaluate(**kw: Any) -> dict[str, Any]:
    """fake_evaluate that takes 20 ms, for kill-and-resume tests."""
    time.sleep(0.02)
    return fake_evaluate(**kw)


def gated_evaluate(**kw: Any) -> dict[str, Any]:
    """fake_evaluate behind the kill-midway gate (_work_gate.claim_or_block)."""
    from _work_gate import claim_or_block
    claim_or_block(kw)
    return fake_evaluate(**kw)
