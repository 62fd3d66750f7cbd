"""A run's namespace: checked, given to every node, the sim-time nodes' /clock remapped into it;
the topic names resolve under it and the bag reader finds it again (no ROS graph)."""

from __future__ import annotations

import pytest
from snake_bags.bag_analysis import BagError, bag_namespace
from snake_bringup.graph_params import check_namespace, node_remaps
from snake_bringup.launcher import ros_args
from snake_ros_common import topics
from snake_ros_common.parameters import ParameterError


@pytest.mark.parametrize('given, ns', [('', ''), ('/', ''), ('snake1', '/snake1'),
                                       ('/a/b_2/', '/a/b_2')])
def test_namespaces_are_fully_qualified(given: str, ns: str) -> None:
    assert check_namespace(given) == ns


@pytest.mark.parametrize('bad', ['1snake', '/a//b', 'a-b', '/a b', '~'])
def test_bad_namespaces_are_refused_naming_the_parameter(bad: str) -> None:
    with pytest.raises(ParameterError, match="parameter 'namespace'"):
        check_namespace(bad)


def test_ros_args_and_remaps() -> None:
    assert node_remaps('', {'use_sim_time': True}) == []
    assert node_remaps('/s1', {'use_sim_time': False}) == []
    remaps = node_remaps('/s1', {'use_sim_time': True})
    assert remaps == [('/clock', '/s1/clock')]
    assert ros_args({'links': 16}, '/s1', remaps) == [
        '--ros-args', '-p', 'links:=16', '-r', '__ns:=/s1', '-r', '/clock:=/s1/clock']
    assert ros_args({'links': 16}) == ['--ros-args', '-p', 'links:=16']


def test_every_name_of_the_table_is_relative_and_resolves_under_a_namespace() -> None:
    for name in (*topics.TOPICS, topics.RESET):
        assert not name.startswith('/'), name
        assert topics.resolve(name, '/s1') == f'/s1/{name}'
        assert topics.namespace_of(topics.resolve(name, '/s1'), name) == '/s1'
        assert topics.namespace_of(topics.resolve(name), name) == ''
    assert topics.namespace_of('/s1/joint_states', topics.JOINT_STATES) is None


def test_the_bag_reader_finds_the_namespace() -> None:
    assert bag_namespace(['/clock', '/sim/joint_states', '/joint_states']) == ''
    assert bag_namespace(['/s1/clock', '/s1/sim/joint_states', '/s1/tf']) == '/s1'
    assert bag_namespace(['/tf']) == ''
    with pytest.raises(BagError, match='several snakes'):
        bag_namespace(['/s1/sim/joint_states', '/s2/sim/joint_states'])


def test_every_word_reaches_the_node_as_the_word() -> None:
    """rcl reads ``-p name:=value`` as YAML 1.1: 'off', 'yes', '1e3' or '' would arrive as a
    bool, a number or nothing. Every choice of the table's word fields, and such words, parsed
    by rcl itself (a node of a private context, no graph), arrive as the strings sent."""
    import rclpy
    from rclpy.context import Context
    from snake_model.fields import FIELDS
    words = {c for f in FIELDS.values() if f.type is str for c in (f.choices or ())}
    words |= {'off', 'on', 'yes', 'no', 'true', 'null', '1e3', '0', '', "it's", 'a: b', '[x]'}
    params = {f'w{i}': w for i, w in enumerate(sorted(words))}
    ctx = Context()
    rclpy.init(args=['x', *ros_args(params)], context=ctx)
    try:
        node = rclpy.create_node('words', context=ctx,
                                 automatically_declare_parameters_from_overrides=True)
        got = {name: node.get_parameter(name).value for name in params}
        node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
    assert got == params
