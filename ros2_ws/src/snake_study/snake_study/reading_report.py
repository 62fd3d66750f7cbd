"""The energy model's two readings side by side in docs/results.md: the critical
speeds under each, their resolution at low speed, and what the comparison shows.

Both readings are computed from the same runs (energy_readings.under_reading); nothing is
tuned. Each function returns markdown lines.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from snake_model.energy import GAMMA_PITCH, GAMMA_YAW, R_PITCH, R_YAW
from snake_model.spec import PAPER_LU_SW_CRITICAL

from snake_study.fronts import Rows

LOW_OMEGA = 1.0  # rad/s: "slow" for the share of samples below it


def has_energy_terms(rows: Rows) -> bool:
    """Whether the rows carry the separate terms a reading is computed from."""
    return any(isinstance(r.get("E_yaw_work"), float) and math.isfinite(r["E_yaw_work"])
               for r in rows)


def lowest_switch(an: Mapping[str, Any], env: str, pair: str = "LU-SW") -> float | None:
    c = an["envs"].get(env, {}).get("crossings", {}).get(pair)
    return c["switches"][0] if c and c["switches"] else None


def _front_low(an: Mapping[str, Any], env: str, gait: str) -> float | None:
    f = an["envs"].get(env, {}).get("fronts", {}).get(gait)
    return min(f["speed"]) if f and f["speed"] else None


def _v(x: float | None) -> str:
    return "none" if x is None else f"{x:.3g}"


def _factor(x: float | None, paper: float) -> str:
    return "-" if x is None else f"x{x / paper:.2g}"


def critical_speed_lines(analyses: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """The lowest LU/SW switch of (a), (c), (e), (g) in each analysis against the paper's."""
    names = list(analyses)
    lines = ["| env | paper [m/s] | " + " | ".join(names) + " |",
             "|---" * (len(names) + 2) + "|"]
    for env, paper in PAPER_LU_SW_CRITICAL.items():
        cells = [f"{_v(lowest_switch(an, env))} ({_factor(lowest_switch(an, env), paper)})"
                 for an in analyses.values()]
        lines.append(f"| ({env}) | {paper:.2g} | " + " | ".join(cells) + " |")
    return lines


def reading_section(joint: Mapping[str, Any], motor: Mapping[str, Any],
                    claims: Sequence[Mapping[str, str]], rows: Rows,
                    motor_dense: Mapping[str, Any] | None,
                    figures: Mapping[str, str]) -> list[str]:
    """The section on the motor reading: formulas, critical speeds, resolution, figures."""
    n_joint = sum(c["verdict"] == "holds" for c in claims)
    n_motor = sum(c["verdict_motor"] == "holds" for c in claims)
    flips = [c["id"] for c in claims if c["verdict"] != c["verdict_motor"]]
    omegas = [float(r["omega"]) for r in rows if isinstance(r.get("omega"), float)]
    slow = sum(w < LOW_OMEGA for w in omegas) / max(len(omegas), 1)
    lines = [
        "## The two readings of eq 41", "",
        "Eq 41 charges each motor max(tau omega, 0) + gamma/r_m^2 tau^2, with tau \"the "
        "torque at the motor\". Our default, `joint`, puts the joint torque there and the motor "
        "torque tau/r_m inside the heat term: heat = gamma tau_joint^2 / r_m^2 (the unit of "
        "gamma, Ohm (A/Nm)^2 = R/K_t^2, refers to the motor torque). The `motor` reading takes "
        "tau in eq 41 as the motor-side torque tau_joint/r_m: the mechanical term is unchanged "
        "and the heat becomes gamma tau_joint^2 / r_m^4, the `joint` heat divided by "
        f"r_yaw^2 = {R_YAW**2:,.0f} (yaw, gamma {GAMMA_YAW:g}) and r_pitch^2 = "
        f"{R_PITCH**2:,.0f} (pitch, gamma {GAMMA_PITCH:g}). Every table row carries the yaw "
        "work, the yaw heat and the pitch heat separately, so both readings come from the same "
        "runs (`--energy-reading motor` on simulate and sweep gives the same figures; tested).",
        "",
        f"Claims of sec V.D that hold: {n_joint} of {len(claims)} under `joint`, {n_motor} of "
        f"{len(claims)} under `motor`. Verdicts that change with the reading: "
        f"{', '.join(flips) or 'none'}.", "",
        "### Critical speeds (lowest LU/SW switch)", "",
        *critical_speed_lines({"joint": joint, "motor": motor,
                               **({"motor, with log-uniform omega": motor_dense}
                                  if motor_dense else {})}),
        "",
        "### Resolution at low speed", "",
        f"With the paper's sampling (omega uniform in [0.01, 50] rad/s), {100 * slow:.1f} % of "
        f"the omega samples of this table lie below {LOW_OMEGA:g} rad/s. Lowest speed on the "
        "SW front [m/s], against the motor-reading critical speed:", "",
        "| env | motor switch | SW front starts (paper sampling) | with log-uniform omega |",
        "|---|---|---|---|"]
    for env in PAPER_LU_SW_CRITICAL:
        dense_low = _front_low(motor_dense, env, "SW") if motor_dense else None
        lines.append(f"| ({env}) | {_v(lowest_switch(motor, env))} | "
                     f"{_v(_front_low(motor, env, 'SW'))} | {_v(dense_low)} |")
    shifts = []
    if motor_dense:
        for env in PAPER_LU_SW_CRITICAL:
            a, b = lowest_switch(motor, env), lowest_switch(motor_dense, env)
            if a and b:
                shifts.append(max(a / b, b / a))
    lines += ["", (f"Adding the log-uniform omega samples moves the motor-reading critical "
                   f"speeds by at most a factor {max(shifts):.2f}." if shifts else
                   "No log-uniform table was given, or no critical speed under one of the "
                   "samplings: the resolution cannot be judged here."), ""]
    def near(an: Mapping[str, Any]) -> list[str]:
        return [e for e, paper in PAPER_LU_SW_CRITICAL.items() if lowest_switch(an, e)
                and abs(math.log(lowest_switch(an, e) / paper)) <= math.log(2.0)]

    def edge(an: Mapping[str, Any] | None) -> list[str]:
        """Environments whose switch sits at the slowest point of the sampled SW front."""
        return [e for e in PAPER_LU_SW_CRITICAL if an and lowest_switch(an, e)
                and _front_low(an, e, "SW")
                and lowest_switch(an, e) <= 1.01 * _front_low(an, e, "SW")] if an else []

    def envs(names: Sequence[str]) -> str:
        return ", ".join(f"({e})" for e in names) or "none"

    lines += [
        "### What the comparison shows, and what it cannot prove", "",
        f"- The critical speed is within a factor 2 of the paper's in {len(near(motor))} of "
        f"{len(PAPER_LU_SW_CRITICAL)} environments under `motor` ({envs(near(motor))}) and in "
        f"{len(near(joint))} under `joint` ({envs(near(joint))}).",
        f"- Under `motor`, the switch sits at the slowest point of the sampled sidewinding front "
        f"in {envs(edge(motor))} with the paper's sampling"
        + (f", and in {envs(edge(motor_dense))} with the log-uniform samples added"
           if motor_dense else "")
        + ". There the critical speed is bounded by the slowest sidewinding run sampled, not "
        "resolved: the true crossing may lie lower.",
        "- Agreement under one reading is evidence about which formula would reproduce the "
        "paper's figures, not about which formula the paper used: the end-link convention, the "
        "sampling and the paper's unstated numerical choices move the same crossings (see "
        "*Where we differ*).",
        "- The `motor` reading applies the gear ratio twice (gamma already refers to the motor "
        "torque), so it is not the physically consistent model; it stays an option, and the "
        "default stays `joint`.", ""]
    for name in ("fig13_fronts", "fig14_pitch_ratio"):
        if name in figures:
            lines += [f"![{name} under the motor reading]({figures[name]})", ""]
    return lines
