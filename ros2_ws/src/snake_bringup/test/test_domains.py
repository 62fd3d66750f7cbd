"""The ROS_DOMAIN_ID of one run (domains.py): given, or a free one in 40-99."""

import socket

import pytest
from snake_bringup import domains


def test_a_given_id_is_used_as_it_is():
    with domains.domain(7) as d:
        assert d == 7


def test_a_picked_id_is_in_range():
    with domains.domain(None) as d:
        assert d in domains.DOMAIN_RANGE


def test_a_bound_discovery_port_counts_as_taken():
    d = 201  # outside the range the test graphs use
    port = 7400 + 250 * d + 10  # RTPS unicast discovery port of participant 0 of domain d
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.bind(("", port))
        except OSError:
            pytest.skip(f"port {port} already in use here")
        assert not domains._dds_port_free(d)
    assert domains._dds_port_free(d)


def test_the_picker_avoids_taken_domains(monkeypatch):
    taken = set(domains.DOMAIN_RANGE) - {63}
    monkeypatch.setattr(domains, "_dds_port_free", lambda d: d not in taken)
    assert domains._free_domain_id() == 63
    sel = domains._RangeSelector()
    assert sel() == 63  # DDS-free ids first


def test_an_error_inside_the_run_comes_out_unchanged():
    with pytest.raises(KeyError, match="inside"):
        with domains.domain(None):
            raise KeyError("inside")
