"""The ROS-standard topics of a recorded run (robot_description, joint_states, tf, tf_static),
read back by foreign readers, and the shipped views (rviz/snake.rviz, foxglove/snake_layout.json)
checked against the same bag: every topic and frame they name is in it, with the type the
display expects."""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from _graph_tools import needs_graph, stamp_ns

pytestmark = [needs_graph, pytest.mark.ros, pytest.mark.integration]

BRINGUP = Path(__file__).resolve().parents[1] / 'ros2_ws' / 'src' / 'snake_bringup'
RVIZ, FOXGLOVE = BRINGUP / 'rviz' / 'snake.rviz', BRINGUP / 'foxglove' / 'snake_layout.json'
RVIZ_TYPES = {  # display class -> the message type it subscribes to
    'rviz_default_plugins/RobotModel': 'std_msgs/msg/String',
    'rviz_default_plugins/MarkerArray': 'visualization_msgs/msg/MarkerArray',
    'rviz_default_plugins/Odometry': 'nav_msgs/msg/Odometry'}


def _types(bag: str) -> dict[str, str]:
    from rosbags.highlevel import AnyReader
    with AnyReader([Path(bag)]) as reader:
        return {c.topic: c.msgtype for c in reader.connections}


def _frames(msgs: dict) -> set[str]:
    """Every frame the bag's /tf and /tf_static name."""
    out = set()
    for topic in ('/tf', '/tf_static'):
        for m in msgs.get(topic, []):
            for t in m.transforms:
                out |= {t.header.frame_id, t.child_frame_id}
    return out


@pytest.mark.timeout(400)
def test_robot_topics_in_the_bag(check_run) -> None:
    from snake_model import description
    msgs, steps = check_run['msgs'], check_run['summary']['steps']
    (urdf,) = msgs['/robot_description']
    root = ET.fromstring(urdf.data)
    links = {e.get('name') for e in root.findall('link')}
    assert len(root.findall("joint[@type='revolute']")) == 2 * 15  # 16 links
    js = msgs['/joint_states']
    assert list(js[0].name) == description.joint_names(16)
    sim = {stamp_ns(m.header.stamp): m for m in msgs['/sim/joint_states']}
    assert len(sim) == steps + 1
    # at the view rate: the first and the closing state among them, each the same JointState
    # as /sim/joint_states of its step
    assert stamp_ns(js[0].header.stamp) == min(sim) and stamp_ns(js[-1].header.stamp) == max(sim)
    assert len(js) < steps + 1 and all(all(np.array_equal(getattr(sim[stamp_ns(
        m.header.stamp)], f), getattr(m, f)) for f in ('position', 'velocity', 'effort'))
        for m in js)
    (static,) = msgs['/tf_static']
    tf = msgs['/tf']
    assert [stamp_ns(m.transforms[0].header.stamp) for m in tf] == [  # with the joint states
        stamp_ns(m.header.stamp) for m in js]
    children = {t.child_frame_id for m in (static, tf[-1]) for t in m.transforms}
    assert children == links  # every URDF link has its frame (REP 105: odom the root)
    assert {t.header.frame_id for t in tf[-1].transforms} - links == {description.ODOM}
    lifted = [t.transform.translation.z for t in tf[-1].transforms if t.transform.translation.z]
    assert lifted, 'no link drawn raised: the grounding pattern does not show'


@pytest.mark.timeout(400)
def test_tf_decodes_in_foreign_readers(check_run) -> None:
    """The bag's /tf through rosbags' own Jazzy typestore (not the definitions the bag
    carries), and the MCAP schema record's name and text as upstream's."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    bag = Path(check_run['summary']['bag'])
    store = get_typestore(Stores.ROS2_JAZZY)
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic in ('/tf', '/tf_static')]
        assert {c.msgtype for c in conns} == {'tf2_msgs/msg/TFMessage'}
        n = 0
        for _c, _t, raw in reader.messages(connections=conns):
            msg = store.deserialize_cdr(raw, 'tf2_msgs/msg/TFMessage')
            assert all(t.transform.rotation.w or t.transform.rotation.z for t in msg.transforms)
            n += 1
    assert n == check_run['counts']['/tf'] + check_run['counts']['/tf_static']
    (mcap,) = bag.glob('*.mcap')
    data = mcap.read_bytes()
    assert b'tf2_msgs/msg/TFMessage' in data and b'ros2msg' in data
    assert b'geometry_msgs/TransformStamped[] transforms' in data  # upstream's definition


def test_tf_decodes_in_foxglove_mcap_reader(check_run) -> None:
    """Foxglove's own MCAP reader and ROS 2 decoder (mcap, mcap-ros2-support: what Foxglove's
    Python tooling reads bags with) decode the bag's /tf and /tf_static from the schema the bag
    carries: every transform is a frame of the URDF tree, rooted at odom."""
    mcap_reader = pytest.importorskip('mcap.reader')
    decoder = pytest.importorskip('mcap_ros2.decoder')
    (path,) = Path(check_run['summary']['bag']).glob('*.mcap')
    n, parents = 0, {}
    with open(path, 'rb') as f:
        reader = mcap_reader.make_reader(f, decoder_factories=[decoder.DecoderFactory()])
        for schema, _channel, _message, msg in reader.iter_decoded_messages(
                topics=['/tf', '/tf_static']):
            assert schema.name == 'tf2_msgs/msg/TFMessage' and schema.encoding == 'ros2msg'
            for tr in msg.transforms:
                parents[tr.child_frame_id] = tr.header.frame_id
            n += 1
    assert n == check_run['counts']['/tf'] + check_run['counts']['/tf_static']
    assert parents['base_link'] == 'odom'
    for child in parents:  # every frame reaches odom through its parents
        frame, hops = child, 0
        while frame != 'odom' and hops <= len(parents):
            frame, hops = parents[frame], hops + 1
        assert frame == 'odom', child


def _rviz_refs(doc: dict) -> tuple[list[tuple[str, str, dict]], set[str]]:
    """([(display class, topic, its QoS dict)], frames) of an .rviz document."""
    displays, frames = [], {doc['Visualization Manager']['Global Options']['Fixed Frame']}
    for d in doc['Visualization Manager']['Displays']:
        for key in ('Topic', 'Description Topic'):
            if key in d:
                displays.append((d['Class'], d[key]['Value'], d[key]))
        if d.get('Reference Frame'):
            frames.add(d['Reference Frame'])
    frames.add(doc['Visualization Manager']['Views']['Current']['Target Frame'])
    return displays, frames


@pytest.mark.timeout(400)
def test_rviz_config_names_what_the_bag_has(check_run) -> None:
    import yaml
    doc = yaml.safe_load(RVIZ.read_text())
    displays, frames = _rviz_refs(doc)
    types = _types(check_run['summary']['bag'])
    classes = {d['Class'] for d in doc['Visualization Manager']['Displays']}
    assert {'rviz_default_plugins/RobotModel', 'rviz_default_plugins/TF',
            'rviz_default_plugins/MarkerArray', 'rviz_default_plugins/Odometry'} <= classes
    for cls, topic, qos in displays:
        assert types.get(topic) == RVIZ_TYPES[cls], (cls, topic)
        if cls.endswith('RobotModel'):  # robot_description is latched
            assert qos['Durability Policy'] == 'Transient Local'
    assert doc['Visualization Manager']['Global Options']['Fixed Frame'] == 'odom'
    assert frames <= _frames(check_run['msgs']), frames - _frames(check_run['msgs'])


def _foxglove_refs(doc: dict) -> tuple[set[str], set[str], list[str]]:
    """(topics, frames, message paths) a Foxglove layout names."""
    topics, frames, paths = set(), set(), []
    for cfg in doc['configById'].values():
        topics |= set(cfg.get('topics', {}))
        for layer in cfg.get('layers', {}).values():
            if layer.get('sourceType') == 'topic':
                topics.add(layer['topic'])
            if layer.get('frameId'):
                frames.add(layer['frameId'])
        if cfg.get('followTf'):
            frames.add(cfg['followTf'])
        paths += [p['value'] for p in cfg.get('paths', [])]
    return topics, frames, paths


def _panels(node) -> list[str]:
    return [node] if isinstance(node, str) else _panels(node['first']) + _panels(node['second'])


@pytest.mark.timeout(400)
def test_foxglove_layout_names_what_the_bag_has(check_run) -> None:
    doc = json.loads(FOXGLOVE.read_text())
    assert {'configById', 'globalVariables', 'userNodes', 'playbackConfig', 'layout'} <= set(doc)
    assert sorted(_panels(doc['layout'])) == sorted(doc['configById'])
    topics, frames, paths = _foxglove_refs(doc)
    types, msgs = _types(check_run['summary']['bag']), check_run['msgs']
    urdf = [layer for cfg in doc['configById'].values()
            for layer in cfg.get('layers', {}).values() if layer['layerId'] == 'foxglove.Urdf']
    assert [u['topic'] for u in urdf] == ['/robot_description']
    assert types['/robot_description'] == 'std_msgs/msg/String'
    assert '/sim/markers' in topics
    for path in paths:  # '/topic.field[...]': the field is in the recorded message
        m = re.fullmatch(r'(/[\w/]+)\.(\w+)(\[.*\])?', path)
        assert m and m.group(1) in msgs, path
        assert hasattr(msgs[m.group(1)][-1], m.group(2)), path
        topics.add(m.group(1))
    assert {p.split('.')[1].split('[')[0] for p in paths} >= {
        'speed', 'e_yaw_total', 'e_pitch_total', 'p'}
    assert topics <= set(types), topics - set(types)
    assert frames <= _frames(msgs), frames - _frames(msgs)


@pytest.mark.timeout(400)
def test_the_views_render_headless_from_the_bag(check_run, tmp_path: Path) -> None:
    """snake_bags.view_render (the README's pictures): every URDF link placed from the bag's
    tf in odom, both pictures written."""
    from snake_bags.view_render import frames_in, read_view, render
    from snake_model import description
    v = read_view(check_run['summary']['bag'])
    world = frames_in(description.ODOM, v.static, v.tf[-1][1])
    assert {description.link_name(i) for i in range(1, 17)} <= set(world)
    paths = render(check_run['summary']['bag'], tmp_path)
    assert [p.name for p in paths] == ['view_rviz.png', 'view_foxglove.png']
    assert all(p.stat().st_size > 10_000 for p in paths)
