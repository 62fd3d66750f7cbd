"""Where our study differs from the paper's sec V.D, and the evidence for why: the sample
density near the crossings, the end-link convention of the grounding criteria, and the reading
of the energy model. Each function returns markdown lines for docs/results.md.

Nothing here tunes the model: the density and end-link sections rerun the same model on other
samples or under another documented convention; the energy section rescales the recorded pitch
energies (energy_readings.py) to show which reading the paper's numbers would need.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from snake_model.spec import GAIT_TABLE

from snake_study.energy_readings import PAPER_LU_SW, pitch_scale_scan
from snake_study.fronts import Rows, analyse

PAIRS_SHOWN = ("LU-SW", "SL-SW", "LU-SL")


def _speeds(an: Mapping[str, Any], env: str, pair: str) -> str:
    """Switch speeds along the pair's joint envelope, with the winners slow to fast."""
    c = an["envs"].get(env, {}).get("crossings", {}).get(pair)
    if not c or not c["envelope"]:
        return "no data"
    sp = ", ".join(f"{v:.3g}" for v in c["switches"]) or "none"
    return f"{sp} ({'/'.join(w for _, _, w in c['envelope'])})"


def _front_span(an: Mapping[str, Any], env: str, gait: str) -> str:
    f = an["envs"].get(env, {}).get("fronts", {}).get(gait)
    if not f or not f["speed"]:
        return "-"
    return f"{min(f['speed']):.2g}-{max(f['speed']):.2g} ({len(f['speed'])} pts)"


def crossing_table(analyses: Mapping[str, Mapping[str, Any]], pair: str) -> list[str]:
    """One row per environment, one column per analysed table: crossing speeds of a pair."""
    envs = sorted(next(iter(analyses.values()))["envs"])
    head = "| env | " + " | ".join(analyses) + " |"
    lines = [head, "|---" * (len(analyses) + 1) + "|"]
    for env in envs:
        cells = [_speeds(an, env, pair) for an in analyses.values()]
        lines.append(f"| ({env}) | " + " | ".join(cells) + " |")
    return lines


def density_section(paper: Rows, dense: Rows, an_p: Mapping[str, Any] | None = None
                    ) -> list[str]:
    """Crossings with the paper's uniform-omega samples (``an_p``: their analysis, if already
    made), and with log-uniform samples added."""
    an_p, an_u = an_p or analyse(paper), analyse(paper + dense)
    lines = ["### Sample count and density near the crossings", "",
             f"The paper's sampling (omega uniform in [0.01, 50] rad/s) puts 2 % of the samples "
             f"below omega = 1 rad/s, where the slow, low-speed ends of the fronts lie. We added "
             f"{len(dense)} runs with omega log-uniform over the same range (same alpha range) "
             "and recomputed every front on the union.", "",
             "Front speed spans [m/s] (points on the front), paper sampling -> with the added "
             "samples:", "", "| env | LU | SW | SL |", "|---|---|---|---|"]
    for env in sorted(an_p["envs"]):
        cells = [f"{_front_span(an_p, env, g)} -> {_front_span(an_u, env, g)}"
                 for g in ("LU", "SW", "SL")]
        lines.append(f"| ({env}) | " + " | ".join(cells) + " |")
    for pair in PAIRS_SHOWN:
        lines += ["", f"{pair} switch speeds [m/s] (winners from slow to fast):", ""]
        lines += crossing_table({"paper sampling": an_p, "with log-uniform omega": an_u}, pair)
    shift = _largest_shift(an_p, an_u, "LU-SW")
    lines += ["", f"Largest change of the lowest LU/SW switch with the added samples: a factor "
              f"{shift:.2f}. The added slow samples extend the lateral-undulation fronts to "
              "lower speeds but leave the low-speed ends of the sidewinding and sinus-lifting "
              "fronts where they were: those ends are set by the model (slower runs of the "
              "lifting gaits are less efficient, so they are dominated), not by missing "
              "samples." if shift < 1.25 else
              f"Largest change of the lowest LU/SW switch with the added samples: a factor "
              f"{shift:.2f}: the paper-size sampling does not resolve the crossings."]
    return lines + [""]


def _largest_shift(a: Mapping[str, Any], b: Mapping[str, Any], pair: str) -> float:
    """Largest factor between the lowest switches of a pair in two analyses (1 if none)."""
    worst = 1.0
    for env in a["envs"]:
        ca = a["envs"][env].get("crossings", {}).get(pair) or {}
        cb = b["envs"].get(env, {}).get("crossings", {}).get(pair) or {}
        if ca.get("switches") and cb.get("switches"):
            r = cb["switches"][0] / ca["switches"][0]
            worst = max(worst, r, 1.0 / r)
    return worst


def end_links_section(paper: Rows, variants: Mapping[str, Rows],
                      pitch_energy: Mapping[str, float],
                      an_p: Mapping[str, Any] | None = None) -> list[str]:
    """The grounding criteria's end-link convention: pitch energy and crossings under each
    (``an_p``: the analysis of ``paper``, if already made)."""
    lines = ["### End-link convention of the grounding criteria", "",
             "The criteria need phi_{i-1} and phi_i, and the end links have one joint. "
             "`serpenoid` (default) evaluates eq 54 at i = 0 and i = n; `zero` sets phi_0 = "
             "phi_n = 0; `single` tests the one joint an end link has.", "",
             "Check-case pitch energy (sidewinding, alpha = 1, omega = 5 rad/s; E_pitch "
             "depends on the shape only):", "", "| convention | E_pitch [J] |", "|---|---|"]
    lines += [f"| {k} | {v:.4g} |" for k, v in pitch_energy.items()]
    analyses = {"serpenoid": an_p or analyse(paper)}
    # the gaits that lift nothing do not depend on the end-link convention: shared rows
    flat = [r for r in paper if r.get("gait") in GAIT_TABLE and not GAIT_TABLE[r["gait"]].lifts]
    for name, rows in variants.items():
        analyses[name] = analyse(flat + rows)
    for pair in PAIRS_SHOWN:
        lines += ["", f"{pair} switch speeds [m/s] by convention (SW and SL rerun under each; "
                  "LU has no lifted links):", ""]
        lines += crossing_table(analyses, pair)
    base = pitch_energy.get("serpenoid")
    if base:
        ratios = ", ".join(f"{k} x{v / base:.2g}" for k, v in pitch_energy.items()
                           if k != "serpenoid")
        shifts = ", ".join(f"{k} x{_largest_shift(analyses['serpenoid'], an, 'LU-SW'):.2g}"
                           for k, an in analyses.items() if k != "serpenoid")
        lines += ["", f"Check-case pitch energy against `serpenoid`: {ratios}. Largest change "
                  f"of the lowest LU/SW switch: {shifts}."]
    return lines + [""]


def pitch_reading_section(paper: Rows,
                          scales: Sequence[float] = (1.0, 0.3, 0.1, 0.03, 0.01, 0.0)) -> list[str]:
    """LU/SW switch speeds if the pitch heat were s times eq 41's."""
    scan = pitch_scale_scan(paper, scales)
    envs = list(PAPER_LU_SW)
    lines = ["### The energy model's reading", "",
             "Pitch joints do no work in the planar model, so eq 41 leaves them the Joule heat "
             "gamma_pitch tau_hat^2 / r_pitch^2, and tau_hat depends on the shape only: "
             "E_pitch = (1/omega) x (an integral over the phase). At low omega it grows "
             "without bound while the yaw energy falls (friction torques scale with omega), so "
             "the lifting gaits lose to lateral undulation at low speed, and more so the larger "
             "gamma_pitch / r_pitch^2 is. Any reading that changes the pitch heat coefficient "
             "(another gamma or gear ratio, or counting no pitch heat) scales every E_pitch by "
             "one factor s; the table recomputes the LU/SW crossings of the same runs for "
             "several s (switch speeds along the LU/SW envelope, m/s).", "",
             "| s | " + " | ".join(f"({e}) paper {PAPER_LU_SW[e]:.2g}" for e in envs) + " |",
             "|---" * (len(envs) + 1) + "|"]
    for row in scan:
        cells = [", ".join(f"{v:.3g}" for v in row["crossings"][e]) or "none" for e in envs]
        lines.append(f"| {row['scale']:g} | " + " | ".join(cells) + " |")
    best = _best_scale(scan, envs)
    lines += ["", best, ""]
    return lines


def _best_scale(scan: Sequence[Mapping[str, Any]], envs: Sequence[str]) -> str:
    """Which s puts the lowest crossings closest (log distance) to the paper's, if any."""
    scored = []
    for row in scan:
        miss = [row["miss_factor"][e] for e in envs]
        if any(not math.isfinite(m) for m in miss):
            continue
        scored.append((float(np.mean(np.abs(np.log(miss)))), row["scale"], miss))
    if not scored:
        return ("No scale gives an LU/SW switch in all of (a), (c), (e), (g): no reading of "
                "the pitch heat alone recovers the paper's critical speeds.")
    err, s, miss = min(scored)
    factors = ", ".join(f"({e}) x{m:.2g}" for e, m in zip(envs, miss, strict=True))
    return (f"Closest: s = {s:g}, where the lowest switch misses the paper's by {factors} "
            f"(mean |log| error {err:.2f}).")
