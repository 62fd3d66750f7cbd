"""What the energy monitor knows of one run, without rclpy: the energy ledger over the joint
states, the CM track, the gait segments, the end of the run and the summary.

The energy monitor node feeds it decoded messages; tests feed it numbers.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from snake_model.energy import (
    DEFAULT_READING,
    EnergyAccumulator,
    PitchWorkEnergy,
    RunFigures,
    check_reading,
)
from snake_model.spec import GAIT_TABLE, paper_rule, run_time
from snake_ros_common.run_checks import GRID_TOL, StepLedger, grid_time, run_faults

MAX_FAULTS = 20  # distinct fault lines kept (each is counted apart)


def write_json(path: Path, obj: dict[str, Any]) -> None:
    """``obj`` as one JSON line, replacing ``path`` atomically."""
    tmp = path.with_suffix('.json.tmp')
    tmp.parent.mkdir(parents=True, exist_ok=True)
    tmp.write_text(json.dumps(obj) + '\n')
    tmp.replace(path)


@dataclass(frozen=True)
class GaitSegment:
    """The gait from a step on, as the first YawTargets of the segment gave it."""

    step: int
    gait: str
    alpha: float
    omega: float
    T: float
    k_phi: float
    lift_phase: float = 0.0  # lifting pattern (lifting_patterns): 0 and 1, the paper's rule
    lift_windows: int = 1

    @classmethod
    def of_targets(cls, m: Any) -> GaitSegment:
        """The labels of a YawTargets message (or anything with its fields)."""
        return cls(int(m.step), m.gait, m.alpha, m.omega, m.t_shape, m.k_phi, m.lift_phase,
                   int(m.lift_windows))

    @property
    def labels(self) -> tuple:
        return (self.gait, self.alpha, self.omega, self.T, self.k_phi, self.lift_phase,
                self.lift_windows)

    def record(self) -> dict[str, Any]:
        """The segment as a run-time change lists it: the lifting pattern's fields only where
        it is not the paper's rule."""
        out = vars(self).copy()
        if self.pattern == 'paper':
            del out['lift_phase'], out['lift_windows']
        else:
            out['pattern'] = self.pattern
        return out

    @property
    def pattern(self) -> str:
        """'paper' for the paper's criterion of the gait, else 'family' (as optimize's table)."""
        info = GAIT_TABLE.get(self.gait)
        if info is None:
            return 'family'
        paper = not info.lifts or (paper_rule(self.lift_phase, self.lift_windows)
                                   and self.k_phi == info.k_phi)
        return 'paper' if paper else 'family'


class RunMonitor:
    """Energies (eqs 41-42 under ``reading``), CM displacement and the end of a run.

    The run ends at sim time ``duration`` (> 0), else after ``periods`` (> 0) periods of the
    first gait's omega, else never. ``ended`` tells when the joint-state sample at the end has
    come in and the CM sample of the same stamp too.
    """

    def __init__(self, links: int, reading: str = DEFAULT_READING, duration: float = 0.0,
                 periods: float = 0.0, control_period: float = 0.0,
                 mode: str = 'lockstep') -> None:
        self.links, self.reading = links, check_reading(reading)
        self.periods, self.dt, self.mode = periods, control_period, mode
        self.faults: list[str] = []  # what makes the run not clean, as seen here
        self.ledger = StepLedger()
        self.fallback_at: set[int] = set()
        self.infeasible_at: set[int] = set()
        self.cm_samples = 0
        self.cm_every = 1  # control steps between CM samples (the simulator's view rate)
        self.t_end: float | None = duration if duration > 0 else None
        self.energy = EnergyAccumulator(links - 1)
        self.segments: list[GaitSegment] = []
        self.friction: tuple[float, float, str] | None = None  # c_xo, c_yo, law
        self.fallback_steps = 0
        self.cm: dict[int, tuple[float, float]] = {}
        self.cm_start: tuple[float, float] | None = None
        self.cm_latest: tuple[float, float] | None = None
        self.end_stamp: int | None = None  # ns stamp of the joint-state sample at t_end

    # --- inputs ---
    def fault(self, why: str) -> bool:
        """Record a fault (once per line); True when it is new."""
        if why in self.faults or len(self.faults) >= MAX_FAULTS:
            return False
        self.faults.append(why)
        return True

    def on_command(self, topic: str, step: int, raw: bytes) -> str | None:
        """Any command message (its step and bytes): a second, different one for a step is a
        conflict, whoever sent it (returns why)."""
        why = self.ledger.add(topic, step, raw)
        self.ledger.prune_below(self.energy.samples)
        return why

    def on_torques(self, step: int, solved: bool) -> None:
        if not solved:
            self.infeasible_at.add(int(step))

    def _on_grid(self, what: str, i: int, stamp_ns: int) -> None:
        """ValueError (and a fault) unless sample i of ``what`` is stamped on the step grid."""
        if self.dt <= 0:
            return
        want = grid_time(i, self.dt, self.t_end if self.mode == 'lockstep' else None)
        if abs(stamp_ns * 1e-9 - want) > GRID_TOL:
            self.fault(f'{what} off the step grid (sample {i} stamped {stamp_ns * 1e-9:.9f} s, '
                       f'not {want:.9f} s): another publisher? run not clean')
            raise ValueError(f'header.stamp: {stamp_ns * 1e-9:.9f} s is not sample {i} of the '
                             f'step grid ({want:.9f} s)')

    def changes_gait(self, seg: GaitSegment) -> bool:
        """True when a YawTargets after the first carries other gait labels than the current
        segment (only those are validated whole: changes are rare)."""
        last = self.segments[-1] if self.segments else None
        return last is not None and last.labels != seg.labels

    def on_targets(self, seg: GaitSegment) -> None:
        """A YawTargets: opens a segment at step 0 or when the gait or its parameters change."""
        if not (math.isfinite(seg.omega) and seg.omega > 0):
            return
        if not (math.isfinite(seg.lift_phase) and seg.lift_windows >= 1):
            raise ValueError(f'lift_phase, lift_windows: {seg.lift_phase!r}, '
                             f'{seg.lift_windows!r} (a finite phase, at least 1 window)')
        last = self.segments[-1] if self.segments else None
        if last is None:
            if seg.step != 0:
                return
        elif last.labels == seg.labels or seg.step <= last.step:
            return
        self.segments.append(seg)
        if self.t_end is None and self.periods > 0:
            self.t_end = run_time(self.periods, seg.omega)

    def on_normal_forces(self, fallback: bool, c_xo: float, c_yo: float,
                         friction: str = 'viscous', step: int | None = None) -> None:
        if self.friction is None:
            self.friction = (c_xo, c_yo, friction or 'viscous')
        if step is None:
            self.fallback_steps += bool(fallback)
        elif fallback and step not in self.fallback_at:  # a step counts once
            self.fallback_at.add(int(step))
            self.fallback_steps += 1

    def on_cm(self, stamp_ns: int, x: float, y: float) -> None:
        """A CM sample (ValueError when not finite or off the grid). The CM goes out at the
        simulator's view rate: at t_0, every m-th step after it and at the closing state; m is
        read off the second sample (the first one after t_0), and every later sample i must be
        stamped t_{i m}, but for the closing one: the first step at or past t_end, before the
        next view."""
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError('pose.position: non-finite')
        if self.dt > 0 and self.end_stamp is not None and stamp_ns > self.end_stamp:
            return  # after the end (free-run steps on)
        if self.cm_samples == 1 and self.dt > 0:  # the closing state may end a short step
            self.cm_every = max(1, math.ceil(stamp_ns * 1e-9 / self.dt - 1e-6))
        i, t = self.cm_samples * self.cm_every, stamp_ns * 1e-9
        # the closing state, before the next view: the first step at or past t_end (a free
        # run's need not be on the views' grid)
        if (self.dt > 0 and self.t_end is not None and t >= self.t_end - 1e-9
                and t <= i * self.dt + GRID_TOL):
            i = math.ceil(t / self.dt - 1e-6)
        self._on_grid('/sim/cm_odom', i, stamp_ns)
        self.cm_samples += 1
        self.cm_latest = (x, y)
        if self.cm_start is None:
            self.cm_start = self.cm_latest
        self.cm[stamp_ns] = self.cm_latest

    def on_joint_state(self, stamp_ns: int, tau: np.ndarray, phi_dot: np.ndarray,
                       tau_hat: np.ndarray, pitch_rate: np.ndarray | None = None) -> bool:
        """One joint-state sample (``pitch_rate``: the pitch joints', zero in the planar
        model); False when it comes after the end (ignored). ValueError when its stamp does
        not increase."""
        if self.end_stamp is not None:
            return False
        rate = np.zeros_like(tau_hat) if pitch_rate is None else pitch_rate
        if not all(np.isfinite(v).all() for v in (tau, phi_dot, tau_hat, rate)):
            raise ValueError('effort, velocity: non-finite')
        self._on_grid('/sim/joint_states', self.energy.samples, stamp_ns)
        t = stamp_ns * 1e-9
        self.energy.add(t, tau, phi_dot, tau_hat, rate)
        if self.t_end is not None and t >= self.t_end - 1e-9:
            self.end_stamp = stamp_ns
        return True

    @property
    def ended(self) -> bool:
        return self.end_stamp is not None and self.end_stamp in self.cm

    # --- outputs ---
    def figures(self, cm_end: tuple[float, float] | None = None) -> RunFigures:
        end = cm_end if cm_end is not None else self.cm_latest
        d = (np.subtract(end, self.cm_start) if end is not None and self.cm_start is not None
             else np.zeros(2))
        return RunFigures(float(np.hypot(*d)), self.energy.t or 0.0,
                          self.energy.ledger().figures(self.reading))

    def displacement(self) -> tuple[float, float]:
        if self.cm_latest is None or self.cm_start is None:
            return 0.0, 0.0
        return (self.cm_latest[0] - self.cm_start[0], self.cm_latest[1] - self.cm_start[1])

    def summary(self, complete: bool, **extra: Any) -> dict[str, Any]:
        """The one-line summary.json object. Gait labels are those the run started with; each
        run-time change is listed under ``changes`` with the step it starts at. A run whose
        figures are not finite is not complete."""
        cm_end = self.cm.get(self.end_stamp, self.cm_latest) if complete else self.cm_latest
        f = self.figures(cm_end)
        cols = f.columns()
        if isinstance(f.energy, PitchWorkEnergy):  # the pitch joints moved (engine:=mujoco)
            cols['E_pitch_work'] = f.energy.pitch_work
        finite = all(math.isfinite(cols[k]) for k in ('E_total', 'distance')) and (
            f.duration == 0 or math.isfinite(cols['speed']))
        complete = complete and finite
        e_yaw, e_pitch = self.energy.ledger().per_joint(self.reading)
        first = self.segments[0] if self.segments else None
        info = ({'gait': first.gait, 'alpha': first.alpha, 'omega': first.omega, 'T': first.T,
                 'k_phi': first.k_phi, 'lift_phase': first.lift_phase,
                 'lift_windows': first.lift_windows, 'pattern': first.pattern}
                if first else {})
        if len(self.segments) > 1:  # run-time changes, each from its step on
            info['changes'] = [s.record() for s in self.segments[1:]]
        c_xo, c_yo, law = self.friction or (None, None, None)
        steps = max(self.energy.samples - 1, 0)
        infeasible = len(self.infeasible_at)
        fallback = (len(self.fallback_at - self.infeasible_at) if self.fallback_at
                    else self.fallback_steps)
        out = {
            **info, 'c_xo': c_xo, 'c_yo': c_yo, 'friction': law,
            'links': self.links, 'complete': complete, 'finite': finite,
            't_end': self.energy.t, **cols,
            'cm_start': list(self.cm_start) if self.cm_start else None,
            'cm_end': list(cm_end) if cm_end else None,
            'steps': steps, 'mode': self.mode,
            # infeasible steps are a result (as offline); other fallback steps a fault
            'fallback_steps': fallback,
            'infeasible_steps': infeasible,
            'status': ('non-finite' if not finite else 'infeasible' if infeasible else 'ok'),
            'faults': [*self.faults, *self.ledger.faults()],
            'e_yaw': e_yaw.tolist(), 'e_pitch': e_pitch.tolist(), **extra,
        }
        out['clean'] = not run_faults(out)
        return out

    def settings(self, complete: bool, **params: Any) -> dict[str, Any]:
        """The run settings a bag carries (recorder.BagRecorder.set_settings)."""
        s = self.summary(complete)
        keep = ('gait', 'alpha', 'omega', 'T', 'k_phi', 'lift_phase', 'lift_windows', 'pattern',
                'c_xo', 'c_yo', 'friction', 'changes', 'links', 't_end', 'steps', 'mode',
                'fallback_steps', 'infeasible_steps', 'status', 'faults', 'clean')
        return {**{k: s[k] for k in keep if k in s}, 'complete': complete,
                'energy_reading': self.reading, **params}
