"""run_figures on hand-built runs (bag_analysis.Run filled in directly, no bag): every figure
of the returned row worked out by hand, and the edge cases a recording can have (one CM sample,
no CM odometry, no /energy/state, zero energy, no joint states, settings missing).

The base run: 3 links (2 joints), joint-state stamps 4.0, 4.5, 5.0 s; the CM recorded at 4.0,
4.5, 5.0, 5.5 s along (1, 2) -> (9, 9) -> (0, 0) -> (4, 6): the last minus the first is (3, 4),
5 m over 1.5 s (the middle samples are off that line, so only the ends count). Three
/energy/state samples, the last E_yaw 6 J, E_pitch 2 J, E_total 8 J, distance 4.5 m, speed 3 m/s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from snake_bags.bag_analysis import EnergySeries, Run
from snake_bags.run_figures import joint_state_energy, run_figures

NJ = 2
KEYS = {"bag", "gait", "alpha", "omega", "T", "k_phi", "lift_phase", "lift_windows", "pattern",
        "links", "c_xo", "c_yo", "friction", "t_end", "duration", "distance", "speed",
        "efficiency", "E_yaw", "E_pitch", "E_total", "E_pitch_ratio", "energy_reading",
        "complete", "clean", "faults", "status", "infeasible_steps", "changes",
        "E_yaw_joint_states", "E_pitch_joint_states", "distance_monitor", "speed_monitor",
        "counts"}


def energy(totals=((0.0, 0.0, 0.0), (5.0, 1.0, 6.0), (6.0, 2.0, 8.0)),
           distance=(0.0, 2.0, 4.5), speed=(0.0, 4.0, 3.0)) -> EnergySeries:
    m = len(totals)
    tot = np.array(totals, dtype=float).reshape(m, 3)
    return EnergySeries(
        t=4.0 + 0.5 * np.arange(m), step=np.arange(m),
        e_yaw=np.tile(tot[:, :1] / NJ, NJ), e_pitch=np.tile(tot[:, 1:2] / NJ, NJ),
        e_yaw_total=tot[:, 0], e_pitch_total=tot[:, 1], e_total=tot[:, 2],
        cm_displacement=np.zeros((m, 3)), distance=np.array(distance, dtype=float),
        speed=np.array(speed, dtype=float), efficiency=np.zeros(m))


def make_run(t=(4.0, 4.5, 5.0), cm_t=(4.0, 4.5, 5.0, 5.5),
             cm_xy=((1.0, 2.0), (9.0, 9.0), (0.0, 0.0), (4.0, 6.0)), es=None, **kw) -> Run:
    t = np.array(t, dtype=float)
    k = t.size
    one = np.ones((k, NJ))
    fields = {
        "path": "/bags/x", "n": NJ + 1, "t": t, "phi": 0.0 * one, "phi_dot": 2.0 * one,
        "tau": 0.5 * one, "tau_hat": 0.0 * one, "x_h": np.zeros(k), "y_h": np.zeros(k),
        "theta_1": np.zeros(k), "cm": np.zeros((k, 2)), "masks": np.ones((k, NJ + 1), bool),
        "cm_t": np.array(cm_t, dtype=float),
        "cm_xy": np.array(cm_xy, dtype=float).reshape(-1, 2),
        "energy": energy() if es is None else es,
        "gait": "sinus_lifting",
        "params": {"alpha": 0.7, "omega": 3.0, "t_shape": 2.0, "k_phi": 0.92},
        "lift_phase": 0.0, "lift_windows": 1, "c_xo": 0.01, "c_yo": 0.02,
        "friction": "coulomb", "counts": {"/sim/joint_states": k},
        "settings": {"complete": True, "energy_reading": "joint", "status": "done",
                     "infeasible_steps": 3, "changes": [{"step": 7, "gait": "sidewinding"}]},
    }
    fields.update(kw)
    return Run(**fields)


def test_every_figure_of_a_run_by_hand():
    f = run_figures(make_run())
    assert set(f) == KEYS
    assert f["bag"] == "/bags/x" and f["gait"] == "sinus_lifting" and f["links"] == 3
    assert (f["alpha"], f["omega"], f["T"], f["k_phi"]) == (0.7, 3.0, 2.0, 0.92)
    assert (f["c_xo"], f["c_yo"], f["friction"]) == (0.01, 0.02, "coulomb")
    # the CM's last sample minus its first: (3, 4), 5 m in 5.5 - 4.0 s
    assert f["t_end"] == 5.5
    assert f["duration"] == 1.5
    assert f["distance"] == 5.0
    assert f["speed"] == pytest.approx(5.0 / 1.5, rel=1e-15)
    # the last /energy/state
    assert (f["E_yaw"], f["E_pitch"], f["E_total"]) == (6.0, 2.0, 8.0)
    assert f["E_pitch_ratio"] == 0.25
    assert f["efficiency"] == 5.0 / 8.0  # eq 56: m per J
    assert f["distance_monitor"] == 4.5 and f["speed_monitor"] == 3.0
    assert f["energy_reading"] == "joint"
    assert f["complete"] is True and f["clean"] is True and f["faults"] == []
    assert f["status"] == "done" and f["infeasible_steps"] == 3
    assert f["changes"] == [{"step": 7, "gait": "sidewinding"}]
    assert f["counts"] == {"/sim/joint_states": 3}
    # 1 s of 0.5 N m at 2 rad/s per joint (work 1 J each) and the heat 4.6e4/76^2 0.25 W s
    assert f["E_yaw_joint_states"] == pytest.approx(NJ * (1.0 + 4.6e4 / 76.0**2 * 0.25),
                                                    rel=1e-12)
    assert f["E_pitch_joint_states"] == 0.0
    # the paper's sinus-lifting rule (k_phi 0.92, delta 0, one window)
    assert (f["lift_phase"], f["lift_windows"], f["pattern"]) == (0.0, 1, "paper")


def test_the_lifting_pattern_of_the_run():
    f = run_figures(make_run(lift_phase=1.5, lift_windows=2))
    assert (f["lift_phase"], f["lift_windows"], f["pattern"]) == (1.5, 2, "family")
    f = run_figures(make_run(params={"alpha": 0.7, "omega": 3.0, "t_shape": 2.0, "k_phi": 0.5}))
    assert f["pattern"] == "family"  # another threshold than sec V.C's
    f = run_figures(make_run(gait="sidewinding",
                             params={"alpha": 0.7, "omega": 3.0, "t_shape": 2.0, "k_phi": 1.0}))
    assert f["pattern"] == "paper"
    # no YawTargets-derived pattern: each missing part alone leaves it unknown
    for kw in ({"lift_phase": None}, {"lift_windows": None},
               {"params": {"alpha": 0.7, "omega": 3.0, "t_shape": 2.0}}):
        f = run_figures(make_run(**kw))
        assert (f["lift_phase"], f["lift_windows"], f["pattern"]) == (None, None, None), kw
    f = run_figures(make_run(params={}))  # no YawTargets: the gait's parameters unknown
    assert all(math.isnan(f[k]) for k in ("alpha", "omega", "T", "k_phi"))
    assert f["pattern"] is None


def test_one_cm_sample_has_no_speed():
    f = run_figures(make_run(cm_t=(4.25,), cm_xy=((1.0, 2.0),)))
    assert f["t_end"] == 4.25 and f["duration"] == 0.0 and f["distance"] == 0.0
    assert math.isnan(f["speed"])  # no time elapsed
    assert f["efficiency"] == 0.0  # 0 m per 8 J


def test_two_cm_samples():
    f = run_figures(make_run(cm_t=(4.0, 4.5), cm_xy=((1.0, 1.0), (-2.0, 5.0))))
    assert (f["t_end"], f["duration"], f["distance"], f["speed"]) == (4.5, 0.5, 5.0, 10.0)


def test_no_cm_odometry_takes_the_joint_state_clock():
    f = run_figures(make_run(cm_t=(), cm_xy=np.empty((0, 2))))
    assert f["t_end"] == 5.0 and f["duration"] == 1.0  # joint states 4.0 .. 5.0 s
    assert math.isnan(f["distance"]) and math.isnan(f["speed"])
    assert math.isnan(f["efficiency"])


def test_no_samples_at_all():
    none = energy(totals=(), distance=(), speed=())
    f = run_figures(make_run(t=(), cm_t=(), cm_xy=np.empty((0, 2)), es=none))
    for key in ("t_end", "duration", "distance", "speed", "E_yaw", "E_pitch", "E_total",
                "efficiency", "E_pitch_ratio", "E_yaw_joint_states", "E_pitch_joint_states",
                "distance_monitor", "speed_monitor"):
        assert math.isnan(f[key]), key


def test_one_joint_state_sample():
    f = run_figures(make_run(t=(4.0,), cm_t=(), cm_xy=np.empty((0, 2))))
    assert f["t_end"] == 4.0 and f["duration"] == 0.0 and math.isnan(f["speed"])
    assert f["E_yaw_joint_states"] == 0.0 and f["E_pitch_joint_states"] == 0.0


def test_no_energy_state():
    f = run_figures(make_run(es=energy(totals=(), distance=(), speed=())))
    for key in ("E_yaw", "E_pitch", "E_total", "efficiency", "E_pitch_ratio",
                "distance_monitor", "speed_monitor"):
        assert math.isnan(f[key]), key
    assert f["distance"] == 5.0  # the CM's figures do not need the monitor


def test_zero_energy_has_no_ratio_or_efficiency():
    f = run_figures(make_run(es=energy(totals=((0.0, 0.0, 0.0),) * 2, distance=(0.0, 0.0),
                                       speed=(0.0, 0.0))))
    assert (f["E_yaw"], f["E_pitch"], f["E_total"]) == (0.0, 0.0, 0.0)
    assert math.isnan(f["E_pitch_ratio"]) and math.isnan(f["efficiency"])
    # under a joule: the ratio is still a ratio
    f = run_figures(make_run(es=energy(totals=((0.0, 0.0, 0.0), (0.3, 0.2, 0.5)),
                                       distance=(0.0, 1.0), speed=(0.0, 2.0))))
    assert f["E_pitch_ratio"] == pytest.approx(0.4, rel=1e-15)
    assert f["efficiency"] == 10.0  # 5 m per 0.5 J


def test_settings_missing():
    f = run_figures(make_run(settings={}, faults=["the run was cut short"]))
    assert f["energy_reading"] == "joint"  # energy.DEFAULT_READING
    assert f["status"] == "unknown" and f["infeasible_steps"] is None
    assert f["changes"] == [] and f["complete"] is False
    assert f["clean"] is False and f["faults"] == ["the run was cut short"]
    f = run_figures(make_run(settings={"changes": None}))
    assert f["changes"] == []


def test_the_motor_reading_of_the_settings():
    """Under the motor reading the heats are divided by the gear ratio squared (76 yaw, 51
    pitch): the joint-state cross-check follows the run's reading, and so does the row."""
    run = make_run(settings={"energy_reading": "motor"}, tau_hat=np.full((3, NJ), 0.4))
    f = run_figures(run)
    assert f["energy_reading"] == "motor"
    assert f["E_yaw_joint_states"] == pytest.approx(
        NJ * (1.0 + 4.6e4 / 76.0**2 * 0.25 / 76.0**2), rel=1e-12)
    assert f["E_pitch_joint_states"] == pytest.approx(
        NJ * 8.1e2 / 51.0**2 * 0.16 / 51.0**2, rel=1e-12)


def test_joint_state_energy_of_a_run_without_joints_samples():
    e_yaw, e_pitch = joint_state_energy(make_run(t=()))
    assert e_yaw.shape == (0,) and e_pitch.shape == (0,)
