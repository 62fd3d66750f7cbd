"""The simulator's stepping, lockstep and free-run, without ROS: one Stepper per run.

The node hands it the validated commands (:meth:`Stepper.accept`), its wall-clock ticks and its
reset requests; the Stepper integrates each control step with :class:`Physics` and publishes
through ``out`` (an object with ``publish(k, t, y, tau, contact, step_contact, last=False)``,
``publish_clock(t)`` and ``status(level, message, k, t)``, level 'ok', 'warn' or 'error'),
and logs through ``log`` (an rclpy-like logger; ``topic_logs``: one per input topic).

Lockstep: step k is integrated once :meth:`Commands.ready` has its targets and
:meth:`Commands.contact` its contact. Missing pitch torques are waited for as long as a torque
node is in the graph (``torque_source()``), so a slow or loaded machine never changes the
result; once it is gone, or after malformed torques for the step, the step falls back after
``torque_timeout`` wall seconds (never while no torque node was seen: it waits, named).
A target with ``last`` set closes the run: the state at its time is published and the Stepper
idles. Free-run: :meth:`tick` steps ``control_period`` with the
latest target at or before the sim time (Taylor extrapolation from it).
"""

from __future__ import annotations

import time

from snake_model.engine.control_step import Physics
from snake_model.physics.reference import taylor
from snake_ros_common.commands import Target
from snake_ros_common.message_fields import InvalidFieldError
from snake_ros_common.run_checks import CONFLICT_EXIT
from snake_ros_common.topics import resolve

from snake_sim.lockstep import FALLBACK_WARN, Commands

__all__ = ['CONFLICT_EXIT', 'Stepper']



class Stepper:
    """The state of one simulated run and the rules that advance it."""

    def __init__(self, physics: Physics, values: dict, out, log, topic_logs: dict,
                 torque_source=lambda: False) -> None:
        self.physics, self.values, self.out, self.log = physics, values, out, log
        self.topic_logs = topic_logs  # topic -> logger: throttled apart
        self.lockstep = values['mode'] == 'lockstep'
        self.torque_source = torque_source  # () -> True while a torque node is in the graph
        self.torque_seen = False
        self.cmd = Commands(physics.robot, values['max_ahead'])
        self.y, self.k, self.t, self.finished, self.fallback = None, 0, 0.0, False, False
        self.latest: Target | None = None
        self.closing_t: float | None = None  # free-run: the closing target's time, until due
        self.step_contact = self.cmd.fallback
        self.contact = physics.contact(self.step_contact.p)
        self.wait_since = self.last_wait_log = self.ready_since = time.monotonic()
        self.ready_k, self.exit_code = -1, 0

    def status(self, level: str, message: str) -> None:
        self.out.status(level, message, self.k, self.t)

    def accept(self, topic: str, build, store, step: int | None = None) -> object | None:
        """Validate a command (``build()``), store it; None (with a log line) if refused:
        malformed, too far ahead, or conflicting with the one already held for its step
        (None without a word for a step already integrated)."""
        try:
            command = build()
            if command.step < self.k and self.lockstep and store is self.cmd.torques:
                return None  # integrated already: a restarted torque node's history
            why = self.cmd.too_far(command.step, self.k) or store.add(command)
        except InvalidFieldError as exc:
            command, why = None, str(exc)
            if step is not None:
                store.rejected.add(step)  # that step may fall back: its command came, unusable
        if why is None:
            return command
        if why.startswith('conflicting'):
            self.exit_code = CONFLICT_EXIT
            self.topic_logs.get(topic, self.log).error(why, throttle_duration_sec=2.0)
            self.status('error', f'{self.cmd.conflicts} conflicting commands refused (first '
                        f'at step {store.first_conflict}): run not clean')
        else:
            self.topic_logs.get(topic, self.log).warning(f'dropped {resolve(topic)}: {why}',
                                                         throttle_duration_sec=2.0)
        return None

    def foreign(self, why: str) -> None:
        """A foreign publisher on an input topic (discovery.PublisherWatch): the run is not
        clean, whatever it sent (its messages may be among those taken)."""
        self.exit_code = CONFLICT_EXIT
        self.log.error(why)
        self.status('error', why)

    def on_target(self, target: Target) -> None:
        """A new valid target: the first one (step 0) sets the initial state."""
        if self.latest is None or target.step >= self.latest.step:
            self.latest = target
        if target.last and not self.lockstep and self.closing_t is None:
            self.closing_t = target.t
        if self.y is None and target.step == 0:
            self.y = self.physics.initial_state(target.alpha, target.ref[0], target.ref[1])
            self.t, self.k = target.t, 0
            self.status('ok', 'running')

    def _set_contact(self, k: int, allow_fallback: bool) -> bool:
        got = self.cmd.contact(k, allow_fallback)
        if got is None:
            return False
        if got.fallback and not self.fallback:
            self.log.warning(f'step {k}: {FALLBACK_WARN} ({got.why})')
            self.status('warn', f'{FALLBACK_WARN} ({got.why})')
        elif not got.fallback and self.fallback:
            self.log.info(f'step {k}: valid pitch torques again: recovered')
            self.status('ok', 'recovered: valid pitch torques')
        self.fallback = got.fallback
        self.step_contact, self.contact = got, self.physics.contact(got.p, got.grounded)
        return True

    def advance(self) -> None:
        """Lockstep: integrate every step whose commands are in."""
        while self.y is not None and not self.finished and (
                target := self.cmd.ready(self.k)) is not None:
            if target.last:
                self._finish(target)
                return
            if self.ready_k != self.k:  # the torque timeout runs from here
                self.ready_k, self.ready_since = self.k, time.monotonic()
            if not self._set_contact(self.k, self._may_fall_back()):
                return
            self.physics.anticipate(target)
            self.step(target.t, target.ref, self.cmd.targets.get(self.k + 1).ref, target.dt)

    def _may_fall_back(self) -> bool:
        """May step k go on without its pitch torques? After torque_timeout wall seconds when
        malformed ones came for it, or once the torque node is gone. While no torque node was
        ever seen, the step waits (the watchdog names the missing node): at start-up under load
        the torque node may just not be discovered yet."""
        if time.monotonic() - self.ready_since < self.values['torque_timeout']:
            return False
        if self.k in self.cmd.torques.rejected:
            return True
        if self.torque_source():
            self.torque_seen = True
            return False
        return self.torque_seen

    def step(self, t0: float, start, end, dt: float, closing: bool = False) -> None:
        """Publish the state at t0 (``closing``: the run's closing state, on every view),
        then integrate over dt on the reference from start to end (end None: Taylor
        extrapolation of start)."""
        self.t = t0
        tau, tau_pitch = self.physics.efforts(self.y, start, self.contact, self.step_contact)
        self.out.publish(self.k, t0, self.y, tau, self.contact, self.step_contact,
                         last=closing, tau_pitch=tau_pitch)
        self.y = self.physics.integrate(self.y, start, end, dt, self.contact,
                                        lambda s: self.out.publish_clock(t0 + s))
        self.cmd.done(self.k)
        self.k, self.t = self.k + 1, t0 + dt
        self.wait_since = self.last_wait_log = time.monotonic()

    def _finish(self, target: Target) -> None:
        """Publish the state at the closing target's time (contact of the last step)."""
        self.t = target.t
        tau, tau_pitch = self.physics.efforts(self.y, target.ref, self.contact,
                                              self.step_contact)
        self.out.publish(self.k, self.t, self.y, tau, self.contact, self.step_contact,
                         last=True, tau_pitch=tau_pitch)
        self.finished = True
        self.status('ok', f'finished at t={self.t:.6f} s after {self.k} steps')
        self.log.info(f'run finished: t={self.t:.6f} s, {self.k} steps')

    def waiting(self) -> str | None:
        """Lockstep watchdog: what step k has waited for, once per ``command_timeout``."""
        if self.y is not None and self.k in self.cmd.targets:
            self.advance()  # the torque timeout may have expired
        now = time.monotonic()
        if self.finished or now - self.last_wait_log < self.values['command_timeout']:
            return None
        self.last_wait_log = now
        return (f'step {self.k} waiting {now - self.wait_since:.1f} s for: '
                f'{", ".join(self.cmd.missing(self.k))}')

    def tick(self) -> None:
        """Free-run: one control step with the latest commands."""
        if self.y is None or self.latest is None:
            return
        target = self.cmd.at_time(self.t, self.latest)
        age = self.t - target.t
        self._set_contact(target.step, True)
        self.physics.anticipate(target)
        start = taylor(target.ref, age) if age > 0 else target.ref
        # the first step at or past the closing target's time is the run's end for the
        # monitor (its first sample at t_end or later): its state goes out on every view
        closing = self.closing_t is not None and self.t >= self.closing_t - 1e-9
        if closing:
            self.closing_t = float('inf')  # once; a free run steps on past its end
        self.step(self.t, start, None, self.values['control_period'], closing)

    def reset(self) -> tuple[bool, str]:
        """Robot back to x = y = 0, theta_1 = alpha, the joints as they are, base at rest."""
        if self.y is None or self.latest is None:
            return False, 'no yaw targets received yet'
        n2 = self.physics.robot.n + 2
        self.y = self.physics.initial_state(self.latest.alpha, self.y[3:n2].copy(),
                                            self.y[n2 + 3:2 * n2].copy())
        return True, f'reset at t={self.t:.6f} s (step {self.k})'
