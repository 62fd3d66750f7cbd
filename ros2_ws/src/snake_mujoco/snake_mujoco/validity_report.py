"""`python -m snake_mujoco.validity_report`: run the validity study (validity.py) and write
docs/validity.md with its figures and its table (`make validity`, `make validity QUICK=1`)."""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from snake_model.spec import GAIT_TABLE, LIFTING, PAPER_LU_SW_CRITICAL, SHORT

from snake_mujoco.drive import LIFT_HEIGHT, TRANSITION
from snake_mujoco.model import DT, MU_REF_SPEED, TIMECONST
from snake_mujoco.validity import (
    FULL,
    GAITS3,
    PLANAR_SLIP_SPEED,
    QUICK,
    WITHIN,
    engine_rows,
    organisers,
    run_study,
)

Rows = list[dict[str, Any]]
LAWS = ("viscous", "coulomb")


def write_table(rows: Rows, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    keys = list(rows[0])
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, keys)
        w.writeheader()
        w.writerows(rows)


def read_rows(path: Path) -> Rows:
    """The rows of a study's table (write_table), numbers and flags parsed back."""
    def value(text: str) -> Any:
        if text in ("True", "False"):
            return text == "True"
        try:
            return float(text)
        except ValueError:
            return text

    with open(path, newline="", encoding="utf-8") as f:
        return [{k: value(v) for k, v in row.items()} for row in csv.DictReader(f)]


ENGINES = (("planar viscous", "planar", "viscous"), ("3D viscous", "mujoco", "viscous"),
           ("planar coulomb", "planar", "coulomb"), ("3D coulomb", "mujoco", "coulomb"))


def critical_speeds(rows: Rows) -> dict[str, dict[str, list[float]]]:
    """LU-SW front crossing speeds per environment of each engine under each law (each from
    its own fronts over the study's points; snake_study.fronts.analyse)."""
    from snake_study.fronts import analyse

    out: dict[str, dict[str, list[float]]] = {}
    for label, engine, law in ENGINES:
        sub = engine_rows(rows, engine, law)
        if not sub:
            continue
        an = analyse(sub)
        for env, d in an["envs"].items():
            c = d["crossings"].get("LU-SW")
            out.setdefault(env, {})[label] = c["speeds"] if c else []
    return out


def ranking_agreement(rows: Rows, law: str) -> tuple[int, int]:
    """(agreeing, compared): the (env, alpha, omega) points where the most efficient of the
    three gaits is the same in 3D (``law``, default h) as in the planar engine (same law)."""
    sub = [r for r in rows if r["law"] == law and (not GAIT_TABLE[r["gait"]].lifts
                                                  or r["h"] == LIFT_HEIGHT)]
    groups: dict[tuple, dict[str, Mapping[str, Any]]] = {}
    for r in sub:
        groups.setdefault((r["env"], r["alpha"], r["omega"]), {})[r["gait"]] = r
    agree = total = 0
    for g in groups.values():
        if len(g) < 3:
            continue
        total += 1
        best2 = max(g, key=lambda k: g[k]["efficiency_2d"])
        best3 = max(g, key=lambda k: g[k]["efficiency_3d"])
        agree += best2 == best3
    return agree, total


def _maps(rows: Rows, fig_dir: Path) -> list[str]:
    """Per gait: omega against environment (alpha and h side by side), colour the speed ratio,
    a black ring where both ratios lie within 10 %; one panel per friction law."""
    from snake_study.plots import pyplot, save

    plt = pyplot()
    paths = []
    envs = sorted({r["env"] for r in rows})
    for gait in GAITS3:
        fig, axes = plt.subplots(1, 2, figsize=(11, 0.45 * len(envs) + 2.2), squeeze=False)
        for ax, law in zip(axes[0], LAWS, strict=True):
            sub = [r for r in rows if r["gait"] == gait and r["law"] == law]
            combos = sorted({(r["alpha"], r["h"]) for r in sub})
            for r in sub:
                k = combos.index((r["alpha"], r["h"]))
                y = envs.index(r["env"]) + (k - (len(combos) - 1) / 2) * 0.8 / max(1, len(combos))
                if not r["resolved"]:  # the 3D model's numerical floor is too high here
                    ax.scatter(r["omega"], y, color="0.6", marker="x", s=30)
                    continue
                sc = ax.scatter(r["omega"], y, c=[r["ratio_speed"]], cmap="coolwarm",
                                vmin=0.5, vmax=1.5, s=40, marker="s")
                if r["holds"]:
                    ax.scatter(r["omega"], y, facecolors="none", edgecolors="k", s=110)
            ax.set_xscale("log")
            ax.set_yticks(range(len(envs)), [f"({e})" for e in envs])
            ax.set_xlabel("omega [rad/s]")
            ax.set_title(f"{SHORT[gait]}, 3D {law}: colour speed 3D/planar\nring: speed and "
                         "efficiency within 10 %; grey x: unresolved", fontsize=9)
            if any(r["resolved"] for r in sub):
                fig.colorbar(sc, ax=ax, label="speed 3D / planar")
        paths.append(save(fig, fig_dir / f"validity_map_{SHORT[gait]}.png"))
    return paths


def _organiser_plot(rows: Rows, name: str, fig_dir: Path, threshold: float) -> str:
    from snake_study.plots import GAIT_COLOR, pyplot, save

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), squeeze=False)
    for ax, law in zip(axes[0], LAWS, strict=True):
        for gait in GAITS3:
            sub = [r for r in rows if r["gait"] == gait and r["law"] == law and r["resolved"]]
            q = np.array([r[f"{name}_3d"] for r in sub])
            dev = np.array([max(abs(r["ratio_speed"] - 1), abs(r["ratio_efficiency"] - 1))
                            for r in sub])
            ax.scatter(np.maximum(q, 1e-4), np.maximum(dev, 1e-4), s=14,
                       color=GAIT_COLOR[gait], label=SHORT[gait])
        ax.axhline(WITHIN, color="k", lw=0.8, ls="--")
        if math.isfinite(threshold) and threshold > 0:
            ax.axvline(threshold, color="grey", lw=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(name.replace("_", " "))
        ax.set_ylabel("max |3D/planar - 1| (speed, efficiency)")
        ax.set_title(f"3D {law}", fontsize=9)
        ax.legend(fontsize=8)
    return save(fig, fig_dir / "validity_organiser.png")


def _forces_plot(rows: Rows, fig_dir: Path) -> str:
    from snake_study.plots import GAIT_COLOR, pyplot, save

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for gait in LIFTING:
        sub = [r for r in rows if r["gait"] == gait and r["law"] == "viscous"]
        ax.scatter([r["lift_accel_g_3d"] for r in sub],
                   [r["p_rms_error_settled_3d"] for r in sub], s=14, color=GAIT_COLOR[gait],
                   label=f"{SHORT[gait]} (outside transitions)")
        ax.scatter([r["lift_accel_g_3d"] for r in sub], [r["p_rms_error_3d"] for r in sub],
                   s=14, facecolors="none", edgecolors=GAIT_COLOR[gait],
                   label=f"{SHORT[gait]} (all instants)")
    ax.set_xscale("log")
    ax.set_xlabel("peak lift acceleration / g")
    ax.set_ylabel("RMS(p_3D - p_statics) / (m g)")
    ax.legend(fontsize=8)
    return save(fig, fig_dir / "validity_normal_forces.png")


def _critical_plot(crit: Mapping[str, Mapping[str, list[float]]], fig_dir: Path) -> str:
    from snake_study.plots import pyplot, save

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.5))
    labels = ("paper", *(label for label, _, _ in ENGINES))
    envs = sorted(crit)
    for j, label in enumerate(labels):
        for i, env in enumerate(envs):
            values = ([PAPER_LU_SW_CRITICAL[env]] if label == "paper" and env in
                      PAPER_LU_SW_CRITICAL else crit[env].get(label, []))
            ax.scatter([i + 0.15 * (j - 2)] * len(values), values, marker="os^vD"[j],
                       color=f"C{j}", label=label if i == 0 else None)
    ax.set_xticks(range(len(envs)), [f"({e})" for e in envs])
    ax.set_yscale("log")
    ax.set_ylabel("LU-SW crossing speed [m/s]")
    ax.legend(fontsize=8, ncol=3)
    return save(fig, fig_dir / "validity_critical_speeds.png")


def _medians(sub: Rows, figure: str, key: str, scale: float = 1.0) -> str:
    """'x: median ratio' along ``key`` of the rows ``sub``."""
    values = sorted({r[key] for r in sub})
    return ", ".join(
        f"{v * scale:g}: {np.median([r[f'ratio_{figure}'] for r in sub if r[key] == v]):.2f}"
        for v in values)


def _share(sub: Rows) -> str:
    return f"{sum(r['holds'] for r in sub)} of {len(sub)}" if sub else "-"


def _fmt_speeds(values: Sequence[float]) -> str:
    return ", ".join(f"{v:.3g}" for v in values) if values else "none"


def write_report(rows: Rows, out_md: Path, fig_dir: Path, table: Path, quick: bool,
                 seconds: float, cpu: float | None = None) -> None:
    """docs/validity.md from the study's rows (``seconds`` of wall time, ``cpu`` seconds of
    all its processes)."""
    cpu_note = f", {cpu:.0f} s of CPU in all its processes" if cpu else ""
    figs = _maps(rows, fig_dir)
    lifting = [r for r in rows if GAIT_TABLE[r["gait"]].lifts and r["law"] == "viscous"]
    org = organisers(lifting)  # lateral undulation lifts nothing: every lift measure is 0
    org_all = organisers(rows)
    org_speed = organisers(lifting, figures=("speed",))  # where the speed alone holds
    best = max(org, key=lambda k: org[k]["balanced_accuracy"])
    figs.append(_organiser_plot(rows, best, fig_dir, org[best]["threshold"]))
    figs.append(_forces_plot(rows, fig_dir))
    crit = critical_speeds(rows)
    figs.append(_critical_plot(crit, fig_dir))
    rel = [Path(f).relative_to(out_md.parent) if Path(f).is_relative_to(out_md.parent) else f
           for f in figs]
    lines = ["# Where the planar quasi-static model holds: the 3D counterpart on MuJoCo", "",
             f"Generated by `make validity{' QUICK=1' if quick else ''}` in {seconds:.0f} s "
             f"wall{cpu_note} (MuJoCo {mujoco.__version__}); the rows are in `{table}`. "
             "The 3D model and its defaults are in docs/model.md (the 3D section): time step "
             f"{DT * 1e3:g} ms, contact time constant {TIMECONST * 1e3:g} ms, lift height "
             f"{LIFT_HEIGHT * 1e3:g} mm (varied here), transition {TRANSITION:g} s, Coulomb "
             f"coefficients (mu_x, mu_y) = (c_xo, c_yo) x {MU_REF_SPEED:g} m/s. Nothing of the "
             "3D model was tuned toward the planar one or the paper.", "",
             "## The grid", ""]
    g = QUICK if quick else FULL
    lines += [f"- gaits: {', '.join(SHORT[x] for x in GAITS3)}; environments: "
              f"{', '.join(f'({e})' for e in g.envs)}",
              f"- omega: {', '.join(f'{w:g}' for w in g.omegas)} rad/s (log-spaced); alpha: "
              f"{', '.join(f'{a:g}' for a in g.alphas)} rad; {g.periods:g} periods",
              f"- lift height h: {LIFT_HEIGHT * 1e3:g} mm everywhere; also "
              f"{', '.join(f'{h * 1e3:g}' for h in g.heights if h != LIFT_HEIGHT) or 'none'} mm "
              f"for SW and SL under the {', '.join(g.height_laws)} law in "
              f"{', '.join(f'({e})' for e in g.height_envs) or 'no environment'}"
              + (f" at alpha {', '.join(f'{a:g}' for a in g.height_alphas)} rad"
                 if g.height_alphas else ""),
              f"- the planar engine under the point's law (viscous, or its Coulomb law at slip "
              f"speed {PLANAR_SLIP_SPEED:g} m/s); under Coulomb also the planar viscous "
              "figures", "",
              f"{len(rows)} 3D points, each against the planar engine at the same (gait, "
              "environment, omega, alpha) under the same friction law.", "",
              "## Where the planar figures hold", "",
              "A point holds when both the speed and the efficiency of the planar engine lie "
              f"within {WITHIN:.0%} of the 3D model's. A point is resolved when the 3D model's "
              "numerical floor there, the CM speed of frictionless lateral undulation at the "
              "same omega and alpha (zero in exact arithmetic; MuJoCo's semi-implicit Euler step "
              "lets the horizontal momentum drift by O(dt omega^2)), is under half of that band "
              "of the 3D speed; unresolved points (slippery environments at high omega, where "
              "the net motion is small) are left out of the counts below and of the organiser "
              "search.", "",
              "| gait | law | points | resolved | hold | median speed ratio | "
              "median efficiency ratio |",
              "|---|---|---|---|---|---|---|"]
    for gait in GAITS3:
        for law in LAWS:
            every = [r for r in rows if r["gait"] == gait and r["law"] == law]
            sub = [r for r in every if r["resolved"]]
            if not sub:
                continue
            lines.append(f"| {SHORT[gait]} | {law} | {len(every)} | {len(sub)} | "
                         f"{sum(r['holds'] for r in sub)} | "
                         f"{np.nanmedian([r['ratio_speed'] for r in sub]):.3f} | "
                         f"{np.nanmedian([r['ratio_efficiency'] for r in sub]):.3f} |")
    lines += ["", "Which figure departs, over the resolved points (medians of 3D / planar; the "
              "pitch-work share is that of the 3D E_pitch):", "",
              "| gait | law | speed within 10 % | efficiency within 10 % | E_yaw ratio | "
              "E_pitch ratio | pitch-work share |", "|---|---|---|---|---|---|---|"]
    for gait in GAITS3:
        for law in LAWS:
            sub = [r for r in rows if r["gait"] == gait and r["law"] == law and r["resolved"]]
            if not sub:
                continue
            e_yaw = [(r["E_total_3d"] - r["E_pitch_3d"]) / (r["E_total_2d"] - r["E_pitch_2d"])
                     for r in sub]
            e_pitch = [r["E_pitch_3d"] / r["E_pitch_2d"] for r in sub if r["E_pitch_2d"] > 0]
            work = [r["E_pitch_work_3d"] / r["E_pitch_3d"] for r in sub
                    if r["E_pitch_3d"] > 1e-6 * r["E_total_3d"]]
            lines.append(
                f"| {SHORT[gait]} | {law} | "
                f"{sum(abs(r['ratio_speed'] - 1) <= WITHIN for r in sub)} of {len(sub)} | "
                f"{sum(abs(r['ratio_efficiency'] - 1) <= WITHIN for r in sub)} of {len(sub)} | "
                f"{np.median(e_yaw):.2f} | "
                f"{f'{np.median(e_pitch):.2f}' if e_pitch else '-'} | "
                f"{f'{np.median(work):.2f}' if work else '-'} |")
    lines += ["", "By winding angle and lift height (resolved points that hold, of those "
              "resolved; lift heights for the lifting gaits):", "",
              "| gait | law | " + " | ".join(f"alpha {a:g}" for a in g.alphas) + " | "
              + " | ".join(f"h {h * 1e3:g} mm" for h in g.heights) + " |",
              "|---|---|" + "---|" * (len(g.alphas) + len(g.heights))]
    for gait in GAITS3:
        for law in LAWS:
            sub = [r for r in rows if r["gait"] == gait and r["law"] == law and r["resolved"]]
            if not sub:
                continue
            cells = [_share([r for r in sub if r["alpha"] == a]) for a in g.alphas]
            cells += [_share([r for r in sub if r["h"] == h]) if GAIT_TABLE[gait].lifts
                      else "-" for h in g.heights]
            lines.append(f"| {SHORT[gait]} | {law} | " + " | ".join(cells) + " |")
    coul = [r for r in rows if r["law"] == "coulomb"]
    if coul:
        lines += ["", "### Under Coulomb friction, against the planar viscous figures", "",
                  "What a user of the viscous fronts (the paper's law) meets on a Coulomb "
                  "floor with the same coefficients read at 1 m/s: the 3D Coulomb figures over "
                  "the planar viscous ones (resolved points).", "",
                  "| gait | resolved | hold | median speed ratio | median efficiency ratio |",
                  "|---|---|---|---|---|"]
        for gait in GAITS3:
            sub = [r for r in coul if r["gait"] == gait and r["resolved"]]
            if sub:
                lines.append(
                    f"| {SHORT[gait]} | {len(sub)} | {sum(r['holds_viscous'] for r in sub)} | "
                    f"{np.nanmedian([r['ratio_speed_viscous'] for r in sub]):.3f} | "
                    f"{np.nanmedian([r['ratio_efficiency_viscous'] for r in sub]):.3f} |")
    lines += ["", *[f"![{Path(f).stem}]({f})" for f in rel[:3]], "",
              "## The quantity that organises the map", "",
              "Each candidate q is tried as a classifier: q <= q* where the planar figures "
              "hold. Balanced accuracy (the mean of the two classes' hit rates; 0.5 is a coin), "
              "over the lifting gaits under the viscous law (lateral undulation lifts nothing, "
              "so every lift measure is zero there and would win by it alone), and over every "
              "resolved point:", "",
              "| candidate | what it is | SW, SL viscous | threshold q* | all points | SW, SL "
              "viscous, speed alone | its q* |",
              "|---|---|---|---|---|---|---|"]
    what = {"lift_work_share": "the lifts' potential energy (m g h / 2 per raised end "
                               "point) over the planar E_total",
            "lift_accel_g": "peak vertical acceleration of the lift reference / g",
            "h_omega2_g": "h omega^2 / g", "froude": "omega^2 (2 l) / g",
            "inertia_friction": "omega m / c_y,i = omega / (c_yo g)"}
    for name, d in sorted(org.items(), key=lambda kv: -kv[1]["balanced_accuracy"]):
        lines.append(f"| `{name}` | {what[name]} | {d['balanced_accuracy']:.2f} | "
                     f"{d['threshold']:.3g} | {org_all[name]['balanced_accuracy']:.2f} | "
                     f"{org_speed[name]['balanced_accuracy']:.2f} | "
                     f"{org_speed[name]['threshold']:.3g} |")
    lines += ["", "Per gait and figure (viscous, resolved points): the median ratio 3D / "
              "planar along each axis of the grid, and the candidate that best separates the "
              "points where that figure alone holds (balanced accuracy, threshold):", "",
              "| gait | figure | by omega [rad/s] | by alpha [rad] | by h [mm] (alpha 1) | best "
              "candidate |", "|---|---|---|---|---|---|"]
    for gait in LIFTING:
        sub = [r for r in lifting if r["gait"] == gait and r["resolved"]]
        if not sub:
            continue
        for figure in ("speed", "efficiency"):
            o = organisers(sub, figures=(figure,))
            name = max(o, key=lambda k: o[k]["balanced_accuracy"])
            lines.append(
                f"| {SHORT[gait]} | {figure} | {_medians(sub, figure, 'omega')} | "
                f"{_medians(sub, figure, 'alpha')} | "
                f"{_medians([r for r in sub if r['alpha'] == 1.0], figure, 'h', 1e3)} | "
                f"`{name}` {o[name]['balanced_accuracy']:.2f} at {o[name]['threshold']:.3g} |")
    lines += ["", f"![organiser]({rel[3]})", "",
              "## Normal forces against the statics", "",
              "RMS over links and instants of p_3D - p_statics (the planar equilibrium of the "
              "reference shape and mask), in m g; 'outside transitions' leaves out the instants "
              "when an end point rises or descends.", "", f"![normal forces]({rel[4]})", "",
              "## Critical speeds (LU-SW front crossings)", "",
              "From the fronts of each engine over this grid's points (snake_study.fronts), so "
              "only as fine as the grid; the paper's values are sec V.D.1's.", "",
              "| env | paper | " + " | ".join(label for label, _, _ in ENGINES) + " |",
              "|---|---|" + "---|" * len(ENGINES)]
    for env in sorted(crit):
        paper = PAPER_LU_SW_CRITICAL.get(env)
        lines.append(f"| ({env}) | {paper if paper else '-'} | " + " | ".join(
            _fmt_speeds(crit[env].get(label, [])) for label, _, _ in ENGINES) + " |")
    lines += ["", f"![critical speeds]({rel[5]})", "", "## Gait ranking", ""]
    for law in LAWS:
        agree, total = ranking_agreement(rows, law)
        if total:
            lines.append(f"- 3D {law}: the most efficient gait is the planar {law} engine's "
                         f"at {agree} of {total} (environment, alpha, omega) points.")
    lines += ["", "## What this shows and what it cannot", "", *reading(rows), *SHOWS, ""]
    out_md.parent.mkdir(parents=True, exist_ok=True)
    out_md.write_text("\n".join(lines), encoding="utf-8")


def _by_height(rows: Rows, heights: Sequence[float], ratio) -> str:
    """'h mm: median ratio(row)' over the rows at each lift height."""
    return ", ".join(f"{h * 1e3:g} mm: {np.median([ratio(r) for r in rows if r['h'] == h]):.2f}"
                     for h in heights)


def reading(rows: Rows) -> list[str]:
    """One line per lifting gait under the viscous law: which figure departs and why, from
    the rows (the energy terms of both engines)."""
    out = []
    for gait in LIFTING:
        sub = [r for r in rows if r["gait"] == gait and r["law"] == "viscous" and r["resolved"]]
        if not sub:
            continue
        speed = sum(abs(r["ratio_speed"] - 1) <= WITHIN for r in sub)
        eff = sum(abs(r["ratio_efficiency"] - 1) <= WITHIN for r in sub)
        e_yaw = np.median([(r["E_total_3d"] - r["E_pitch_3d"]) / (r["E_total_2d"]
                                                                 - r["E_pitch_2d"]) for r in sub])
        e_pitch = np.median([r["E_pitch_3d"] / r["E_pitch_2d"] for r in sub])
        work = np.median([r["E_pitch_work_3d"] / r["E_pitch_3d"] for r in sub])
        out.append(
            f"- {SHORT[gait]}, viscous: the planar speed is within 10 % at {speed} of {len(sub)} "
            f"resolved points, the efficiency at {eff}. In 3D E_yaw is {e_yaw:.2f} times the "
            f"planar one and E_pitch {e_pitch:.2f} times (medians), {100 * work:.0f} % of it the "
            "pitch servos' mechanical work, which the planar model, whose pitch joints do not "
            "move, cannot have: its E_pitch is the heat of holding torques, 1/omega at low "
            "omega, while lifting work is paid per lift.")
        at_one = [r for r in sub if r["alpha"] == 1.0]
        heights = sorted({r["h"] for r in at_one})
        if len(heights) > 1:
            e_yaw_h = _by_height(at_one, heights, lambda r: (r["E_total_3d"] - r["E_pitch_3d"])
                                 / (r["E_total_2d"] - r["E_pitch_2d"]))
            e_pitch_h = _by_height(at_one, heights, lambda r: r["E_pitch_3d"] / r["E_pitch_2d"])
            out.append(
                f"  Along the lift height (alpha 1): E_yaw 3D / planar {e_yaw_h}; E_pitch "
                f"{e_pitch_h}"
                + ". E_yaw growing with h, faster than linearly, is what gravity on tilted yaw "
                "axes would give (a sloped link tilts the yaw hinge behind it, so part of the "
                "lifted weight's torque falls on yaw servos, whose heat goes as the torque "
                "squared); the planar model, whose yaw axes are vertical, cannot have it. This "
                "reading fits the scaling but is not isolated by a separate experiment here.")
    return out


SHOWS = [
    "- Lateral undulation under the viscous law is the limit where both models must agree "
    "(every link grounded, p = m g): its ratios measure the 3D model's own discretisation "
    "and servo error (docs/model.md: below 1 % at the default step).",
    "- For the lifting gaits the ratios carry what the planar model leaves out: the lift's "
    "dynamics (normal forces far from the statics during and after a transition, the pitch "
    "servos' mechanical work, which joins E_pitch in 3D), links that slope instead of being "
    "lifted by an infinitesimal height, and the floor's compliance choosing among the "
    "statically indeterminate load distributions where the planar model takes the "
    "minimum-norm one.",
    "- The Coulomb rows compare the 3D model's Coulomb contact (MuJoCo's pair friction, a "
    "velocity-level constraint solve) with the planar engine's regularised Coulomb law "
    "(tanh(v / epsilon) at the slip speed above): like for like in the law, so their ratios "
    "isolate the quasi-static vertical model, but they also carry the planar law's "
    "regularisation bias, which docs/model.md measures (speed within 1e-3 of the epsilon -> 0 "
    "limit at this epsilon, energies of the near-sticking gaits, LU and SL, well above it), "
    "so their efficiency ratios bound the 3D effect less tightly than their speed ratios. The "
    "ratios against the planar viscous figures compare two laws, not two models of one: they "
    "depend on the chosen coefficients (c_o times a reference slip speed) and show whether the "
    "ranking and the critical speeds survive a change of law.",
    "- It cannot say which model is closer to a real robot: no measurement enters. Servo "
    "stiffness, lift height and transition time are assumptions of the 3D model (documented "
    "defaults, h varied here); the grid is coarse (a few omega per decade), so the critical "
    "speeds are located only to within a grid step, and omega below 1 rad/s is left out "
    "because a 3D run costs 1/omega (so are the paper's LU-SW critical speeds of (a), (c), "
    "(e), (g), 6.5e-3 to 5e-2 m/s, which lie below the speeds this grid reaches).",
]


def _cpu_seconds() -> float:
    """User and system CPU seconds of this process and its finished workers."""
    import resource

    own, kids = (resource.getrusage(w) for w in (resource.RUSAGE_SELF,
                                                  resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="validity", description=__doc__)
    p.add_argument("--quick", action="store_true", help="the small grid (under 2 minutes)")
    p.add_argument("--out", default="docs/validity.md", help="the markdown report")
    p.add_argument("--figures", default="docs/figures", help="folder of the figures")
    p.add_argument("--table", default="runs/validity/validity.csv", help="the rows (CSV)")
    p.add_argument("--workers", type=int, default=2, help="processes (2)")
    p.add_argument("--from-table", action="store_true",
                   help="write the report from the rows already in --table (no runs)")
    p.add_argument("--study-seconds", type=float,
                   help="with --from-table: the study's own run time, for the report")
    p.add_argument("--study-cpu", type=float,
                   help="with --from-table: the study's own CPU seconds, for the report")
    a = p.parse_args(argv)
    if not 1 <= a.workers <= 64:
        sys.stderr.write(f"validity: error: --workers must be in [1, 64]; got {a.workers}\n")
        return 2
    start = time.monotonic()
    if a.from_table:
        rows = read_rows(Path(a.table))
    else:
        rows = run_study((QUICK if a.quick else FULL).points(), a.workers)
        write_table(rows, Path(a.table))
    seconds = (a.study_seconds if a.from_table and a.study_seconds is not None
               else time.monotonic() - start)
    cpu = a.study_cpu if a.from_table else _cpu_seconds()
    write_report(rows, Path(a.out), Path(a.figures), Path(a.table), a.quick, seconds, cpu)
    print(f"validity: {len(rows)} points in {time.monotonic() - start:.0f} s; wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
