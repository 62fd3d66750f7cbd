"""recover on MCAP files built byte by byte: cut at a known byte, the kept messages, the
complete chunks and the dropped bytes are exact counts worked out from the layout.

The file: magic (8 bytes); a schema and a channel record; chunk 1 with 3 messages, chunk 2
with 2; one message outside any chunk; an empty-bodied record (9 bytes) of an opcode the
reader ignores; then chunk 3 with 4 messages, which the cuts below tear.
"""

from __future__ import annotations

import struct
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader
from snake_bags.recorder import find_msg_files, make_typestore
from snake_bags.recover import MAGIC, RecoverError, recover, scan_mcap

pytestmark = pytest.mark.skipif(not find_msg_files("snake_msgs"),
                                reason="snake_msgs not built (source scripts/env.sh)")

MSGTYPE = "std_msgs/msg/String"


def record(op: int, body: bytes) -> bytes:
    return bytes([op]) + struct.pack("<Q", len(body)) + body


def string(s: str) -> bytes:
    return struct.pack("<I", len(s)) + s.encode()


def cdr_string(text: str) -> bytes:
    data = text.encode() + b"\0"
    return b"\x00\x01\x00\x00" + struct.pack("<I", len(data)) + data


def message(t: int, text: str) -> bytes:
    return record(0x05, struct.pack("<HIQQ", 1, t, t, t) + cdr_string(text))


def chunk(msgs: list[bytes]) -> bytes:
    inner = b"".join(msgs)
    return record(0x06, struct.pack("<QQQI", 0, 0, len(inner), 0) + string("")
                  + struct.pack("<Q", len(inner)) + inner)


def layout() -> tuple[bytes, dict[str, int]]:
    """The file, and the byte offsets where its parts end."""
    parts = [MAGIC,
             record(0x03, struct.pack("<H", 1) + string(MSGTYPE) + string("ros2msg")
                    + string("")),
             record(0x04, struct.pack("<HH", 1, 1) + string("/chat") + string("cdr")
                    + struct.pack("<I", 0)),
             chunk([message(10 + i, f"a{i}") for i in range(3)]),
             chunk([message(20 + i, f"b{i}") for i in range(2)]),
             message(30, "c"),
             record(0x80, b""),
             chunk([message(40 + i, f"d{i}") for i in range(4)])]
    ends, at = {}, 0
    for name, part in zip(("magic", "schema", "channel", "chunk1", "chunk2", "loose", "empty",
                           "chunk3"), parts, strict=True):
        at += len(part)
        ends[name] = at
    return b"".join(parts), ends


def bag_cut_at(tmp_path: Path, nbytes: int) -> Path:
    data, _ = layout()
    folder = tmp_path / "bag"
    folder.mkdir()
    (folder / "bag_0.mcap").write_bytes(data[:nbytes])
    return folder


@pytest.mark.parametrize(("cut", "messages", "chunks"), [
    ("chunk3", 10, 3),  # nothing torn: every record kept
    ("empty", 6, 2),    # cut exactly after a complete (empty) record
    ("loose", 6, 2),    # cut exactly after the loose message
    ("chunk2", 5, 2),
])
def test_cut_at_a_record_boundary_keeps_every_record(tmp_path, cut, messages, chunks):
    _, ends = layout()
    folder = bag_cut_at(tmp_path, ends[cut])
    channels, msgs, n_chunks, dropped = scan_mcap(folder / "bag_0.mcap")
    assert channels == {1: ("/chat", MSGTYPE)}
    assert (len(msgs), n_chunks, dropped) == (messages, chunks, 0)
    assert [t for _, t, _ in msgs][-1] == {10: 43, 6: 30, 5: 21}[messages]


@pytest.mark.parametrize("into", [1, 8, 9, 10, 40])
def test_a_torn_last_chunk_is_dropped_with_its_exact_bytes(tmp_path, into):
    _, ends = layout()
    folder = bag_cut_at(tmp_path, ends["empty"] + into)  # `into` bytes of chunk 3
    _, msgs, n_chunks, dropped = scan_mcap(folder / "bag_0.mcap")
    assert (len(msgs), n_chunks, dropped) == (6, 2, into)
    got = recover(folder, make_typestore())
    assert got.counts == {"/chat": 6} and got.chunks == 2 and got.dropped_bytes == into
    assert (folder / "bag_0.mcap.damaged").exists()
    with AnyReader([folder]) as reader:
        stamps = [t for _, t, _ in reader.messages()]
        texts = [reader.deserialize(d, c.msgtype).data for c, _, d in reader.messages()]
    assert stamps == [10, 11, 12, 20, 21, 30]
    assert texts == ["a0", "a1", "a2", "b0", "b1", "c"]


def test_not_an_mcap_and_nothing_to_recover(tmp_path):
    folder = tmp_path / "bag"
    folder.mkdir()
    (folder / "bag_0.mcap").write_bytes(b"\x89MCAP1\r\n" + b"\0" * 20)
    with pytest.raises(RecoverError, match="not an MCAP file"):
        recover(folder, make_typestore())
    with pytest.raises(RecoverError, match="not a folder"):
        recover(folder / "bag_0.mcap")
    (folder / "extra.db3").write_bytes(b"")
    with pytest.raises(RecoverError, match="expected one .mcap or .db3 file, found 2"):
        recover(folder)


def test_sqlite3_recording_without_metadata_keeps_every_committed_row(tmp_path):
    from rosbags.rosbag2 import StoragePlugin, Writer
    store = make_typestore()
    String = store.types[MSGTYPE]
    folder = tmp_path / "bag"
    with Writer(folder, version=9, storage_plugin=StoragePlugin.SQLITE3) as w:
        chat = w.add_connection("/chat", MSGTYPE, typestore=store)
        other = w.add_connection("/other", MSGTYPE, typestore=store)
        for t in (30, 10, 20):  # written out of order: recovered in time order
            w.write(chat, t, store.serialize_cdr(String(data=f"m{t}"), MSGTYPE))
        w.write(other, 15, store.serialize_cdr(String(data="o"), MSGTYPE))
    (folder / "metadata.yaml").unlink()  # what a killed recorder leaves
    got = recover(folder, store)
    assert got.counts == {"/chat": 3, "/other": 1} and got.chunks == 0
    assert got.dropped_bytes == 0 and list(folder.glob("*.db3.damaged"))
    with AnyReader([folder]) as reader:
        seen = [(c.topic, t, reader.deserialize(d, c.msgtype).data)
                for c, t, d in reader.messages()]
    assert seen == [("/chat", 10, "m10"), ("/other", 15, "o"), ("/chat", 20, "m20"),
                    ("/chat", 30, "m30")]
    with pytest.raises(RecoverError, match="has a metadata.yaml already"):
        recover(folder, store)


def test_sqlite3_that_is_not_a_database(tmp_path):
    folder = tmp_path / "bag"
    folder.mkdir()
    (folder / "bag_0.db3").write_bytes(b"not sqlite" * 100)
    with pytest.raises(RecoverError, match="not a rosbag2 sqlite3 database"):
        recover(folder, make_typestore())
