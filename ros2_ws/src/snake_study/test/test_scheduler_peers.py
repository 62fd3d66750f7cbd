"""A scheduler address that answers as no Dask scheduler does, and a scheduler lost in the
middle of a sweep: one error line each, bounded in time and memory, the rows written so far
kept and unique."""

from __future__ import annotations

import csv
import os
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import snake_study.sweep as sw

HERE = Path(__file__).resolve().parent
PKG = HERE.parent


def _peer(mode: str) -> tuple[socket.socket, int]:
    """A TCP server on localhost that answers every connection as ``mode`` says."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)

    def serve(c: socket.socket) -> None:
        try:
            if mode == "garbage":
                c.sendall(b"\xff" * 64 + b"HTTP/1.1 200 OK\r\n\r\n")
            elif mode == "huge":  # one frame of 2^61 bytes announced: a 2 EiB allocation
                c.sendall(struct.pack("<Q", 1) + struct.pack("<Q", 2**61) + b"x" * 64)
            elif mode == "close":
                c.close()
                return
            time.sleep(30)  # "silent" and the others: never a Dask answer
        except OSError:
            pass

    def accept() -> None:
        while True:
            try:
                c, _ = srv.accept()
            except OSError:
                return
            threading.Thread(target=serve, args=(c,), daemon=True).start()

    threading.Thread(target=accept, daemon=True).start()
    return srv, srv.getsockname()[1]


CONNECT = """
import sys
import snake_study.sweep as sw
sw.SCHEDULER_TIMEOUT_S = 2
try:
    sw.dask_executor(sys.argv[1])
except RuntimeError as exc:
    print(exc)
    sys.exit(1)
"""


@pytest.mark.parametrize("mode", ["garbage", "huge", "close", "silent"])
def test_a_peer_that_is_no_dask_scheduler_is_one_line(mode: str) -> None:
    """In a process of its own, as the CLI runs it: a connection left hanging in this one
    would hold Dask's shared event loop for every later test."""
    pytest.importorskip("distributed")
    srv, port = _peer(mode)
    try:
        t0 = time.monotonic()
        out = subprocess.run([sys.executable, "-c", CONNECT, f"tcp://127.0.0.1:{port}"],
                             capture_output=True, text=True, timeout=60)
        waited = time.monotonic() - t0
    finally:
        srv.close()
    assert out.returncode == 1, out.stderr[-2000:]
    msg = out.stdout.strip()
    assert msg.startswith(f"cannot connect to the Dask scheduler at tcp://127.0.0.1:{port}")
    assert "\n" not in msg and "Traceback" not in out.stderr, out.stderr[-2000:]
    assert waited < 2 + 5 + 10, waited  # bounded: the hard deadline, not a hang


SCHEDULER = """
import sys, time
from distributed import LocalCluster
with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                  dashboard_address=None) as cluster:
    print(cluster.scheduler_address, flush=True)
    while True:
        time.sleep(1)
"""


def test_a_scheduler_killed_mid_sweep_keeps_the_rows(tmp_path: Path, monkeypatch) -> None:
    """The scheduler and its worker killed once some rows are in: run_sweep fails with one
    RuntimeError line (no CancelledError traceback), and the table keeps each row once."""
    pytest.importorskip("distributed")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(HERE), str(PKG), *sys.path]))
    proc = subprocess.Popen([sys.executable, "-c", SCHEDULER], stdout=subprocess.PIPE,
                            text=True, start_new_session=True)
    table = tmp_path / "t.csv"
    try:
        address = proc.stdout.readline().strip()
        assert address.startswith("tcp://"), address
        from _fake_sim import sleepy_run  # importable in the scheduler's worker (PYTHONPATH)
        cases = sw.plan(["sidewinding"], ["a"], sw.sample_cases(40, 3))

        def kill_when_rows() -> None:
            while proc.poll() is None:
                if table.exists() and len(table.read_text().splitlines()) >= 3:
                    os.killpg(proc.pid, signal.SIGKILL)
                    return
                time.sleep(0.05)

        killer = threading.Thread(target=kill_when_rows, daemon=True)
        killer.start()
        with pytest.raises(RuntimeError) as info:
            sw.run_sweep(cases, table, scheduler=address, run=sleepy_run,
                         progress=False, chunk_size=1)
        killer.join(10)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(10)
    assert "\n" not in str(info.value) and "Dask scheduler" in str(info.value), info.value
    with open(table, newline="", encoding="utf-8") as f:
        ids = [r["case_id"] for r in csv.DictReader(f)]
    assert 2 <= len(ids) < len(cases) and len(set(ids)) == len(ids)
