"""BagRecorder: custom (snake_msgs) and standard types, raw CDR bytes and message objects."""

import os
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from snake_bags.recorder import BagRecorder, find_msg_files, make_typestore

pytestmark = pytest.mark.skipif(not find_msg_files('snake_msgs'),
                                reason='snake_msgs not built (source scripts/env.sh)')


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_roundtrip(tmp_path: Path, storage: str) -> None:
    store = make_typestore()
    Time = store.types['builtin_interfaces/msg/Time']
    Header = store.types['std_msgs/msg/Header']
    Clock = store.types['rosgraph_msgs/msg/Clock']
    Forces = store.types['snake_msgs/msg/NormalForces']
    bag = tmp_path / 'bag'
    with BagRecorder(bag, storage, typestore=store) as rec:
        for k in range(3):
            clock = Clock(clock=Time(sec=k, nanosec=5))
            raw = store.serialize_cdr(clock, 'rosgraph_msgs/msg/Clock')
            assert rec.write('/clock', 'rosgraph_msgs/msg/Clock', raw, 10 + k)  # bytes
            mask = Forces(header=Header(stamp=Time(sec=k, nanosec=0), frame_id=''), step=k,
                          p=np.ones(3), grounded=np.array([True, False, k == 1]),
                          fallback=False, c_xo=0.1, c_yo=0.5, friction='viscous')
            assert rec.write('/sim/normal_forces', 'snake_msgs/msg/NormalForces', mask, 20 + k)
        assert rec.counts == {'/clock': 3, '/sim/normal_forces': 3}
    assert not rec.write('/clock', 'rosgraph_msgs/msg/Clock', raw, 99)  # closed
    with AnyReader([bag]) as reader:
        assert {c.topic for c in reader.connections} == {'/clock', '/sim/normal_forces'}
        got = [(c.topic, t, reader.deserialize(d, c.msgtype))
               for c, t, d in reader.messages()]
    clocks = [m.clock.sec for topic, _, m in got if topic == '/clock']
    masks = [m for topic, _, m in got if topic == '/sim/normal_forces']
    assert clocks == [0, 1, 2]
    assert [m.step for m in masks] == [0, 1, 2]
    assert list(masks[1].grounded) == [True, False, True]
    assert masks[0].friction == 'viscous'


def test_refuses_existing_path_and_bad_storage(tmp_path: Path) -> None:
    with pytest.raises(FileExistsError):
        BagRecorder(tmp_path, 'mcap')
    with pytest.raises(ValueError, match='storage'):
        BagRecorder(tmp_path / 'b', 'zip')


def test_missing_package_is_clear(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match='no_such_pkg'):
        make_typestore(('no_such_pkg',), prefixes=[str(tmp_path)])
    assert os.environ.get('AMENT_PREFIX_PATH')
