"""The ROS_DOMAIN_ID of one run: given, or a free one in 40-99, reserved while the run lasts.

Domain id: ``domain_id`` when given; otherwise one in 40-99 (DOMAIN_RANGE) that is free:
reserved through domain_coordinator when importable (asked for ids in that range only: its
default hands out 1, 2, ... which tools and other test graphs use; an id it returns outside the
range is not kept), and whose RTPS discovery port is not bound on this machine.
"""

from __future__ import annotations

import contextlib
import random
import socket

DOMAIN_RANGE = range(40, 100)  # ROS_DOMAIN_IDs the launcher picks from


def _dds_port_free(d: int) -> bool:
    """True when the unicast discovery port of participant 0 of domain d is not bound."""
    port = 7400 + 250 * d + 10  # RTPS: PB + DG * d + d1
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.bind(('', port))
        except OSError:
            return False
    return True


def _candidate_ids() -> list[int]:
    ids = list(DOMAIN_RANGE)
    random.shuffle(ids)
    return ids


def _free_domain_id() -> int:
    """A ROS_DOMAIN_ID in 40-99 whose discovery port is free on this machine."""
    for d in _candidate_ids():
        if _dds_port_free(d):
            return d
    return random.choice(DOMAIN_RANGE)


class _RangeSelector:
    """domain_coordinator selector: ids of DOMAIN_RANGE in random order, DDS-free ones first."""

    def __init__(self) -> None:
        ids = _candidate_ids()
        free = [d for d in ids if _dds_port_free(d)]
        self._ids = free + [d for d in ids if d not in free]
        self._i = 0

    def __call__(self) -> int:
        d = self._ids[self._i % len(self._ids)]
        self._i += 1
        return d


@contextlib.contextmanager
def domain(domain_id: int | None):
    """The domain id of one run (see the module docstring), reserved while the run lasts."""
    if domain_id is not None:
        yield int(domain_id)
        return
    try:
        from domain_coordinator import domain_id as coordinated
    except ImportError:
        yield _free_domain_id()
        return
    # domain_coordinator's context manager swallows an OSError raised inside it and then
    # fails; keep the run's own errors out of it and raise them after it closed.
    error = None
    with coordinated(_RangeSelector()) as d:
        d = int(d)
        try:
            yield d if d in DOMAIN_RANGE else _free_domain_id()
        except BaseException as exc:  # noqa: BLE001 - re-raised below, unchanged
            error = exc
    if error is not None:
        raise error
