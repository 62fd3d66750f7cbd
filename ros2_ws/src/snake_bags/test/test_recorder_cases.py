"""BagRecorder read back by independent readers: the MCAP chunk CRCs (Foxglove's mcap reader
checks them, and each is the CRC-32 of its chunk's uncompressed records), the run settings (a
String message per set_settings on the namespaced topic, merged, and metadata.yaml's custom
data at close), close idempotent, the sqlite3 commits on a fake clock (rows visible to another
connection while the recorder is open), and the message-file search."""

from __future__ import annotations

import json
import sqlite3
import zlib
from pathlib import Path

import numpy as np
import pytest
import yaml
from rosbags.highlevel import AnyReader
from snake_bags import recorder
from snake_bags.recorder import (
    SETTINGS_KEY,
    BagRecorder,
    find_msg_files,
    make_typestore,
)

pytestmark = pytest.mark.skipif(not find_msg_files('snake_msgs'),
                                reason='snake_msgs not built (source scripts/env.sh)')
mcap_reader = pytest.importorskip('mcap.reader')
mcap_records = pytest.importorskip('mcap.records')
mcap_stream = pytest.importorskip('mcap.stream_reader')


def _clock(store, k: int):
    Clock, Time = store.types['rosgraph_msgs/msg/Clock'], store.types['builtin_interfaces/msg/Time']
    return Clock(clock=Time(sec=k, nanosec=0))


def _write_chunks(path: Path, count: int) -> None:
    """``count`` clocks with 2 kB of payload each on a String topic, enough for several chunks."""
    store = make_typestore()
    String = store.types['std_msgs/msg/String']
    with BagRecorder(path, 'mcap', typestore=store) as rec:
        for k in range(count):
            rec.write('/clock', 'rosgraph_msgs/msg/Clock', _clock(store, k), 10**9 * k)
            rec.write('/pad', 'std_msgs/msg/String', String(data=f'{k:06d}' * 400), 10**9 * k + 1)


def test_mcap_chunks_carry_their_crc(tmp_path: Path) -> None:
    _write_chunks(tmp_path / 'bag', 600)  # ~1.2 MB: rosbags closes a chunk every 1 MiB or so
    (mcap_file,) = (tmp_path / 'bag').glob('*.mcap')
    chunks = 0
    with open(mcap_file, 'rb') as f:
        for rec in mcap_stream.StreamReader(f, emit_chunks=True).records:
            if isinstance(rec, mcap_records.Chunk):
                assert rec.compression in ('', 'zstd', 'lz4')
                data = rec.data
                if rec.compression == 'zstd':
                    import zstandard
                    data = zstandard.ZstdDecompressor().decompress(
                        data, max_output_size=rec.uncompressed_size)
                elif rec.compression == 'lz4':
                    import lz4.frame
                    data = lz4.frame.decompress(data)
                assert len(data) == rec.uncompressed_size
                assert rec.uncompressed_crc == zlib.crc32(data) != 0
                chunks += 1
    assert chunks >= 2
    with open(mcap_file, 'rb') as f:  # every message there, the CRCs checked by the reader
        reader = mcap_reader.make_reader(f, validate_crcs=True)
        got = [(ch.topic, m.log_time) for _, ch, m in reader.iter_messages()]
    assert [t for topic, t in got if topic == '/clock'] == [10**9 * k for k in range(600)]
    assert sum(topic == '/pad' for topic, _ in got) == 600


def _settings_messages(bag: Path) -> list[tuple[str, int, dict]]:
    with AnyReader([bag]) as reader:
        return [(c.topic, t, json.loads(reader.deserialize(d, c.msgtype).data))
                for c, t, d in reader.messages() if c.msgtype == 'std_msgs/msg/String']


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_settings_are_merged_and_kept(tmp_path: Path, storage: str) -> None:
    bag = tmp_path / 'bag'
    store = make_typestore()
    rec = BagRecorder(bag, storage, typestore=store, namespace='snake2')
    assert rec.settings_topic == '/snake2/energy/run_settings'
    rec.set_settings(5, gait='sidewinding', alpha=0.5)
    rec.set_settings(7, alpha=0.7, complete=True)
    assert rec.settings == {'gait': 'sidewinding', 'alpha': 0.7, 'complete': True}
    assert rec.counts == {'/snake2/energy/run_settings': 2}
    rec.close()
    rec.close()  # idempotent
    assert rec.closed and not rec.write('/clock', 'rosgraph_msgs/msg/Clock', _clock(store, 1), 9)
    assert _settings_messages(bag) == [
        ('/snake2/energy/run_settings', 5, {'gait': 'sidewinding', 'alpha': 0.5}),
        ('/snake2/energy/run_settings', 7, {'gait': 'sidewinding', 'alpha': 0.7,
                                            'complete': True})]
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert json.loads(meta['custom_data'][SETTINGS_KEY]) == {
        'gait': 'sidewinding', 'alpha': 0.7, 'complete': True}
    assert meta['message_count'] == 2


def test_no_settings_no_custom_data(tmp_path: Path) -> None:
    store = make_typestore()
    with BagRecorder(tmp_path / 'bag', 'mcap', typestore=store) as rec:
        assert rec.settings_topic == '/energy/run_settings'
        rec.write('/clock', 'rosgraph_msgs/msg/Clock', _clock(store, 0), 1)
    meta = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())
    assert SETTINGS_KEY not in (meta['rosbag2_bagfile_information'].get('custom_data') or {})


def test_unknown_type_and_raw_bytes(tmp_path: Path) -> None:
    store = make_typestore()
    with BagRecorder(tmp_path / 'bag', 'mcap', typestore=store) as rec:
        with pytest.raises(KeyError, match="unknown message type 'no_pkg/msg/Nope' for /x"):
            rec.write('/x', 'no_pkg/msg/Nope', b'\0\1\0\0', 1)
        assert rec.counts == {}
        raw = store.serialize_cdr(_clock(store, 3), 'rosgraph_msgs/msg/Clock')
        assert rec.write('/clock', 'rosgraph_msgs/msg/Clock', bytearray(raw), 2)
        assert rec.write('/clock', 'rosgraph_msgs/msg/Clock', memoryview(raw), 3)
        assert rec.write('/clock', 'rosgraph_msgs/msg/Clock', _clock(store, 4), 4)
        assert rec.add_topic('/clock', 'rosgraph_msgs/msg/Clock') is rec.add_topic(
            '/clock', 'whatever: the connection is known')
        assert rec.counts == {'/clock': 3}
    with AnyReader([tmp_path / 'bag']) as reader:
        got = [(t, reader.deserialize(d, c.msgtype).clock.sec) for c, t, d in reader.messages()]
    assert got == [(2, 3), (3, 3), (4, 4)]


def test_sqlite3_commits_every_interval(tmp_path: Path, monkeypatch) -> None:
    """A killed recorder keeps the rows committed: with the clock at 0.4 s past the last
    commit nothing is visible to another connection; at COMMIT_INTERVAL_S (0.5 s) all is."""
    now = [100.0]
    monkeypatch.setattr(recorder.time, 'monotonic', lambda: now[0])
    store = make_typestore()
    bag = tmp_path / 'bag'
    rec = BagRecorder(bag, 'sqlite3', typestore=store)
    (db,) = bag.glob('*.db3')

    def rows() -> int:
        con = sqlite3.connect(db, timeout=0.1)
        try:
            return con.execute('SELECT COUNT(*) FROM messages').fetchone()[0]
        except sqlite3.OperationalError:  # no table committed yet
            return 0
        finally:
            con.close()

    now[0] = 100.4
    rec.write('/clock', 'rosgraph_msgs/msg/Clock', _clock(store, 0), 1)
    assert rows() == 0
    now[0] = 100.5
    rec.write('/clock', 'rosgraph_msgs/msg/Clock', _clock(store, 1), 2)
    assert rows() == 2
    now[0] = 100.99  # 0.49 s after that commit
    rec.write('/clock', 'rosgraph_msgs/msg/Clock', _clock(store, 2), 3)
    assert rows() == 2
    now[0] = 101.0
    rec.write('/clock', 'rosgraph_msgs/msg/Clock', _clock(store, 3), 4)
    assert rows() == 4
    rec.close()
    assert rows() == 4


def test_mcap_writes_no_commit(tmp_path: Path, monkeypatch) -> None:
    now = [0.0]
    monkeypatch.setattr(recorder.time, 'monotonic', lambda: now[0])
    store = make_typestore()
    with BagRecorder(tmp_path / 'bag', 'mcap', typestore=store) as rec:
        now[0] = 10.0  # past the interval: an MCAP writer has no sqlite connection to commit
        assert rec.write('/clock', 'rosgraph_msgs/msg/Clock', _clock(store, 0), 1)


def test_find_msg_files_takes_the_first_prefix_that_has_them(tmp_path: Path) -> None:
    for name, files in (('a', []), ('b', ['Two.msg', 'One.msg']), ('c', ['Three.msg'])):
        d = tmp_path / name / 'share' / 'pkg' / 'msg'
        d.mkdir(parents=True)
        for f in files:
            (d / f).write_text('int32 x\n')
        (d / 'README.txt').write_text('not a message')
    prefixes = [str(tmp_path / n) for n in ('a', 'b', 'c')]
    assert [p.name for p in find_msg_files('pkg', prefixes)] == ['One.msg', 'Two.msg']
    assert find_msg_files('pkg', prefixes[2:]) == [tmp_path / 'c/share/pkg/msg/Three.msg']
    assert find_msg_files('other', prefixes) == []
    store = make_typestore(('pkg',), prefixes)
    assert {'pkg/msg/One', 'pkg/msg/Two'} <= set(store.fielddefs)
    assert 'pkg/msg/Three' not in store.fielddefs
    assert 'std_msgs/msg/String' in store.fielddefs  # on top of the Jazzy store
    with pytest.raises(FileNotFoundError, match=r'no share/nothere/msg/\*\.msg under'):
        make_typestore(('pkg', 'nothere'), prefixes)


def test_find_msg_files_reads_ament_prefix_path(tmp_path: Path, monkeypatch) -> None:
    d = tmp_path / 'p' / 'share' / 'pkg' / 'msg'
    d.mkdir(parents=True)
    (d / 'M.msg').write_text('float64 y\n')
    monkeypatch.setenv('AMENT_PREFIX_PATH', f"{tmp_path / 'none'}:{tmp_path / 'p'}")
    assert find_msg_files('pkg') == [d / 'M.msg']
    store = make_typestore(('pkg',))
    msg = store.types['pkg/msg/M'](y=np.float64(2.5))
    assert store.deserialize_cdr(store.serialize_cdr(msg, 'pkg/msg/M'), 'pkg/msg/M').y == 2.5


def test_refusals_name_the_problem(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"^storage must be one of mcap, sqlite3; got 'zip'$"):
        BagRecorder(tmp_path / 'b', 'zip')
    (tmp_path / 'taken').mkdir()
    with pytest.raises(FileExistsError, match='taken exists'):
        BagRecorder(tmp_path / 'taken', 'mcap')


def test_defaults_are_mcap_and_the_snake_msgs_store(tmp_path: Path) -> None:
    """No storage, no typestore: an MCAP bag whose typestore knows snake_msgs (found under
    AMENT_PREFIX_PATH), the settings on the root namespace's topic."""
    with BagRecorder(tmp_path / 'bag') as rec:
        assert rec.storage == 'mcap' and rec.settings_topic == '/energy/run_settings'
        forces = rec.typestore.types['snake_msgs/msg/NormalForces'](
            header=rec.typestore.types['std_msgs/msg/Header'](
                stamp=rec.typestore.types['builtin_interfaces/msg/Time'](sec=1, nanosec=2),
                frame_id=''), step=4, p=np.array([1.5, 0.0]), grounded=np.array([True, False]),
            fallback=False, c_xo=0.1, c_yo=0.5, friction='viscous')
        assert rec.write('/sim/normal_forces', 'snake_msgs/msg/NormalForces', forces, 5)
    assert [p.suffix for p in (tmp_path / 'bag').iterdir() if p.name != 'metadata.yaml'] == [
        '.mcap']
    with AnyReader([tmp_path / 'bag']) as reader:
        (got,) = [reader.deserialize(d, c.msgtype) for c, _, d in reader.messages()]
    assert got.step == 4 and list(got.grounded) == [True, False]


def test_a_given_typestore_is_used(tmp_path: Path) -> None:
    d = tmp_path / 'p' / 'share' / 'mypkg' / 'msg'
    d.mkdir(parents=True)
    (d / 'Sample.msg').write_text('float64 value\n')
    store = make_typestore(('mypkg',), [str(tmp_path / 'p')])
    with BagRecorder(tmp_path / 'bag', 'sqlite3', typestore=store) as rec:
        assert rec.typestore is store
        msg = store.types['mypkg/msg/Sample'](value=np.float64(1.25))
        assert rec.write('/s', 'mypkg/msg/Sample', msg, 7)
    with AnyReader([tmp_path / 'bag']) as reader:  # the bag carries the definition
        got = [(c.msgtype, t, reader.deserialize(d, c.msgtype).value)
               for c, t, d in reader.messages()]
    assert got == [('mypkg/msg/Sample', 7, 1.25)]


def test_no_ament_prefix_path_finds_nothing(monkeypatch) -> None:
    monkeypatch.delenv('AMENT_PREFIX_PATH', raising=False)
    assert find_msg_files('snake_msgs') == []
    with pytest.raises(FileNotFoundError, match='snake_msgs'):
        make_typestore()
