"""The validity study: the same gaits through the planar engine and the 3D model over a grid
of (gait, environment, omega, alpha, lift height h, friction law), and what tells them apart.

Each 3D point gets the speed and efficiency ratios 3D / planar against the planar engine under
the same friction law (the like-for-like comparison, which isolates the quasi-static vertical
model; the planar engine is run once per (gait, environment, omega, alpha, law)), and, under
Coulomb, also against the planar viscous figures (the paper's law: what the fronts a user reads
were built with). Each gets the RMS error of its normal forces against the planar statics, and
candidate non-dimensional quantities; `organisers` ranks the candidates by how well one
threshold on each separates the points where both ratios lie within 10 % of 1.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from snake_model.engine.case import Case
from snake_model.engine.simulation import simulate as simulate_planar
from snake_model.physics.environments import ENVIRONMENTS
from snake_model.spec import GAIT_TABLE, GAITS

from snake_mujoco.drive import LIFT_HEIGHT, TRANSITION, Lift, PitchPlan
from snake_mujoco.engine import options_from

WITHIN = 0.10  # the planar figure "holds" where |3D / planar - 1| <= WITHIN
GAITS3 = GAITS  # the registry's gaits (snake_model.spec.GAIT_TABLE)


@dataclass(frozen=True)
class Grid:
    """The points of one study: every combination at the default lift height; the other
    heights for the lifting gaits under the laws ``height_laws``, in ``height_envs`` and at
    the winding angles ``height_alphas`` (every alpha when empty) only."""

    envs: tuple[str, ...]
    omegas: tuple[float, ...]
    alphas: tuple[float, ...]
    heights: tuple[float, ...]
    height_envs: tuple[str, ...] = ()
    laws: tuple[str, ...] = ("viscous", "coulomb")
    periods: float = 2.1
    height_laws: tuple[str, ...] = ("viscous",)
    height_alphas: tuple[float, ...] = ()

    def points(self) -> list[dict[str, Any]]:
        out = []
        for law in self.laws:
            for gait in GAITS3:
                for env in self.envs:
                    varied = (GAIT_TABLE[gait].lifts and law in self.height_laws
                              and env in self.height_envs)
                    for alpha in self.alphas:
                        hs = (self.heights if varied and (alpha in self.height_alphas
                                                          or not self.height_alphas)
                              else (LIFT_HEIGHT,))
                        for h in hs:
                            for omega in self.omegas:
                                out.append({"gait": gait, "env": env, "alpha": alpha,
                                            "omega": omega, "h": h, "law": law,
                                            "periods": self.periods})
        return out


# a 3D run costs about t_end / dt = 2.1 periods 2 pi / (omega dt) steps: omega from 1 rad/s;
# alpha over the sweep's range (0.01-1.4 rad) away from its straight end; h over a factor 4
# in every environment at alpha 1 (the whole (alpha, h) product would cost 40 % more)
FULL = Grid(envs=tuple(ENVIRONMENTS), omegas=tuple(np.geomspace(1.0, 30.0, 5).round(4)),
            alphas=(0.5, 1.0, 1.4), heights=(0.0025, LIFT_HEIGHT, 0.01),
            height_envs=tuple(ENVIRONMENTS), height_alphas=(1.0,))
QUICK = Grid(envs=("a", "f"), omegas=(2.0, 6.3246, 20.0), alphas=(0.6, 1.2),
             heights=(LIFT_HEIGHT, 0.01), height_envs=("f",))
# the planar Coulomb law's slip speed in this study, stepped by RK4 (its cost grows as
# 1 / epsilon: the value the results' Coulomb study used until it moved to the epsilon -> 0
# limit; docs/model.md gives its bias against that limit). Named explicitly: the Coulomb
# default is now the set-valued step (snake_model.fields.run_integrator), which this study's
# tables and docs/validity.md predate.
PLANAR_SLIP_SPEED = 1e-3


def _case(p: Mapping[str, Any], law: str = "viscous") -> Case:
    """The planar case of a point under ``law`` (the 3D model reads the same numbers: viscous
    coefficients, or friction coefficients at MU_REF_SPEED = 1 m/s)."""
    c_xo, c_yo = ENVIRONMENTS[p["env"]]
    extra = ({"friction": "coulomb", "slip_speed": PLANAR_SLIP_SPEED, "integrator": "rk4"}
             if law == "coulomb" else {})
    return Case(p["gait"], p["alpha"], p["omega"], c_xo, c_yo, periods=p["periods"], **extra)


def planar_point(p: Mapping[str, Any], law: str = "viscous") -> dict[str, Any]:
    """The planar engine's figures of a point under ``law`` (its h does not matter there)."""
    r = simulate_planar(_case(p, law))
    return {"speed": r.speed, "efficiency": r.efficiency, "E_pitch": r.E_pitch,
            "E_total": r.E_total, "status": r.status}


def candidates(p: Mapping[str, Any], case: Case) -> dict[str, float]:
    """Non-dimensional quantities that could organise the map (docs/validity.md)."""
    g, l = case.robot.g, case.robot.l
    plan = PitchPlan.of(case, Lift(h=p["h"], transition=TRANSITION))
    lifts = GAIT_TABLE[case.gait].lifts
    rises = sum(1 for runs in plan.intervals for a, _ in runs if a > 0.0) if lifts else 0
    return {
        "lift_work": rises * case.robot.m * g * p["h"] / 2.0,  # [J]: m g h / 2 per raised point
        "lift_accel_g": plan.peak_acceleration() / g if lifts else 0.0,  # a_lift / g
        "h_omega2_g": p["h"] * case.omega**2 / g if lifts else 0.0,  # h w^2 / g
        "froude": case.omega**2 * 2.0 * l / g,  # w^2 (2 l) / g: bending against gravity
        "inertia_friction": case.omega / (case.c_yo * g),  # w m / c_y,i with c_y,i = c_yo m g
    }


def point_3d(p: Mapping[str, Any]) -> dict[str, Any]:
    """The 3D model's figures of a point, with its candidates."""
    from snake_mujoco.simulation import simulate

    case = _case(p)
    s = simulate(case, options_from(friction=p["law"], lift_height=p["h"])).summary()
    keys = ("speed", "efficiency", "E_pitch", "E_total", "E_pitch_work", "p_rms_error",
            "p_rms_error_settled", "clearance_min", "slip_rms", "lifted_touching", "status")
    return {**{k: s[k] for k in keys}, **candidates(p, case)}


def drift_point(omega: float, alpha: float, periods: float) -> float:
    """The 3D model's numerical floor at (omega, alpha): the CM speed of frictionless lateral
    undulation, zero in exact arithmetic (no horizontal external force), O(dt omega^2) with
    MuJoCo's semi-implicit Euler step (engine.STEPS_PER_PERIOD)."""
    from snake_mujoco.engine import run

    case = Case("lateral_undulation", alpha, omega, 0.1, 0.5, periods=periods)  # (no friction)
    rec = run(case, _frictionless())
    return float(np.linalg.norm(rec.cm[-1] - rec.cm[0]) / case.t_end)


def _frictionless() -> Any:
    from dataclasses import replace

    opts = options_from()
    return replace(opts, model=replace(opts.model, law="none"))


def _planar_key(p: Mapping[str, Any], law: str) -> tuple:
    return (p["gait"], p["env"], p["alpha"], p["omega"], p["periods"], law)


def _ratio(a: float, b: float) -> float:
    return a / b if b > 0 else math.nan


def run_study(points: Sequence[Mapping[str, Any]], workers: int | None = None
              ) -> list[dict[str, Any]]:
    """Every point in 3D and its planar counterparts, in ``workers`` processes (2 by default):
    one row per 3D point with both engines' figures and the ratios (``_2d``: the planar engine
    under the point's law; ``_2d_viscous`` and ``ratio_*_viscous``: under the viscous law)."""
    planar_points = {_planar_key(p, law): (p, law) for p in points
                     for law in {p["law"], "viscous"}}
    todo = sorted(points, key=lambda p: p["omega"])  # the long (slow omega) runs first
    with cf.ProcessPoolExecutor(max_workers=workers or min(2, os.cpu_count() or 1)) as pool:
        planar_jobs = {k: pool.submit(planar_point, p, law)
                       for k, (p, law) in sorted(planar_points.items(),
                                                 key=lambda kv: kv[0][3])}
        drift_keys = {(p["omega"], p["alpha"], p["periods"]) for p in points}
        drift_jobs = {k: pool.submit(drift_point, *k) for k in drift_keys}
        jobs = [pool.submit(point_3d, p) for p in todo]
        planar = {k: f.result() for k, f in planar_jobs.items()}
        drift = {k: f.result() for k, f in drift_jobs.items()}
        rows = []
        for p, job in zip(todo, jobs, strict=True):
            d3, d2 = job.result(), planar[_planar_key(p, p["law"])]
            d3["lift_work_share"] = (d3.pop("lift_work") / d2["E_total"]
                                     if d2["E_total"] > 0 else math.nan)  # W_lift / E_planar
            row = {**p, **{f"{k}_3d": v for k, v in d3.items()},
                   **{f"{k}_2d": v for k, v in d2.items()},
                   "drift_speed": drift[(p["omega"], p["alpha"], p["periods"])],
                   "ratio_speed": _ratio(d3["speed"], d2["speed"]),
                   "ratio_efficiency": _ratio(d3["efficiency"], d2["efficiency"])}
            dv = planar[_planar_key(p, "viscous")]  # the paper's law (d2 itself if viscous)
            row.update({f"{k}_2d_viscous": dv[k] for k in ("speed", "efficiency")})
            row["ratio_speed_viscous"] = _ratio(d3["speed"], dv["speed"])
            row["ratio_efficiency_viscous"] = _ratio(d3["efficiency"], dv["efficiency"])
            rows.append(row)
    for r in rows:
        r["holds"] = bool(abs(r["ratio_speed"] - 1) <= WITHIN
                          and abs(r["ratio_efficiency"] - 1) <= WITHIN)
        r["holds_viscous"] = bool(abs(r["ratio_speed_viscous"] - 1) <= WITHIN
                                  and abs(r["ratio_efficiency_viscous"] - 1) <= WITHIN)
        # resolved: the 3D model's numerical floor is under half the 10 % band of its speed
        r["resolved"] = bool(r["drift_speed"] <= 0.5 * WITHIN * r["speed_3d"])
    return rows


CANDIDATES = ("lift_work_share", "lift_accel_g", "h_omega2_g", "froude", "inertia_friction")


def organisers(rows: Iterable[Mapping[str, Any]], names: Sequence[str] | None = None,
               figures: Sequence[str] = ("speed", "efficiency")
               ) -> dict[str, dict[str, float]]:
    """For each candidate quantity q: the threshold q* and the share of points that
    'q <= q* exactly where the planar ``figures`` (ratio_<figure>) hold within 10 %'
    classifies right (balanced accuracy, the mean of the hit rates of both classes), over
    the resolved points."""
    rows = [r for r in rows if r["resolved"] and math.isfinite(r["ratio_speed"])
            and math.isfinite(r["ratio_efficiency"])]
    names = names or CANDIDATES
    out = {}
    holds = np.array([all(abs(r[f"ratio_{f}"] - 1) <= WITHIN for f in figures) for r in rows],
                     dtype=bool)
    for name in names:
        q = np.array([r[f"{name}_3d"] for r in rows])
        best = (0.0, math.nan)
        for t in np.unique(q):
            pred = q <= t
            parts = [np.mean(pred[holds]) if holds.any() else 1.0,
                     np.mean(~pred[~holds]) if (~holds).any() else 1.0]
            acc = float(np.mean(parts))
            if acc > best[0]:
                best = (acc, float(t))
        out[name] = {"balanced_accuracy": best[0], "threshold": best[1]}
    return out


def engine_rows(rows: Iterable[Mapping[str, Any]], engine: str, law: str,
                h: float = LIFT_HEIGHT) -> list[dict[str, Any]]:
    """Sweep-table-like rows (snake_study.fronts) of one engine: the planar figures, or the
    3D ones under ``law`` at lift height h, for the fronts and the critical speeds."""
    suffix = "_2d" if engine == "planar" else "_3d"
    out = []
    for r in rows:
        if r["law"] != law or (GAIT_TABLE[r["gait"]].lifts and r["h"] != h):
            continue
        c_xo, c_yo = ENVIRONMENTS[r["env"]]
        out.append({"gait": r["gait"], "env": r["env"], "c_xo": c_xo, "c_yo": c_yo,
                    "omega": r["omega"], "alpha": r["alpha"],
                    "status": r[f"status{suffix}"], "speed": r[f"speed{suffix}"],
                    "efficiency": r[f"efficiency{suffix}"], "E_pitch": r[f"E_pitch{suffix}"],
                    "E_total": r[f"E_total{suffix}"]})
    return out
