"""Markdown results report for a sweep table: figures plus the sec V.D claims with verdicts.

Every verdict is computed from the table through ``fronts.analyse``; only the paper's claims
(numbers, environment lists) and the tolerances below are fixed here.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from snake_model.spec import END_LINKS, PAPER_LU_SW_CRITICAL

from snake_study.coulomb_report import coulomb_section
from snake_study.energy_readings import under_reading
from snake_study.fronts import (
    MIN_BAND_DECADES,
    Rows,
    analyse,
    load_table,
    summary_lines,
)
from snake_study.plots import plot_all
from snake_study.reading_report import has_energy_terms, reading_section
from snake_study.sweep import worker_init
from snake_study.where_we_differ import (
    density_section,
    end_links_section,
    pitch_reading_section,
)

# A crossing "about" the paper's speed: within this factor of it.
SPEED_FACTOR = 2.0
# "1/4 to 1/2": the SW/SL ratio of c_yo-doubling improvements, widened by 25% either side.
GAIN_RATIO_BAND = (0.25 / 1.25, 0.5 * 1.25)
LU_SW_CRITICAL = PAPER_LU_SW_CRITICAL

Claim = dict[str, str]

# What the tables below show, in words: written from the full study of this revision (1,500
# samples, seed 2026) and quoting no number. Reread it against the tables when the model or the
# sampling changes.
DISCUSSION = [
    "What the evidence says (details in *Where we differ, and why*; under the default `joint` "
    "reading of eq 41 unless said):",
    "",
    "- **Lateral undulation wins at the lowest speeds in every environment.** Its friction "
    "torques scale with omega, so its energy per distance falls without bound as omega falls. "
    "The lifting gaits pay pitch heat that grows as 1/omega, so their slow runs are dominated "
    "and their fronts stop at a lowest speed. That is why our LU/SW critical speeds sit above "
    "the paper's, and why LU still beats SW at the low end of (b), (d) and (f). The order of "
    "the critical speeds across (a), (c), (e), (g) is the paper's.",
    "- **Sample density is not the cause.** Adding log-uniform omega samples extends the LU "
    "fronts to lower speeds but leaves the low ends of the SW and SL fronts, and the switch "
    "speeds, about where they were.",
    "- **The end-link convention is the largest single lever.** Under `zero` or `single` the "
    "sidewinding pitch energy drops several-fold, and sidewinding then beats sinus-lifting at "
    "low speed in several environments. Under the default `serpenoid` convention, "
    "sinus-lifting is above sidewinding almost everywhere.",
    "- **No reading of the pitch heat alone recovers the paper's critical speeds.** Scaling the "
    "pitch heat down moves the switches towards the paper's values but not onto them.",
    "- **What the model does reproduce:** E_pitch/E_total is larger for SW than for SL and falls "
    "with speed, and doubling c_yo helps SW a fraction of what it helps SL.",
    "- **The `motor` reading of eq 41** (every heat term divided by r_m^2, the yaw heat "
    "included) brings the LU/SW critical speeds of (a), (c), (e) and (g) within the tolerance "
    "of the paper's and gives (h) its two crossings. It breaks the order of the critical "
    "speeds and the c_yo-doubling ratio, and the SL/SW claims still differ. In (a) the switch "
    "sits at the slowest sidewinding run sampled, so it is bounded, not resolved. This is "
    "evidence that the paper's figures are closer to what a code applying the gear ratio twice "
    "gives; it cannot show which formula the paper used (*The two readings of eq 41*).",
]


def _claim(cid: str, text: str, fig: str, ours: str, ok: bool | None) -> Claim:
    verdict = "no data" if ok is None else ("holds" if ok else "differs")
    return {"id": cid, "claim": text, "figure": fig, "ours": ours, "verdict": verdict}


def _pair(an: Mapping[str, Any], env: str, pair: str) -> dict[str, Any] | None:
    c = an["envs"].get(env, {}).get("crossings", {}).get(pair)
    return c if c and c["envelope"] else None


def _winners(c: Mapping[str, Any]) -> list[str]:
    """Winners along the pair's joint envelope, slow to fast (a gait counts where its front
    is defined, so a gait that alone reaches some speeds wins there)."""
    return [w for _, _, w in c["envelope"]]


def _fmt_pair(env: str, c: Mapping[str, Any] | None) -> str:
    if c is None:
        return f"({env}) no data"
    sw = ", ".join(f"{v:.2g}" for v in c["switches"]) or "none"
    sp = ", ".join(f"{v:.2g}" for v in c["speeds"]) or "none"
    overlap = "no overlap" if not c["bands"] else f"crossings in the overlap {sp}"
    return f"({env}) switches {sw} ({'/'.join(_winners(c))}); {overlap}"


def _all(results: Sequence[bool | None]) -> bool | None:
    """False if any part differs; else None if any part lacks data; else True."""
    if any(r is False for r in results):
        return False
    return None if not results or any(r is None for r in results) else True


def _band_claim(an: Mapping[str, Any], cid: str, text: str, envs: str, pair: str,
                want: Sequence[str]) -> Claim:
    got = {e: _pair(an, e, pair) for e in envs}
    oks = [None if c is None else _winners(c) == list(want) for c in got.values()]
    ours = "; ".join(_fmt_pair(e, c) for e, c in got.items())
    return _claim(cid, text, "fig13_fronts", ours, _all(oks))


def evaluate_claims(an: Mapping[str, Any]) -> list[Claim]:
    """The sec V.D claims, each with our numbers and a holds/differs/no data verdict."""
    out: list[Claim] = []
    for env, v in LU_SW_CRITICAL.items():
        c = _pair(an, env, "LU-SW")
        ok = None
        if c is not None:
            sp = c["switches"]
            ok = (len(sp) == 1 and _winners(c) == ["LU", "SW"]
                  and abs(math.log(sp[0] / v)) <= math.log(SPEED_FACTOR))
        out.append(_claim(f"LU-SW-{env}", f"({env}) one LU/SW crossing near {v:.2g} m/s, "
                          "LU better below", "fig13_fronts", _fmt_pair(env, c), ok))
    out.append(_band_claim(an, "LU-SW-bdf", "SW beats LU at all speeds in b, d, f", "bdf",
                           "LU-SW", ["SW"]))
    out.append(_band_claim(an, "LU-SW-h", "(h) two LU/SW crossings, LU wins the middle band",
                           "h", "LU-SW", ["SW", "LU", "SW"]))
    out.append(_band_claim(an, "SL-SW-aceg", "one SL/SW crossing in a, c, e, g, SL better "
                           "below it", "aceg", "SL-SW", ["SL", "SW"]))
    out.append(_band_claim(an, "SL-SW-d", "(d) two SL/SW crossings, SL better in the middle",
                           "d", "SL-SW", ["SW", "SL", "SW"]))
    out.append(_band_claim(an, "SL-SW-fh", "one SL/SW crossing in f and h (low speed, SL "
                           "better below)", "fh", "SL-SW", ["SL", "SW"]))
    lows = [c["switches"][0] if c and c["switches"] else None
            for c in (_pair(an, e, "LU-SW") for e in LU_SW_CRITICAL)]
    ok = None if None in lows else all(a < b for a, b in zip(lows, lows[1:], strict=False))
    out.append(_claim("LU-SW-order", "the LU/SW critical speed rises as c_xo/c_yo falls: "
                      "(a) < (c) < (e) < (g)", "fig13_fronts",
                      ", ".join(f"({e}) {v:.2g}" if v else f"({e}) -"
                                for e, v in zip(LU_SW_CRITICAL, lows, strict=True)), ok))
    best, oks = [], []
    for env in "abcdefgh":
        d = an["envs"].get(env)
        want = "SL" if env in "gh" else "SW"
        got = d["best_common"] if d else None
        best.append(f"({env}) {got or '-'} ({d['best_coverage'] if d else '-'} over all speeds)")
        oks.append(None if got is None else got == want)
    out.append(_claim("best-overall", "SL most efficient overall in g, h (large friction "
                      "ratio), SW elsewhere (gait winning the widest span of the speeds all "
                      "three gaits reach)", "fig13_fronts", ", ".join(best), _all(oks)))
    out += _pitch_claims(an)
    out.append(_gain_claim(an))
    return out


def _ratio(x: float) -> str:
    """A pitch-energy share: three decimals, or two significant digits below 0.0005."""
    return f"{x:.3f}" if not 0 <= x < 5e-4 else f"{x:.2g}"


def _pitch_claims(an: Mapping[str, Any]) -> list[Claim]:
    sw, sl = an["pitch_trend"].get("SW", {}), an["pitch_trend"].get("SL", {})
    common = sorted(set(sw) & set(sl))
    larger = [sw[e]["median_ratio"] > sl[e]["median_ratio"] for e in common]
    ours = ", ".join(f"({e}) {_ratio(sw[e]['median_ratio'])} vs {_ratio(sl[e]['median_ratio'])}"
                     for e in common)
    first = _claim("pitch-larger", "E_pitch/E_total on the fronts larger for SW than SL "
                   "(median per environment)", "fig14_pitch_ratio", ours or "-",
                   all(larger) if common else None)
    rhos = {g: [v["spearman_speed"] for v in d.values() if math.isfinite(v["spearman_speed"])]
            for g, d in (("SW", sw), ("SL", sl))}
    med = {g: float(np.median(r)) if r else math.nan for g, r in rhos.items()}
    ok = None if any(math.isnan(m) for m in med.values()) else all(m < 0 for m in med.values())
    second = _claim("pitch-falls", "E_pitch/E_total falls with speed in both gaits (median "
                    "Spearman rho over environments < 0)", "fig14_pitch_ratio",
                    ", ".join(f"{g} rho {m:.2f}" for g, m in med.items()), ok)
    return [first, second]


def _gain_claim(an: Mapping[str, Any]) -> Claim:
    parts, oks = [], []
    lo, hi = GAIN_RATIO_BAND
    for pair, gains in an["cyo_doubling"].items():
        sw, sl = gains.get("SW", {}).get("median"), gains.get("SL", {}).get("median")
        if sw is None or sl is None or not (math.isfinite(sw) and math.isfinite(sl)):
            parts.append(f"{pair}: n/a")
            oks.append(None)
            continue
        if sl <= 1:
            parts.append(f"{pair}: SW x{sw:.3g}, SL x{sl:.3g} (SL does not improve)")
            oks.append(False)
            continue
        r = (sw - 1) / (sl - 1)
        parts.append(f"{pair}: SW x{sw:.3g}, SL x{sl:.3g}, ratio of gains {r:.2f}")
        oks.append(lo <= r <= hi)
    return _claim("cyo-doubling", "doubling c_yo (e->g, f->h) improves SW 1/4 to 1/2 as much "
                  "as SL (median front efficiency gain - 1)", "fig17_fronts_by_gait",
                  "; ".join(parts) or "-", _all(oks))


def check_case_pitch_energy() -> dict[str, float]:
    """E_pitch of the paper's check case under each end-link convention."""
    from snake_model.engine.simulation import Case, simulate
    return {conv: simulate(Case("sidewinding", 1.0, 5.0, 0.1, 0.5, end_links=conv)).E_pitch
            for conv in END_LINKS}


def differences(rows: Rows, dense: Rows | None, end_links: Mapping[str, Rows] | None,
                an: Mapping[str, Any] | None = None) -> list[str]:
    """The 'where we differ, and why' sections (see where_we_differ.py); ``an`` is the
    analysis of ``rows``, if already made."""
    lines = ["## Where we differ, and why", ""]
    if dense:
        lines += density_section(rows, dense, an)
    if end_links:
        lines += end_links_section(rows, end_links, check_case_pitch_energy(), an)
    lines += pitch_reading_section(rows)
    return lines


def _samples(rows: Rows) -> str:
    """How many (omega, alpha) samples each gait/environment has: 'N' or 'N-M'."""
    per: dict[tuple[Any, Any], set[tuple[Any, Any]]] = {}
    for r in rows:
        per.setdefault((r.get("gait"), r.get("env")), set()).add((r.get("omega"),
                                                                   r.get("alpha")))
    sizes = sorted({len(v) for v in per.values()}) or [0]
    return f"{sizes[0]:,}" if len(sizes) == 1 else f"{sizes[0]:,}-{sizes[-1]:,}"


def write_results_report(table: str | os.PathLike[str] | Rows, out_md: str | os.PathLike[str],
                         fig_dir: str | os.PathLike[str], fmt: str = "png",
                         dense: str | os.PathLike[str] | None = None,
                         end_links: Mapping[str, str | os.PathLike[str]] | None = None,
                         engine: str | None = None,
                         coulomb: Sequence[str | os.PathLike[str]] = (),
                         coulomb_viscous: Sequence[str | os.PathLike[str]] = (),
                         coulomb_epsilon: Sequence[str | os.PathLike[str]] = ()
                         ) -> list[Claim]:
    """Write the markdown report (figures embedded, claims table, and the evidence on where
    and why we differ: extra ``dense`` samples, SW/SL tables under other ``end_links``
    conventions); returns the claims, each with its verdict under the ``joint`` reading and,
    computed from the same rows, under ``motor`` (``ours_motor``, ``verdict_motor``). The
    tables' rows of ``engine`` are read (fronts.load_table; None: the one engine a table holds).
    ``coulomb`` (tables under Coulomb friction), ``coulomb_viscous`` (the viscous law on
    their samples) and ``coulomb_epsilon`` (samples at several slip speeds) add the section on
    Coulomb friction (coulomb_report)."""
    rows = load_table(table, engine) if isinstance(table, (str, os.PathLike)) else table
    if isinstance(coulomb_epsilon, str | os.PathLike):
        coulomb_epsilon = [coulomb_epsilon]  # one table
    with cf.ProcessPoolExecutor(max_workers=2, initializer=worker_init,
                                initargs=(os.getpid(),)) as pool:  # the figures, meanwhile
        return _write(rows, table, pool, out_md, fig_dir, fmt, dense, end_links, coulomb,
                      coulomb_viscous, coulomb_epsilon)


def _write(rows: Rows, table: str | os.PathLike[str] | Rows, pool: cf.Executor,
           out_md: str | os.PathLike[str], fig_dir: str | os.PathLike[str], fmt: str,
           dense: str | os.PathLike[str] | None,
           end_links: Mapping[str, str | os.PathLike[str]] | None,
           coulomb: Sequence[str | os.PathLike[str]] = (),
           coulomb_viscous: Sequence[str | os.PathLike[str]] = (),
           coulomb_epsilon: Sequence[str | os.PathLike[str]] = ()) -> list[Claim]:
    """write_results_report's work, the two readings' figures drawn in ``pool``."""
    an = analyse(rows)
    figs_job = pool.submit(plot_all, rows, fig_dir, fmt, analysis=an)
    claims = evaluate_claims(an)
    motor_rows = under_reading(rows, "motor") if has_energy_terms(rows) else None
    an_m = analyse(motor_rows) if motor_rows else None
    motor_job = (pool.submit(plot_all, motor_rows, fig_dir, fmt, analysis=an_m,
                             suffix="_motor") if an_m is not None else None)
    for c, m in zip(claims, evaluate_claims(an_m) if an_m else [None] * len(claims),
                    strict=True):
        c["ours_motor"] = m["ours"] if m else "-"
        c["verdict_motor"] = m["verdict"] if m else "no data"
    md = Path(out_md)
    md.parent.mkdir(parents=True, exist_ok=True)
    src = table if isinstance(table, (str, os.PathLike)) else "(rows)"
    dense_rows = load_table(dense) if dense else None
    verdicts = [c["verdict"] for c in claims]
    held = [c["claim"] for c in claims if c["verdict"] == "holds"]
    held_m = sum(c["verdict_motor"] == "holds" for c in claims)
    lines = ["# Sec V.D reproduction: gaits in eight friction environments", "",
             "Generated by `make sweep` (`snake_study.cli.report`) from the sweep "
             "tables; every number and verdict below is computed from them, nothing is typed "
             "in.", "",
             f"Table: `{src}`, {len(rows)} rows, "
             f"{sum(r.get('status') == 'ok' for r in rows)} with status ok, "
             f"{_samples(rows)} (omega, alpha) samples per gait and environment (the paper: "
             "1,500). Model and conventions: docs/model.md.", "",
             "## Summary", "",
             f"Under the default (`joint`) reading of eq 41, {verdicts.count('holds')} of "
             f"{len(claims)} claims of sec V.D hold, {verdicts.count('differs')} differ, "
             f"{verdicts.count('no data')} lack data. Holding: " + "; ".join(held) + ". "
             f"Under the `motor` reading (*The two readings of eq 41*), {held_m} of "
             f"{len(claims)} hold.", "",
             *DISCUSSION, "",
             "## Claims", "",
             "| claim | figure | ours (joint) | verdict (joint) | ours (motor) | "
             "verdict (motor) |", "|---|---|---|---|---|---|"]
    for c in claims:
        lines.append(f"| {c['claim']} | {c['figure']} | {c['ours']} | **{c['verdict']}** | "
                     f"{c['ours_motor']} | **{c['verdict_motor']}** |")
    lines += ["", f"Tolerances: crossing speeds within a factor {SPEED_FACTOR:g}; gain ratio "
              f"in [{GAIN_RATIO_BAND[0]:.2f}, {GAIN_RATIO_BAND[1]:.3g}]. Two gaits are compared "
              "along their joint envelope: each front is piecewise linear on log-log axes "
              "between its points, and where only one gait's front reaches a speed that gait "
              "wins there. *Switches* are the speeds where the winner changes (bands narrower than "
              f"{MIN_BAND_DECADES:g} decades, where fronts interleave at the samples' "
              "resolution, go to their neighbours); *crossings in the overlap* are where the "
              "two curves intersect inside their common speed range.", ""]
    diff = differences(rows, dense_rows, {k: load_table(v) for k, v in (end_links or {}).items()},
                       an)
    if motor_job is not None:
        an_md = (analyse(motor_rows + under_reading(dense_rows, "motor"))
                 if dense_rows and has_energy_terms(dense_rows) else None)
        lines += reading_section(an, an_m, claims, rows, an_md,
                                 {k: os.path.relpath(v, md.parent) for k, v in
                                  motor_job.result().items()})
    lines += diff
    if coulomb:
        lines += coulomb_section(
            claims, [r for t in coulomb for r in load_table(t)],
            [r for t in coulomb_viscous for r in load_table(t)] or None, evaluate_claims,
            [r for t in coulomb_epsilon for r in load_table(t)] or None)
    lines += ["## Figures", ""]
    for name, path in figs_job.result().items():
        rel = os.path.relpath(path, md.parent)
        lines += [f"![{name}]({rel})", ""]
    lines += ["## Per-environment summary", "", "```", *summary_lines(an), "```", ""]
    md.write_text("\n".join(lines), encoding="utf-8")
    return claims
