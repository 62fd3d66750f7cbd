"""The DDS guard's profiles: every topic of the run, readers in the run's partition alone,
writers in it and in the default partition; the user's own profiles kept. (The graph test that
a foreign writer is never delivered: tests/test_graph_trust.py.)"""

from __future__ import annotations

import os
import stat
import xml.etree.ElementTree as ET

import pytest
from snake_ros_common.dds_guard import (
    FASTDDS_NS,
    PROFILE_ENV,
    GuardError,
    guard_env,
    guard_state,
    guard_xml,
    new_partition,
    run_guard,
)
from snake_ros_common.topics import TOPICS

Q = f'{{{FASTDDS_NS}}}'


def _partitions(text: str) -> dict[tuple[str, str], str]:
    """{(tag, profile_name): value of property 'partitions'} of a profiles XML (any namespace
    spelling: the tags are compared without it)."""
    out = {}
    for el in ET.fromstring(text).iter():
        tag = el.tag.removeprefix(Q)
        if tag in ('data_writer', 'data_reader'):
            for prop in el.iter():
                if prop.tag.removeprefix(Q) != 'property':
                    continue
                kids = {c.tag.removeprefix(Q): c.text for c in prop}
                if kids.get('name') == 'partitions':
                    out[(tag, el.get('profile_name'))] = kids.get('value')
    return out


def test_every_topic_reader_in_the_run_partition_writer_also_in_the_default() -> None:
    parts = _partitions(guard_xml('snake-run-x', '/snake1'))
    names = {f'/snake1/{t}' for t in TOPICS}
    assert {n for _, n in parts} == names
    for name in names:
        assert parts[('data_reader', name)] == 'snake-run-x'  # no '' : foreign writers out
        assert parts[('data_writer', name)].split(';') == ['', 'snake-run-x']  # RViz still reads


def test_the_root_namespace_and_a_fresh_name_each_run() -> None:
    parts = _partitions(guard_xml('p', ''))
    assert ('data_reader', '/gait/yaw_targets') in parts and ('data_reader', '/clock') in parts
    a, b = new_partition(), new_partition()
    assert a != b and len(a) >= 32 and ';' not in a


def test_a_user_profile_is_kept_and_its_topic_profile_gets_the_partition() -> None:
    base = (f'<dds xmlns="{FASTDDS_NS}"><profiles>'
            '<participant profile_name="mine" is_default_profile="true"><rtps>'
            '<name>user</name></rtps></participant>'
            '<data_writer profile_name="/sim/status"><propertiesPolicy><properties>'
            '<property><name>fastdds.push_mode</name><value>false</value></property>'
            '<property><name>partitions</name><value>theirs</value></property>'
            '</properties></propertiesPolicy></data_writer></profiles></dds>')
    text = guard_xml('snake-run-y', '', base)
    root = ET.fromstring(text)
    assert root.find(f'{Q}profiles/{Q}participant').get('profile_name') == 'mine'
    writers = [w for w in root.iter(f'{Q}data_writer') if w.get('profile_name') == '/sim/status']
    assert len(writers) == 1  # the user's profile, not a second one of the same name
    props = {p.findtext(f'{Q}name'): p.findtext(f'{Q}value')
             for p in writers[0].iter(f'{Q}property')}
    assert props == {'fastdds.push_mode': 'false', 'partitions': ';snake-run-y'}


def test_bad_input_is_one_error() -> None:
    with pytest.raises(GuardError, match='not XML'):
        guard_xml('p', '', '<dds><profiles>')
    for bad in ('', 'a;b'):
        with pytest.raises(GuardError, match='partition'):
            guard_xml(bad)


def test_other_rmws_read_no_profiles() -> None:
    assert guard_state({}) == 'partition'
    assert guard_state({'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp'}) == 'partition'
    assert guard_state({'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'}).startswith('none: ')


def test_the_file_is_private_and_both_variables_name_it(tmp_path) -> None:
    user = tmp_path / 'user.xml'
    user.write_text(f'<dds xmlns="{FASTDDS_NS}"><profiles/></dds>')
    env = guard_env(tmp_path, '', {'FASTRTPS_DEFAULT_PROFILES_FILE': str(user)}, 'snake-run-z')
    assert set(env) == set(PROFILE_ENV) and len(set(env.values())) == 1
    path = env[PROFILE_ENV[0]]
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o600
    assert _partitions(open(path).read())[('data_reader', '/sim/joint_states')] == 'snake-run-z'
    with pytest.raises(GuardError, match='cannot be read'):
        guard_env(tmp_path, '', {'FASTDDS_DEFAULT_PROFILES_FILE': str(tmp_path / 'none.xml')})


def test_the_guard_that_holds(tmp_path) -> None:
    """Asked for and read: the partition and its file; not asked for, or another RMW: none."""
    state, env = run_guard('partition', '', {}, tmp_path)
    assert state == 'partition' and env[PROFILE_ENV[0]] == str(tmp_path / 'dds_guard.xml')
    assert run_guard('none', '', {}, tmp_path) == ('none', {})
    state, env = run_guard('partition', '', {'RMW_IMPLEMENTATION': 'rmw_zenoh_cpp'}, tmp_path)
    assert state.startswith('none: ') and env == {}
