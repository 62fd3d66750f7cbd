"""What makes a run of the graph clean, in one place (no rclpy): the monitor's summary, the
simulator's /sim/status, the launcher's exit code and ``analyze`` all read it from here.

A run is clean when it is complete, no foreign publisher was seen on any of its topics (the
topic table's ``publisher`` is the only node allowed to publish each), no command conflicted
with another for its step (a second, different message of a topic for one step), every state
sample came on the run's step grid (t_k = k dt, the last one t_end), no node exited with a fault,
and no step fell back to all links grounded beyond what the mode allows. Infeasible steps (a
rule or shape with no equilibrium, or no grounded link) are a result, as offline
(``status: infeasible``), not a fault.
"""

from __future__ import annotations

import math
from typing import Any

from snake_ros_common.topics import PITCH_TORQUES, TOPICS, resolve

# the share of steps that may fall back (torques missing) in each mode: none in lockstep, where
# the simulator waits for them; free-run steps on a wall timer, and its first steps may come
# before the torque node's first solution
FALLBACK_ALLOWED = {'lockstep': 0.0, 'free_run': 0.05}
GRID_TOL = 1e-6  # [s] a stamp on the step grid
CONFLICT_EXIT = 3  # the exit code of a node that refused a conflicting or foreign command


def foreign_publisher(topic: str, node_name: str, node_namespace: str,
                      namespace: str = '') -> str | None:
    """Why a publisher (node_name in node_namespace) on ``topic`` (relative name of the topic
    table) is foreign to the run under ``namespace``, or None when it is the table's own."""
    own = TOPICS[topic].publisher
    ns = '/' + namespace.strip('/') if namespace.strip('/') else '/'
    if node_name == own and (node_namespace or '/') == ns:
        return None
    who = f"{node_namespace.rstrip('/')}/{node_name}" if node_name else 'an unnamed writer'
    return (f'foreign publisher {who} on {resolve(topic, namespace)} (only {own} may publish '
            f'it): run not clean')


def grid_time(i: int, dt: float, t_end: float | None) -> float:
    """The stamp of the i-th state sample of a run with control period dt ending at t_end."""
    t = i * dt
    return min(t, t_end) if t_end is not None else t


def command_key(topic: str, msg, raw: bytes) -> bytes:
    """What must be alike for two messages of a command topic and step to be one command: the
    bytes, except for PitchTorques' solve_time (a restarted torque node solves the steps of the
    gait's transient-local history again, alike but for the time it took)."""
    if not topic.endswith(PITCH_TORQUES):
        return bytes(raw)
    fields = (msg.step, msg.status, msg.reason, *(list(getattr(msg, f)) for f in (
        'phi', 'grounded', 'tau_hat', 'n_roll', 'f', 'p')))
    return repr(fields).encode()


class StepLedger:
    """The first message of each (topic, step), by its bytes: a second one that differs is a
    conflict (another publisher, or one that changed its mind). Identical repeats (transient
    local replays) are not."""

    def __init__(self, keep: int = 2000) -> None:
        self.first: dict[tuple[str, int], bytes] = {}
        self.conflicts: dict[str, list[int]] = {}  # topic -> [count, first step]
        self.keep = keep

    def add(self, topic: str, step: int, raw: bytes) -> str | None:
        key = (topic, int(step))
        old = self.first.setdefault(key, bytes(raw))
        if old == raw:
            return None
        c = self.conflicts.setdefault(topic, [0, int(step)])
        c[0] += 1
        return f'conflicting {topic} for step {step}'

    def prune_below(self, step: int) -> None:
        if len(self.first) > 4 * self.keep:
            self.first = {k: v for k, v in self.first.items() if k[1] >= step - self.keep}

    def faults(self) -> list[str]:
        return [f'{n} conflicting {topic} (first at step {k}): a second, different command '
                f'for a step' for topic, (n, k) in sorted(self.conflicts.items())]


def fallback_fault(mode: str, fallback_steps: int, steps: int) -> str | None:
    """A fault when more steps fell back (torques missing) than ``mode`` allows."""
    share = FALLBACK_ALLOWED.get(mode, 0.0)
    allowed = math.floor(share * max(steps, 0))
    if fallback_steps > allowed:
        return (f'{fallback_steps} of {steps} steps fell back to all links grounded (pitch '
                f'torques missing or invalid; {mode} allows {allowed})')
    return None


def run_faults(summary: dict[str, Any], exits: dict[str, int] | None = None) -> list[str]:
    """Every fault of a run, from its summary (or the run settings of its bag: the same keys)
    and the nodes' exit codes: [] for a clean run. Keys read: complete, faults (what the
    monitor saw: foreign publishers, conflicts, samples off the grid), fallback_steps, steps,
    mode."""
    out = [] if summary.get('complete') is True else [
        'the run was cut short: the summary is not complete']
    out += [str(f) for f in summary.get('faults') or [] if str(f) not in out]
    fb = fallback_fault(str(summary.get('mode', 'lockstep')),
                        int(summary.get('fallback_steps') or 0), int(summary.get('steps') or 0))
    if fb and fb not in out:
        out.append(fb)
    for name, rc in (exits or {}).items():
        if rc > 0:
            out.append(f'{name} exit {rc}' + (' (conflicting or foreign commands refused)'
                                              if rc == CONFLICT_EXIT else ''))
    return out


def clean(summary: dict[str, Any], exits: dict[str, int] | None = None) -> bool:
    return not run_faults(summary, exits)
