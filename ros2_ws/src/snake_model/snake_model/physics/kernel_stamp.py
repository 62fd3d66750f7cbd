"""Which source each compiled kernel was built from, so a stale kernel cannot go unnoticed.

A compiled kernel (``dynamics.cpython-311-x86_64-linux-gnu.so``) shadows its ``.py`` on import.
After the ``.py`` is edited, the old ``.so`` would still run until the next build. The build
(setup.py's build_ext) writes a record beside each ``.so``, ``<so name>.build.json``: the
SHA-256 of the source it compiled (.py and .pxd) and of the ``.so`` it made.
``problems(folder)`` compares the records with the files now there; the pytest session
(conftest.py) refuses to start on any.

Standard library only: the build and the test session both use it before any kernel imports.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

SUFFIX = ".build.json"
REBUILD = "rebuild: bash scripts/setup.sh"


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def source_sha256(source: Path) -> str:
    """The kernel's source: its .py and, where it has one, its C declarations (.pxd)."""
    source = Path(source)
    h = hashlib.sha256(source.read_bytes())
    pxd = source.with_suffix(".pxd")
    if pxd.exists():
        h.update(b"\0pxd\0" + pxd.read_bytes())
    return h.hexdigest()


def source_of(so: Path) -> Path:
    """dynamics.cpython-311-x86_64-linux-gnu.so -> dynamics.py beside it."""
    so = Path(so)
    return so.with_name(so.name.split(".")[0] + ".py")


def record_path(so: Path) -> Path:
    so = Path(so)
    return so.with_name(so.name + SUFFIX)


def write(so: Path, source: Path) -> Path:
    """The build's record: the source compiled into ``so`` and ``so`` itself."""
    rec = {"source": Path(source).name, "source_sha256": source_sha256(source),
           "so_sha256": sha256(so)}
    path = record_path(so)
    path.write_text(json.dumps(rec, indent=1) + "\n")
    return path


def problems(folder: Path, sources: Path | None = None) -> list[str]:
    """One line for each compiled kernel in ``folder`` that does not match its source, the .py
    beside it or, given ``sources``, the one in that folder (an install against its sources)."""
    out = []
    for so in sorted(Path(folder).glob("*.so")):
        src, rec_path = source_of(so), record_path(so)
        if sources is not None:
            src = Path(sources) / src.name
        if not src.exists():
            out.append(f"{so}: compiled kernel without its source {src.name}")
            continue
        if not rec_path.exists():
            out.append(f"{so}: no build record {rec_path.name} (built before records existed,"
                       f" or copied without it); {REBUILD}")
            continue
        try:
            rec = json.loads(rec_path.read_text())
            want_src, want_so = rec["source_sha256"], rec["so_sha256"]
        except (ValueError, KeyError) as exc:
            out.append(f"{so}: unreadable build record {rec_path.name} ({exc}); {REBUILD}")
            continue
        if sha256(so) != want_so:
            out.append(f"{so}: not the .so its build record describes; {REBUILD}")
        elif source_sha256(src) != want_src:
            older = " (and older than it)" if so.stat().st_mtime < src.stat().st_mtime else ""
            where = "the one beside it" if sources is None else str(src)
            out.append(f"{so}: built from a different {src.name} (.py/.pxd) than {where}{older};"
                       f" the tests would run the old kernel; {REBUILD}")
    return out
