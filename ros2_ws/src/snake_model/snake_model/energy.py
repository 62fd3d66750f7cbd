"""The energy ledger: the DC-motor model (paper eqs 41-42) under its two readings, the time
integral of eq 41 over sampled joint states, and the run figures (eq 56).

Eq 41 per motor is max(tau omega, 0) + gamma/r_m^2 tau^2 with tau the torque "at the motor".

* ``joint`` reading (default): tau is the joint torque. The motor torque is tau/r_m and its
  speed r_m phi_dot, so the mechanical term is the joint's own tau phi_dot and the heat is
  gamma (tau/r_m)^2, the unit of gamma (Ohm (A/Nm)^2 = R/K_t^2) referring to the motor torque.
* ``motor`` reading: tau in eq 41 is already the motor-side torque tau_joint/r_m. The mechanical
  term is unchanged (omega is then the motor speed), the heat becomes gamma tau_joint^2 / r_m^4:
  the ``joint`` heat divided by r_m^2 (5,776 for yaw, 2,601 for pitch).

The integrals are kept per term and per joint under the ``joint`` reading (``JointEnergies``);
a reading is applied when the totals are formed (``EnergyFigures``), so one run gives either.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

GAMMA_YAW = 4.6e4  # heat-loss coefficient of the yaw motors [Ohm (A/Nm)^2], sec V.C
R_YAW = 76.0  # gear reduction ratio of the yaw motors
GAMMA_PITCH = 8.1e2  # heat-loss coefficient of the pitch motors [Ohm (A/Nm)^2]
R_PITCH = 51.0  # gear reduction ratio of the pitch motors

READINGS: tuple[str, ...] = ("joint", "motor")
DEFAULT_READING = "joint"


def check_reading(reading: str) -> str:
    """``reading`` if it is one of READINGS, else ValueError naming the option."""
    if reading not in READINGS:
        raise ValueError(f"energy_reading must be one of {', '.join(READINGS)}; got {reading!r}")
    return reading


def heat_divisor(reading: str, r_m: float) -> float:
    """What the ``joint`` heat of a motor with gear ratio r_m is divided by under ``reading``:
    1, or r_m^2 for ``motor`` (eq 41 with tau = tau_joint / r_m)."""
    return 1.0 if check_reading(reading) == "joint" else r_m**2


def mechanical_power(tau: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Mechanical term of eq 41 at the joint (negative work is not stored)."""
    return np.maximum(tau * omega, 0.0)  # eq 41, first term


def heat_power(tau: np.ndarray, gamma: float, r_m: float) -> np.ndarray:
    """Heat term of eq 41 under the ``joint`` reading: gamma tau^2 / r_m^2."""
    return gamma / r_m**2 * tau**2  # eq 41, second term


def motor_power(tau: np.ndarray, omega: np.ndarray, gamma: float, r_m: float) -> np.ndarray:
    """Integrand of eq 41 (``joint`` reading) for joint torques tau and joint rates omega."""
    return mechanical_power(tau, omega) + heat_power(tau, gamma, r_m)  # eq 41


def yaw_power(tau: np.ndarray, phi_dot: np.ndarray) -> np.ndarray:
    """Power drawn by each yaw motor (eq 41 with gamma_yaw, r_yaw, ``joint`` reading)."""
    return motor_power(tau, phi_dot, GAMMA_YAW, R_YAW)


def yaw_heat_power(tau: np.ndarray) -> np.ndarray:
    """Joule heat of each yaw motor (``joint`` reading)."""
    return heat_power(tau, GAMMA_YAW, R_YAW)


def pitch_power(tau_hat: np.ndarray) -> np.ndarray:
    """Power drawn by each pitch motor: pitch joints do not move in the planar model (omega = 0),
    so eq 41 leaves the Joule heat only (``joint`` reading)."""
    return heat_power(tau_hat, GAMMA_PITCH, R_PITCH)  # eq 41 with omega = 0


def energy_efficiency(distance: float, energy: float) -> float:
    """Distance the CM travelled per joule (eq 56)."""
    return distance / energy if energy > 0.0 else float("nan")  # eq 56


@dataclass(frozen=True)
class EnergyFigures:
    """A run's energy totals [J] under one reading. The heats are stored under the ``joint``
    reading; the properties apply ``reading``."""

    E_yaw_work: float  # yaw mechanical energy (the same under both readings)
    yaw_heat_joint: float
    pitch_heat_joint: float
    reading: str = DEFAULT_READING

    def __post_init__(self) -> None:
        check_reading(self.reading)

    @property
    def E_yaw_heat(self) -> float:
        return self.yaw_heat_joint / heat_divisor(self.reading, R_YAW)

    @property
    def E_pitch_heat(self) -> float:
        return self.pitch_heat_joint / heat_divisor(self.reading, R_PITCH)

    @property
    def E_yaw(self) -> float:
        return self.E_yaw_work + self.E_yaw_heat

    @property
    def E_pitch(self) -> float:
        return self.E_pitch_heat

    @property
    def E_total(self) -> float:
        return self.E_yaw + self.E_pitch  # eq 42

    @property
    def E_pitch_ratio(self) -> float:
        """The pitch-energy share E_pitch / E_total (NaN without energy)."""
        return self.E_pitch / self.E_total if self.E_total > 0 else math.nan

    def under(self, reading: str) -> EnergyFigures:
        """The same integrals under another reading."""
        return EnergyFigures(self.E_yaw_work, self.yaw_heat_joint, self.pitch_heat_joint,
                             check_reading(reading))

    def columns(self) -> dict[str, Any]:
        """The summary / table fields: the reading, the three terms and the totals."""
        return {"energy_reading": self.reading, "E_total": self.E_total, "E_yaw": self.E_yaw,
                "E_pitch": self.E_pitch, "E_pitch_ratio": self.E_pitch_ratio,
                "E_yaw_work": self.E_yaw_work, "E_yaw_heat": self.E_yaw_heat,
                "E_pitch_heat": self.E_pitch_heat}

    @classmethod
    def from_columns(cls, row: Any) -> EnergyFigures:
        """Back from ``columns()`` (a summary or a table row with its ``energy_reading``)."""
        reading = check_reading(str(row.get("energy_reading") or DEFAULT_READING))
        return cls(float(row["E_yaw_work"]),
                   float(row["E_yaw_heat"]) * heat_divisor(reading, R_YAW),
                   float(row["E_pitch_heat"]) * heat_divisor(reading, R_PITCH), reading)


@dataclass(frozen=True)
class PitchWorkEnergy:
    """The energies [J] of a run whose pitch joints move (the 3D model): the yaw terms and the
    pitch heat as `EnergyFigures` (either reading), and eq 41's mechanical term
    max(tau omega, 0) of the pitch motors (the dynamic lifting work, the same under both
    readings), which joins E_pitch and E_total (eq 42)."""

    planar: EnergyFigures  # yaw work, yaw heat, pitch heat
    pitch_work: float

    @property
    def reading(self) -> str:
        return self.planar.reading

    @property
    def E_yaw(self) -> float:
        return self.planar.E_yaw

    @property
    def E_pitch(self) -> float:
        return self.planar.E_pitch + self.pitch_work  # eq 41 with omega = pitch rate

    @property
    def E_total(self) -> float:
        return self.planar.E_total + self.pitch_work  # eq 42

    def under(self, reading: str) -> PitchWorkEnergy:
        return PitchWorkEnergy(self.planar.under(reading), self.pitch_work)

    def columns(self) -> dict[str, Any]:
        cols = self.planar.columns()
        cols.update(E_total=self.E_total, E_pitch=self.E_pitch,
                    E_pitch_ratio=self.E_pitch / self.E_total if self.E_total > 0 else math.nan)
        return cols


@dataclass(frozen=True)
class JointEnergies:
    """Per-joint integrals of the terms of eq 41 (``joint`` reading) [J], shape (n-1,);
    ``pitch_work``: the pitch motors' mechanical term where the pitch joints moved (None in
    the planar model, whose pitch joints do not move)."""

    yaw_work: np.ndarray
    yaw_heat: np.ndarray
    pitch_heat: np.ndarray
    pitch_work: np.ndarray | None = None

    def figures(self, reading: str = DEFAULT_READING) -> EnergyFigures | PitchWorkEnergy:
        f = EnergyFigures(float(self.yaw_work.sum()), float(self.yaw_heat.sum()),
                          float(self.pitch_heat.sum()), reading)
        return f if self.pitch_work is None else PitchWorkEnergy(f, float(self.pitch_work.sum()))

    def per_joint(self, reading: str = DEFAULT_READING) -> tuple[np.ndarray, np.ndarray]:
        """(e_yaw, e_pitch) per joint under ``reading``."""
        work = 0.0 if self.pitch_work is None else self.pitch_work
        return (self.yaw_work + self.yaw_heat / heat_divisor(reading, R_YAW),
                self.pitch_heat / heat_divisor(reading, R_PITCH) + work)


class EnergyAccumulator:
    """The time integral of eq 41 over joint-state samples (one per control step, at its
    start): trapezoid for the yaw terms, the pitch heat of sample k held over [t_k, t_k+1]
    (the simulator holds tau_hat over the step), and, once a sample's pitch joints move (the
    3D model), the pitch motors' mechanical term by the trapezoid. Samples must come in
    increasing time."""

    def __init__(self, joints: int) -> None:
        self.yaw_work, self.yaw_heat, self.pitch_heat, self.pitch_work = (
            np.zeros(joints) for _ in range(4))
        self.pitch_moved = False
        self.t: float | None = None
        self.samples = 0
        self._prev: tuple[np.ndarray, ...] | None = None

    def add(self, t: float, tau: np.ndarray, phi_dot: np.ndarray, tau_hat: np.ndarray,
            pitch_rate: np.ndarray | None = None) -> None:
        """One sample at time t (ValueError when t does not increase); ``pitch_rate``: the
        pitch joints' rates (None or zeros: they do not move)."""
        if self.t is not None and not t > self.t:
            raise ValueError(f"sample time must increase; got {t!r} after {self.t!r}")
        rate = np.zeros_like(tau_hat) if pitch_rate is None else pitch_rate
        self.pitch_moved |= bool(np.any(rate != 0.0))
        now = (mechanical_power(tau, phi_dot), yaw_heat_power(tau), pitch_power(tau_hat),
               mechanical_power(tau_hat, rate))
        if self._prev is not None:
            h = t - self.t
            self.yaw_work += 0.5 * (self._prev[0] + now[0]) * h  # trapezoid
            self.yaw_heat += 0.5 * (self._prev[1] + now[1]) * h
            self.pitch_heat += self._prev[2] * h  # rectangle: tau_hat held over the step
            self.pitch_work += 0.5 * (self._prev[3] + now[3]) * h  # eq 41 of moving pitch
        self._prev, self.t = now, t
        self.samples += 1

    def ledger(self) -> JointEnergies:
        return JointEnergies(self.yaw_work.copy(), self.yaw_heat.copy(), self.pitch_heat.copy(),
                             self.pitch_work.copy() if self.pitch_moved else None)


@dataclass(frozen=True)
class RunFigures:
    """Locomotion and energy figures of one run: speed and efficiency (eq 56)."""

    distance: float  # |CM(t_end) - CM(0)| [m]
    duration: float  # [s]
    energy: EnergyFigures

    @property
    def speed(self) -> float:
        return self.distance / self.duration if self.duration > 0 else math.nan

    @property
    def efficiency(self) -> float:
        return energy_efficiency(self.distance, self.energy.E_total)

    def columns(self) -> dict[str, Any]:
        return {"speed": self.speed, "efficiency": self.efficiency, **self.energy.columns(),
                "distance": self.distance}

