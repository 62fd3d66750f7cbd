"""Recover a bag whose recorder was killed (no rosbag2 metadata.yaml, an MCAP without footer):
keep every complete MCAP chunk, or every committed sqlite3 row, and rebuild the bag in place.

The damaged file is kept beside the rebuilt one with a ``.damaged`` suffix. Message types are
taken from the recording's own schemas (MCAP) or topics table (sqlite3); their definitions
come from the typestore (Jazzy plus snake_msgs, recorder.make_typestore).
"""

from __future__ import annotations

import shutil
import sqlite3
import struct
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

MAGIC = b"\x89MCAP0\r\n"
OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 0x03, 0x04, 0x05, 0x06


class RecoverError(ValueError):
    """Nothing recoverable at the path; the message names it."""


@dataclass(frozen=True)
class Recovered:
    """What a recovery kept: messages per topic, the chunks read and the bytes left out."""

    bag: Path
    counts: dict[str, int]
    chunks: int
    dropped_bytes: int


def _string(body: bytes, at: int) -> tuple[str, int]:
    (n,) = struct.unpack_from("<I", body, at)
    return body[at + 4:at + 4 + n].decode(), at + 4 + n


def _records(data: bytes, start: int) -> tuple[list[tuple[int, bytes]], int]:
    """The complete (opcode, body) records from ``start``, and where the complete part ends."""
    out, at = [], start
    while at + 9 <= len(data):
        op, length = data[at], struct.unpack_from("<Q", data, at + 1)[0]
        if at + 9 + length > len(data):
            break
        out.append((op, data[at + 9:at + 9 + length]))
        at += 9 + length
    return out, at


def scan_mcap(path: Path) -> tuple[dict[int, tuple[str, str]], list[tuple[int, int, bytes]],
                                   int, int]:
    """Channels {id: (topic, msgtype)}, messages [(channel, log_time, data)], the number of
    complete chunks and the bytes left out, from an MCAP file with or without its summary."""
    from rosbags.rosbag2.storage_mcap import decompress

    data = path.read_bytes()
    if not data.startswith(MAGIC):
        raise RecoverError(f"{path}: not an MCAP file")
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str]] = {}
    messages: list[tuple[int, int, bytes]] = []
    chunks = 0

    def handle(op: int, body: bytes) -> None:
        if op == OP_SCHEMA:
            (sid,) = struct.unpack_from("<H", body, 0)
            schemas[sid] = _string(body, 2)[0]
        elif op == OP_CHANNEL:
            cid, sid = struct.unpack_from("<HH", body, 0)
            channels[cid] = (_string(body, 4)[0], schemas.get(sid, ""))
        elif op == OP_MESSAGE:
            cid, _seq, log_time, _pub = struct.unpack_from("<HIQQ", body, 0)
            messages.append((cid, log_time, body[22:]))

    records, end = _records(data, len(MAGIC))
    damaged = 0  # bytes of chunks whose CRC or compression fails: left out, counted
    for op, body in records:
        if op == OP_CHUNK:
            _t0, _t1, size, crc = struct.unpack_from("<QQQI", body, 0)
            compression, at = _string(body, 28)
            (n,) = struct.unpack_from("<Q", body, at)
            try:
                inner = decompress(body[at + 8:at + 8 + n], compression, size, crc)
            except Exception:  # noqa: BLE001 - rosbags' ReaderError, zstd/lz4 errors
                damaged += len(body)
                continue
            for iop, ibody in _records(inner, 0)[0]:
                handle(iop, ibody)
            chunks += 1
        else:
            handle(op, body)
    return channels, messages, chunks, len(data) - end + damaged


def scan_sqlite3(path: Path) -> tuple[dict[int, tuple[str, str]], list[tuple[int, int, bytes]]]:
    """Topics {id: (name, type)} and the committed messages [(topic id, time, data)]."""
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        try:
            topics = {i: (n, t) for i, n, t in con.execute("SELECT id, name, type FROM topics")}
            msgs = list(con.execute("SELECT topic_id, timestamp, data FROM messages "
                                    "ORDER BY timestamp, id"))
        finally:
            con.close()
    except sqlite3.DatabaseError as exc:
        raise RecoverError(f"{path}: not a rosbag2 sqlite3 database ({exc})") from None
    return topics, [(i, t, bytes(d)) for i, t, d in msgs]


def recover(bag: str | Path, typestore: Any = None) -> Recovered:
    """Rebuild ``bag`` (a folder holding one .mcap or .db3 and no metadata.yaml) in place."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    from snake_bags.recorder import make_typestore
    folder = Path(bag)
    if not folder.is_dir():
        raise RecoverError(f"{bag}: not a folder")
    if (folder / "metadata.yaml").exists():
        raise RecoverError(f"{bag}: has a metadata.yaml already (nothing to recover)")
    files = sorted(folder.glob("*.mcap")) + sorted(folder.glob("*.db3"))
    if len(files) != 1:
        raise RecoverError(f"{bag}: expected one .mcap or .db3 file, found {len(files)}")
    src = files[0]
    if src.suffix == ".mcap":
        channels, messages, chunks, dropped = scan_mcap(src)
        plugin = StoragePlugin.MCAP
    else:
        (channels, messages), chunks, dropped = scan_sqlite3(src), 0, 0
        plugin = StoragePlugin.SQLITE3
    store = typestore if typestore is not None else make_typestore()
    known = {cid: tm for cid, tm in channels.items() if tm[1] in store.fielddefs}
    if not any(cid in known for cid, _t, _d in messages):  # nothing to rebuild: say so
        raise RecoverError(f"{src}: no message could be recovered ({src.stat().st_size} bytes, "
                           f"{chunks} complete chunks); the file is left as it is")
    counts: dict[str, int] = {}
    with tempfile.TemporaryDirectory(dir=folder.parent, prefix=".recover-") as tmp:
        out = Path(tmp) / folder.name
        writer = Writer(out, version=9, storage_plugin=plugin)
        writer.open()
        conns = {cid: writer.add_connection(topic, msgtype, typestore=store)
                 for cid, (topic, msgtype) in known.items()}
        for cid, t, data in sorted(messages, key=lambda m: m[1]):
            if cid in conns:
                writer.write(conns[cid], t, data)
                counts[known[cid][0]] = counts.get(known[cid][0], 0) + 1
        writer.close()
        src.rename(src.with_name(src.name + ".damaged"))
        for f in out.iterdir():
            shutil.move(str(f), folder / f.name)
    return Recovered(folder, counts, chunks, dropped)
