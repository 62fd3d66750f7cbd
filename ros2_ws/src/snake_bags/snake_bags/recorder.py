"""Bag writer for the runs (pure Python, no rclpy): a thin wrapper around rosbags' Writer.

* Typestore: rosbags' ROS 2 Jazzy store plus every interface package found as ``.msg`` files
  under ``share/<pkg>/msg/`` of the AMENT_PREFIX_PATH entries (snake_msgs by default), so the
  bag carries the definitions and AnyReader reads it anywhere.
* MCAP storage by default, sqlite3 on request; one connection per topic, added on first write.
* ``write(topic, msgtype, data, timestamp_ns)``: ``data`` is the CDR serialization (what an
  rclpy subscription with ``raw=True`` hands over: written as is, no deserialization) or a
  rosbags message object (serialized with the typestore).
* ``close()`` is idempotent and leaves a complete bag (metadata.yaml written); the energy
  monitor calls it on SIGINT/SIGTERM.
* Run settings (``set_settings``): one JSON object, written as a std_msgs/String message on
  ``SETTINGS_TOPIC`` (under the recorder's ``namespace``) each time it is set (so a bag cut
  short by SIGKILL keeps the latest), and into metadata.yaml's custom_data (``SETTINGS_KEY``)
  at close. bag_analysis reads them.
* sqlite3 storage commits at least every ``COMMIT_INTERVAL_S``, so a killed recorder leaves
  the rows written until then (``recover`` rebuilds the metadata).

    with BagRecorder('/tmp/run1/bag') as bag:
        bag.write('/clock', 'rosgraph_msgs/msg/Clock', raw_bytes, t_ns)
"""

from __future__ import annotations

import json
import os
import threading
import time
from binascii import crc32
from pathlib import Path
from typing import Any

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.storage_mcap import McapWriter
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from snake_ros_common.topics import RUN_SETTINGS, TOPICS, resolve

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
CHUNK_CRC_AT = 1 + 8 + 24  # a chunk record: opcode, length, start, end, size, then its CRC


class CrcMcapWriter(McapWriter):
    """rosbags' MCAP writer with each chunk's CRC-32 of its uncompressed records (rosbags
    writes 0, 'not computed', so damage inside a chunk would go unseen); readers check it."""

    def close_chunk(self) -> None:
        crc = crc32(self.chunk.bio.getvalue())
        start = self.bio.tell()
        super().close_chunk()
        end = self.bio.tell()
        self.bio.seek(start + CHUNK_CRC_AT)
        self.bio.write(crc.to_bytes(4, 'little'))
        self.bio.seek(end)


class CrcWriter(Writer):
    """rosbags' Writer, MCAP chunks with their CRCs."""

    STORAGE_PLUGINS = {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: CrcMcapWriter}
SETTINGS_TOPIC, SETTINGS_TYPE = resolve(RUN_SETTINGS), TOPICS[RUN_SETTINGS].type
SETTINGS_KEY = 'snake_run_settings'
COMMIT_INTERVAL_S = 0.5


def find_msg_files(package: str, prefixes: list[str] | None = None) -> list[Path]:
    """share/<package>/msg/*.msg of the first AMENT_PREFIX_PATH entry that has them."""
    if prefixes is None:
        prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    for prefix in prefixes:
        folder = Path(prefix) / 'share' / package / 'msg'
        files = sorted(folder.glob('*.msg'))
        if files:
            return files
    return []


def make_typestore(packages: tuple[str, ...] = ('snake_msgs',), prefixes: list[str] | None = None):
    """Jazzy typestore with the .msg types of ``packages`` registered.

    Raises FileNotFoundError when a package's .msg files are not found.
    """
    store = get_typestore(Stores.ROS2_JAZZY)
    types: dict = {}
    for pkg in packages:
        files = find_msg_files(pkg, prefixes)
        if not files:
            raise FileNotFoundError(
                f'no share/{pkg}/msg/*.msg under AMENT_PREFIX_PATH (source scripts/env.sh)')
        for f in files:
            types.update(get_types_from_msg(f.read_text(), f'{pkg}/msg/{f.stem}'))
    store.register(types)
    return store


class BagRecorder:
    """A rosbag2 (version 9) being written; thread- and signal-safe close."""

    def __init__(self, path: str | Path, storage: str = 'mcap', typestore=None,
                 packages: tuple[str, ...] = ('snake_msgs',), namespace: str = '') -> None:
        if storage not in STORAGES:
            raise ValueError(f"storage must be one of {', '.join(STORAGES)}; got {storage!r}")
        self.path = Path(path)
        if self.path.exists():
            raise FileExistsError(f'bag path {self.path} exists (give a new directory)')
        self.typestore = typestore if typestore is not None else make_typestore(packages)
        self.storage = storage
        self.settings_topic = resolve(RUN_SETTINGS, namespace)  # beside the snake's topics
        self._writer = CrcWriter(self.path, version=9, storage_plugin=STORAGES[storage])
        self._writer.open()
        self._connections: dict[str, object] = {}
        self.counts: dict[str, int] = {}
        self._lock = threading.Lock()
        self.closed = False
        self.settings: dict[str, Any] = {}
        self._committed = time.monotonic()

    def add_topic(self, topic: str, msgtype: str):
        """The connection of a topic (created on first use)."""
        conn = self._connections.get(topic)
        if conn is None:
            if msgtype not in self.typestore.fielddefs:
                raise KeyError(f'unknown message type {msgtype!r} for {topic}')
            conn = self._writer.add_connection(topic, msgtype, typestore=self.typestore)
            self._connections[topic] = conn
            self.counts.setdefault(topic, 0)
        return conn

    def write(self, topic: str, msgtype: str, data, timestamp_ns: int) -> bool:
        """Write one message; False (nothing written) once the bag is closed."""
        with self._lock:
            if self.closed:
                return False
            conn = self.add_topic(topic, msgtype)
            if not isinstance(data, bytes | bytearray | memoryview):
                data = self.typestore.serialize_cdr(data, msgtype)
            self._writer.write(conn, int(timestamp_ns), bytes(data))
            self.counts[topic] += 1
            if self.storage == 'sqlite3' and time.monotonic() - self._committed >= \
                    COMMIT_INTERVAL_S:
                self._writer.storage.conn.commit()  # rosbags commits only at close otherwise
                self._committed = time.monotonic()
            return True

    def set_settings(self, timestamp_ns: int, **settings: Any) -> None:
        """Merge ``settings`` into the run settings and record them (see module docstring)."""
        self.settings.update(settings)
        msg = self.typestore.types[SETTINGS_TYPE](data=json.dumps(self.settings))
        self.write(self.settings_topic, SETTINGS_TYPE, msg, timestamp_ns)

    def close(self) -> None:
        with self._lock:
            if not self.closed:
                self.closed = True
                if self.settings:
                    self._writer.set_custom_data(SETTINGS_KEY, json.dumps(self.settings))
                self._writer.close()

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
