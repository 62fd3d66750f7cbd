"""The sweep table: an append-only CSV, fsync'd row by row, one writer at a time (an exclusive
lock), and the one loader of sweep tables (``read_table``) with errors that name the path.

One row per line: a torn row can only be the last line. A line break inside a value (a
multi-line error message) is written as LINE_BREAK."""

from __future__ import annotations

import contextlib
import csv
import fcntl
import io
import os
import sys
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

INPUT_COLUMNS: tuple[str, ...] = (
    "case_id", "gait", "env", "c_xo", "c_yo", "omega", "alpha", "T", "links", "periods",
    "end_links", "energy_reading", "friction",
)
# the friction law of a row without one (a table from before the column): the paper's
DEFAULT_FRICTION = "viscous"
OUTPUT_COLUMNS: tuple[str, ...] = (
    "status", "speed", "efficiency", "E_total", "E_yaw", "E_pitch", "E_pitch_ratio",
    "E_yaw_work", "E_yaw_heat", "E_pitch_heat", "distance", "cm_start_x", "cm_start_y",
    "cm_end_x", "cm_end_y", "t_end", "steps", "infeasible_steps", "error",
)

LINE_BREAK = " | "  # what a line break inside a value is written as


class TableError(ValueError):
    """A path that cannot hold a sweep table (a folder, foreign or corrupt content)."""


class TableLockedError(RuntimeError):
    """Another process is writing the table."""


_BASE_HEADER = ",".join((*INPUT_COLUMNS, *OUTPUT_COLUMNS))  # a torn header is a prefix of it
_HELD_LOCKS: set[int] = set()  # lock fds a forked worker must not keep open


def _close_held_locks() -> None:
    for fd in list(_HELD_LOCKS):
        with contextlib.suppress(OSError):
            os.close(fd)
    _HELD_LOCKS.clear()


os.register_at_fork(after_in_child=_close_held_locks)


@contextlib.contextmanager
def table_lock(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Hold an exclusive lock on ``<table>.lock`` (flock, released when the process dies; its
    forked workers do not inherit it); TableLockedError when another sweep holds it, OSError
    when the folder cannot be written."""
    lock = Path(path).with_name(Path(path).name + ".lock")
    lock.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
    _HELD_LOCKS.add(fd)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            owner = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            raise TableLockedError(f"{path}: another sweep (pid {owner}) is writing this table; "
                              "wait for it to finish or give another --out") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield lock
    finally:
        _HELD_LOCKS.discard(fd)
        os.close(fd)


class CsvTable:
    """Append-only CSV with a growing header; every row is flushed and fsync'd."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        if self.path.is_dir():
            raise TableError(f"{self.path} is a folder; give the path of a .csv file")
        self.columns: list[str] = []
        self.done: set[str] = set()
        self._f: io.TextIOWrapper | None = None
        self._recover()

    def _recover(self) -> None:
        """Read existing rows; cut a torn last line; drop a torn header."""
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        cut = data.rfind(b"\n") + 1
        try:
            lines = data[:cut].decode("utf-8").split("\n")[:-1]
            torn = data[cut:].decode("utf-8")
        except UnicodeDecodeError as exc:
            raise TableError(f"{self.path}: not a sweep table (not UTF-8 text at byte "
                             f"{exc.start})") from None
        if not lines and torn and not _BASE_HEADER.startswith(torn[:len(_BASE_HEADER)]):
            raise TableError(f"{self.path}: not a sweep table (no header line)")
        if lines:
            self.columns = next(csv.reader([lines[0]]), [])
            if "case_id" not in self.columns:
                raise TableError(f"{self.path}: not a sweep table (no case_id column)")
        good = cut
        for i, row in enumerate(csv.reader(lines[1:]), start=1):
            if len(row) != len(self.columns):
                if i != len(lines) - 1:
                    raise TableError(f"{self.path}: malformed row at line {i + 1} "
                                     f"({len(row)} fields, the header has {len(self.columns)})")
                good = cut - len(lines[-1].encode()) - 1  # only the last row may be torn
                break
            self.done.add(row[self.columns.index("case_id")])
        if good != len(data):
            with open(self.path, "r+b") as f:
                f.truncate(good)
                f.flush()
                os.fsync(f.fileno())

    def _open(self) -> io.TextIOWrapper:
        if self._f is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._f = open(self.path, "a", newline="", encoding="utf-8")
        return self._f

    def _line(self, values: Sequence[str]) -> str:
        buf = io.StringIO()
        one_line = [str(v).replace("\r\n", LINE_BREAK).replace("\n", LINE_BREAK)
                    .replace("\r", LINE_BREAK) for v in values]
        csv.writer(buf, lineterminator="\n").writerow(one_line)
        return buf.getvalue()

    def _sync(self, text: str) -> None:
        f = self._open()
        f.write(text)
        f.flush()
        os.fsync(f.fileno())

    def _grow(self, new: list[str]) -> None:
        """Rewrite the table atomically with extra columns (rare: first rows, new keys)."""
        self.close()
        old = self.columns
        self.columns = old + new
        tmp = self.path.with_name(self.path.name + ".tmp")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with open(tmp, "w", newline="", encoding="utf-8") as out:
            out.write(self._line(self.columns))
            if old and self.path.exists():
                with open(self.path, newline="", encoding="utf-8") as src:
                    rd = csv.reader(src)
                    next(rd, None)
                    for row in rd:
                        out.write(self._line(row + [""] * len(new)))
            out.flush()
            os.fsync(out.fileno())
        os.replace(tmp, self.path)

    def append(self, row: Mapping[str, str]) -> None:
        """Append one row, extending the header first if it has new keys."""
        if not self.columns:
            base = [*INPUT_COLUMNS, *OUTPUT_COLUMNS]
            self._grow(base + sorted(k for k in row if k not in base))
        else:
            new = sorted(k for k in row if k not in self.columns)
            if new:
                self._grow(new)
        self._sync(self._line([row.get(c, "") for c in self.columns]))
        self.done.add(row["case_id"])

    def close(self) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None


def read_table(path: str | os.PathLike[str],
               required: Sequence[str] = ("case_id",)) -> list[dict[str, str]]:
    """The rows of a sweep table as string dicts: the one CSV loader of the study.

    A torn last line (a sweep killed mid-write) is left out, with a warning on stderr. Raises
    TableError naming the path for anything that is not a sweep table: a folder, non-UTF-8
    bytes, no header, missing ``required`` columns, a malformed row before the last, no rows.
    """
    p = Path(path)
    if p.is_dir():
        raise TableError(f"{path} is a folder, not a sweep table")
    try:
        text = p.read_bytes().decode("utf-8")
    except OSError as exc:
        raise TableError(f"{path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise TableError(f"{path}: not a sweep table (not UTF-8 text at byte {exc.start})") \
            from None
    lines = text.split("\n")
    torn = lines.pop() if lines else ""  # text after the last newline: a torn row, or ""
    try:
        records = list(csv.reader(lines))
    except csv.Error as exc:
        raise TableError(f"{path}: not a sweep table ({exc})") from None
    if not records:
        raise TableError(f"{path}: empty (no header, no rows)")
    header, rows = records[0], records[1:]
    missing = [c for c in required if c not in header]
    if missing:
        raise TableError(f"{path}: not a sweep table (no {', '.join(missing)} column)")
    out = []
    for i, row in enumerate(rows, start=2):
        if len(row) != len(header):
            raise TableError(f"{path}: malformed row at line {i} ({len(row)} fields, the "
                             f"header has {len(header)})")
        record = dict(zip(header, row, strict=True))
        if not record.get("friction"):
            record["friction"] = DEFAULT_FRICTION  # tables from before the column: viscous
        out.append(record)
    if torn:
        print(f"warning: {path}: left out a torn last row (no newline at the end)",
              file=sys.stderr)
    if not out:
        raise TableError(f"{path}: no rows")
    return out
