"""A recorder killed with SIGKILL: the recover tool keeps every complete MCAP chunk or every
committed sqlite3 row, and analysis reads the rebuilt bag."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader
from snake_bags.bag_analysis import BagError, resolve_bag
from snake_bags.recorder import SETTINGS_KEY, BagRecorder, find_msg_files
from snake_study.cli import recover as recover_cli

pytestmark = pytest.mark.skipif(not find_msg_files('snake_msgs'),
                                reason='snake_msgs not built (source scripts/env.sh)')

KILLED = '''
import os, signal, sys, time
from snake_bags.recorder import BagRecorder
rec = BagRecorder(sys.argv[1], sys.argv[2])
rec.set_settings(1, gait='sidewinding', complete=False)
Clock = rec.typestore.types['rosgraph_msgs/msg/Clock']
Time = rec.typestore.types['builtin_interfaces/msg/Time']
String = rec.typestore.types['std_msgs/msg/String']
for k in range(int(sys.argv[3])):
    rec.write('/clock', 'rosgraph_msgs/msg/Clock', Clock(clock=Time(sec=k, nanosec=0)), 10 + k)
    rec.write('/pad', 'std_msgs/msg/String', String(data='x' * 2000), 10 + k)  # MB of chunks
    if k == int(sys.argv[3]) // 2:
        time.sleep(0.6)  # past the sqlite3 commit interval
print(sum(rec.counts.values()), flush=True)
os.kill(os.getpid(), signal.SIGKILL)
'''


def killed_recording(tmp_path: Path, storage: str, count: int) -> tuple[Path, int]:
    bag = tmp_path / 'bag'
    proc = subprocess.run([sys.executable, '-c', KILLED, str(bag), storage, str(count)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == -9, proc.stderr
    return bag, int(proc.stdout)


@pytest.mark.parametrize(('storage', 'count'), [('mcap', 2000), ('sqlite3', 1000)])
def test_recover_a_killed_recording(tmp_path: Path, storage: str, count: int, capsys) -> None:
    bag, written = killed_recording(tmp_path, storage, count)
    assert not (bag / 'metadata.yaml').exists()
    with pytest.raises(BagError, match='recover'):
        resolve_bag(bag)
    assert recover_cli.main([str(bag)]) == 0
    assert 'messages on' in capsys.readouterr().out
    with AnyReader([bag]) as reader:
        got = [(c.topic, t) for c, t, _ in reader.messages()]
        settings = [reader.deserialize(d, c.msgtype) for c, _, d in reader.messages()
                    if c.topic == '/energy/run_settings']
    clocks = [t for topic, t in got if topic == '/clock']
    assert 0 < len(clocks) <= written
    assert clocks == list(range(10, 10 + len(clocks)))  # a prefix: nothing lost in between
    if storage == 'sqlite3':
        assert len(clocks) >= count // 2  # committed before the pause
    assert json.loads(settings[0].data)['gait'] == 'sidewinding'
    assert list(bag.glob('*.damaged'))


def test_recover_refuses_what_it_cannot_recover(tmp_path: Path, capsys) -> None:
    with BagRecorder(tmp_path / 'ok') as rec:
        rec.set_settings(1, complete=True)
    code = None
    for target in (tmp_path / 'ok', tmp_path / 'missing', tmp_path):
        with pytest.raises(SystemExit) as e:
            recover_cli.main([str(target)])
        code = e.value.code
        assert code == 2 and len(capsys.readouterr().err.strip().splitlines()) == 1


def test_settings_in_metadata_at_close(tmp_path: Path) -> None:
    with BagRecorder(tmp_path / 'b', 'mcap') as rec:
        rec.set_settings(1, gait='sidewinding', complete=False)
        rec.set_settings(2, complete=True, energy_reading='motor')
    with AnyReader([tmp_path / 'b']) as reader:
        custom = reader.readers[0].storage.metadata.custom
    assert json.loads(custom[SETTINGS_KEY]) == {'gait': 'sidewinding', 'complete': True,
                                                'energy_reading': 'motor'}


def test_recover_on_a_magic_only_mcap_is_an_error_leaving_it_in_place(tmp_path, capsys) -> None:
    """'success with 0 messages' and the original renamed, before."""
    from snake_bags.recover import MAGIC
    bag = tmp_path / 'bag'
    bag.mkdir()
    (bag / 'bag_0.mcap').write_bytes(MAGIC)
    with pytest.raises(SystemExit) as e:
        recover_cli.main([str(bag)])
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and len(err) == 1 and 'no message could be recovered' in err[0]
    assert sorted(p.name for p in bag.iterdir()) == ['bag_0.mcap']


def test_chunks_carry_their_crc_and_damage_inside_one_is_found(tmp_path) -> None:
    """Rosbags wrote every chunk's CRC as 0, so a flipped byte inside a chunk
    was read back silently; the recorder writes it, the reader and recover check it."""
    import struct
    from binascii import crc32

    from rosbags.rosbag2 import ReaderError
    from snake_bags.recover import MAGIC, OP_CHUNK, _records, scan_mcap
    with BagRecorder(tmp_path / 'b', 'mcap') as rec:
        String = rec.typestore.types['std_msgs/msg/String']
        for k in range(3000):  # several chunks
            rec.write('/pad', 'std_msgs/msg/String', String(data=f'{k:08d}' * 100), 10 + k)
    (mcap,) = (tmp_path / 'b').glob('*.mcap')
    data = bytearray(mcap.read_bytes())
    chunks, at = [], len(MAGIC)
    for op, body in _records(bytes(data), len(MAGIC))[0]:
        if op == OP_CHUNK:
            chunks.append(at)
        at += 9 + len(body)
    assert len(chunks) > 2
    for start in chunks:
        body_at = start + 9
        _t0, _t1, size, crc = struct.unpack_from('<QQQI', data, body_at)
        (clen,) = struct.unpack_from('<I', data, body_at + 28)
        assert data[body_at + 32:body_at + 32 + clen] == b''  # records stored uncompressed
        n_at = body_at + 32 + clen
        (n,) = struct.unpack_from('<Q', data, n_at)
        assert n == size and crc == crc32(bytes(data[n_at + 8:n_at + 8 + n])) != 0
    # flip one byte inside the second chunk's records
    body_at = chunks[1] + 9
    (clen,) = struct.unpack_from('<I', data, body_at + 28)
    data[body_at + 32 + clen + 8 + 100] ^= 0xFF
    mcap.write_bytes(bytes(data))
    with pytest.raises(ReaderError, match='(?i)crc|checksum'), AnyReader([tmp_path / 'b']) as r:
        for _ in r.messages():
            pass
    channels, messages, good, dropped = scan_mcap(mcap)
    assert good == len(chunks) - 1 and dropped > 0 and messages
