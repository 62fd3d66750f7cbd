"""Rare shapes of a bag's messages that the synthetic bag writer of the other bag tests does not
make (docs/mutation.md, "Not killed"): joint states with names of one or two entries, or none.
Expected values are worked by hand from the messages."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from snake_bags.bag_analysis import _joint_states


def _js(names, pos, vel, eff, sec=3, nanosec=500_000_000):
    stamp = SimpleNamespace(sec=sec, nanosec=nanosec)
    return SimpleNamespace(header=SimpleNamespace(stamp=stamp), name=list(names),
                           position=list(pos), velocity=list(vel), effort=list(eff))


def test_two_unnamed_joints_are_one_yaw_and_one_pitch():
    # two names, neither yaw_<k> nor pitch_<k>: the first half (one) is yaw, the rest pitch
    got = _joint_states([_js(["a", "b"], [0.1, 0.2], [1.0, 2.0], [3.0, 4.0])])
    assert got["t"].tolist() == [3.5]
    assert got["phi"].tolist() == [[0.1]] and got["phi_dot"].tolist() == [[1.0]]
    assert got["tau"].tolist() == [[3.0]] and got["tau_hat"].tolist() == [[4.0]]


def test_one_name_means_every_position_is_yaw():
    # one name only: the joints are counted from the positions (three), all yaw; the pitch
    # indices 3..5 lie past the efforts, so the pitch efforts are unknown (NaN)
    got = _joint_states([_js(["only"], [0.1, 0.2, 0.3], [1.0, 2.0, 3.0], [4.0, 5.0, 6.0])])
    assert got["phi"].tolist() == [[0.1, 0.2, 0.3]]
    assert got["tau"].tolist() == [[4.0, 5.0, 6.0]]
    assert got["tau_hat"].shape == (1, 3) and np.isnan(got["tau_hat"]).all()


def test_no_names_and_no_positions_give_empty_series():
    # no names, no positions: no joints (empty index lists), one row per message
    got = _joint_states([_js([], [], [], []), _js([], [], [], [], sec=4, nanosec=0)])
    assert got["t"].tolist() == [3.5, 4.0]
    for key in ("phi", "phi_dot", "tau", "tau_hat"):
        assert got[key].shape == (2, 0)
