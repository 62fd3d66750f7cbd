"""recover on MCAP files built byte by byte: cut at a known byte, the kept messages, the
complete chunks and the dropped bytes are exact counts worked out from the layout.

The file: magic (8 bytes); a schema (id 40001) and two channel records: /chat (id 40000, ids
past 2^15 so that a signed read shows) and /raw (id 7, no schema: not recoverable); chunk 1,
lz4-compressed, with 3 /chat messages; chunk 2, uncompressed, with 2 /chat, 1 /raw and 1
/echo (id 3, stamped before the /chat ones beside it: the rebuilt bag is in time order); one
/chat message outside any chunk, stamped earlier than all (t = 5); an empty-bodied record
(9 bytes) of an opcode the reader ignores; then chunk 3 with 4 messages, which the cuts below
tear. Every chunk carries its CRC (chunk 1's is past 2^31).
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import lz4.frame
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from snake_bags.recorder import find_msg_files, make_typestore
from snake_bags.recover import MAGIC, RecoverError, recover, scan_mcap

pytestmark = pytest.mark.skipif(not find_msg_files("snake_msgs"),
                                reason="snake_msgs not built (source scripts/env.sh)")

MSGTYPE = "std_msgs/msg/String"
CHAT, RAW, ECHO, SCHEMA = 40000, 7, 3, 40001


def record(op: int, body: bytes) -> bytes:
    return bytes([op]) + struct.pack("<Q", len(body)) + body


def string(s: str) -> bytes:
    return struct.pack("<I", len(s)) + s.encode()


def cdr_string(text: str) -> bytes:
    data = text.encode() + b"\0"
    return b"\x00\x01\x00\x00" + struct.pack("<I", len(data)) + data


def message(t: int, text: str, channel: int = CHAT) -> bytes:
    return record(0x05, struct.pack("<HIQQ", channel, t, t, t) + cdr_string(text))


def chunk(msgs: list[bytes], compression: str = "") -> bytes:
    inner = b"".join(msgs)
    data = lz4.frame.compress(inner) if compression == "lz4" else inner
    return record(0x06, struct.pack("<QQQI", 0, 0, len(inner), zlib.crc32(inner))
                  + string(compression) + struct.pack("<Q", len(data)) + data)


CHUNK1 = [message(10 + i, f"a{i}") for i in range(3)]
TEXTS = {10: "a0", 11: "a1", 12: "a2", 20: "b0", 21: "b1", 22: "r", 15: "e", 5: "l"}
CHANNEL = {22: RAW, 15: ECHO}


def layout() -> tuple[bytes, dict[str, int]]:
    """The file, and the byte offsets where its parts end."""
    parts = [MAGIC,
             record(0x03, struct.pack("<H", SCHEMA) + string(MSGTYPE) + string("ros2msg")
                    + string("")),
             record(0x04, struct.pack("<HH", CHAT, SCHEMA) + string("/chat") + string("cdr")
                    + struct.pack("<I", 0)),
             record(0x04, struct.pack("<HH", RAW, 0) + string("/raw") + string("cdr")
                    + struct.pack("<I", 0)),
             record(0x04, struct.pack("<HH", ECHO, SCHEMA) + string("/echo") + string("cdr")
                    + struct.pack("<I", 0)),
             chunk(CHUNK1, "lz4"),
             chunk([message(20, "b0"), message(21, "b1"), message(22, "r", RAW),
                    message(15, "e", ECHO)]),
             message(5, "l"),
             record(0x80, b""),
             chunk([message(40 + i, f"d{i}") for i in range(4)])]
    ends, at = {}, 0
    for name, part in zip(("magic", "schema", "chat", "raw", "echo", "chunk1", "chunk2",
                           "loose", "empty", "chunk3"), parts, strict=True):
        at += len(part)
        ends[name] = at
    return b"".join(parts), ends


def test_the_layout_exercises_wide_fields():
    assert zlib.crc32(b"".join(CHUNK1)) >= 2**31  # a signed CRC would not match


def bag_cut_at(tmp_path: Path, nbytes: int, data: bytes | None = None) -> Path:
    data = layout()[0] if data is None else data
    folder = tmp_path / "bag"
    folder.mkdir()
    (folder / "bag_0.mcap").write_bytes(data[:nbytes])
    return folder


@pytest.mark.parametrize(("cut", "times"), [
    ("chunk3", [10, 11, 12, 20, 21, 22, 15, 5, 40, 41, 42, 43]),  # nothing torn
    ("empty", [10, 11, 12, 20, 21, 22, 15, 5]),  # cut right after a complete (empty) record
    ("loose", [10, 11, 12, 20, 21, 22, 15, 5]),  # cut exactly after the loose message
    ("chunk2", [10, 11, 12, 20, 21, 22, 15]),
])
def test_cut_at_a_record_boundary_keeps_every_record(tmp_path, cut, times):
    _, ends = layout()
    folder = bag_cut_at(tmp_path, ends[cut])
    channels, msgs, n_chunks, dropped = scan_mcap(folder / "bag_0.mcap")
    assert channels == {CHAT: ("/chat", MSGTYPE), RAW: ("/raw", ""),  # no schema: no type
                        ECHO: ("/echo", MSGTYPE)}
    assert [t for _, t, _ in msgs] == times  # in file order
    assert (n_chunks, dropped) == (3 if cut == "chunk3" else 2, 0)
    for cid, t, data in msgs:  # each message's bytes exactly, nothing of the next record
        assert cid == CHANNEL.get(t, CHAT)
        assert data == cdr_string(TEXTS.get(t, f"d{t - 40}"))


@pytest.mark.parametrize("into", [1, 8, 9, 10, 40, -5])
def test_a_torn_last_chunk_is_dropped_with_its_exact_bytes(tmp_path, into):
    _, ends = layout()
    size = ends["chunk3"] - ends["empty"]
    into = into % size  # -5: all of chunk 3 but its last 5 bytes
    folder = bag_cut_at(tmp_path, ends["empty"] + into)
    _, msgs, n_chunks, dropped = scan_mcap(folder / "bag_0.mcap")
    assert (len(msgs), n_chunks, dropped) == (8, 2, into)
    got = recover(folder, make_typestore())
    assert got.bag == folder
    assert got.counts == {"/chat": 6, "/echo": 1} and got.chunks == 2
    assert got.dropped_bytes == into
    assert (folder / "bag_0.mcap.damaged").exists()
    assert [p.suffix for p in folder.iterdir() if p.suffix in (".mcap", ".db3")] == [".mcap"]
    with AnyReader([folder]) as reader:
        texts = [reader.deserialize(d, c.msgtype).data for c, _, d in reader.messages()]
    assert texts == ["l", "a0", "a1", "a2", "e", "b0", "b1"]
    rebuilt = next(folder.glob("*.mcap"))  # written in time order, whatever the channel
    assert [t for _, t, _ in scan_mcap(rebuilt)[1]] == [5, 10, 11, 12, 15, 20, 21]


def test_a_chunk_with_a_wrong_crc_is_not_read(tmp_path):
    data, ends = layout()
    at = ends["chunk2"] - 3  # a byte inside chunk 2's last message
    bad = data[:at] + bytes([data[at] ^ 0xFF]) + data[at + 1:]
    folder = bag_cut_at(tmp_path, len(bad), bad)
    _, messages, chunks, left = scan_mcap(folder / "bag_0.mcap")
    times = sorted(t for _, t, _ in messages)
    assert not {20, 21, 22, 15} & set(times)  # chunk 2's messages: its CRC does not match
    assert {5, 40, 41, 42, 43} <= set(times)  # the loose message and chunk 3 are kept
    assert chunks == 2  # chunks 1 and 3
    assert left == ends["chunk2"] - ends["chunk1"] - 9  # chunk 2's body (record: op + length)


def test_only_the_types_the_typestore_knows_are_kept(tmp_path):
    _, ends = layout()
    folder = bag_cut_at(tmp_path, ends["empty"])
    before = (folder / "bag_0.mcap").read_bytes()
    with pytest.raises(RecoverError, match="no message could be recovered .* 2 complete chunks"):
        recover(folder, get_typestore(Stores.EMPTY))  # none of its types known: nothing kept
    assert (folder / "bag_0.mcap").read_bytes() == before  # and the file left as it was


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
    got = recover(folder)  # the recorder's typestore by default
    assert got.counts == {"/chat": 3, "/other": 1} and got.chunks == 0
    assert got.dropped_bytes == 0 and list(folder.glob("*.db3.damaged"))
    assert [p.suffix for p in folder.iterdir() if p.suffix in (".mcap", ".db3")] == [".db3"]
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
