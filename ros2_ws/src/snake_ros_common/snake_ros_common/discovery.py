"""Discovery: which named nodes have subscribed to (and matched) a node's publishers."""

from __future__ import annotations


def missing_subscribers(node, publishers: dict, names: list[str]) -> list[str]:
    """'node on /topic' for each named node not yet subscribed and matched to each publisher.

    ``publishers``: {topic: rclpy Publisher}. A node counts when the graph lists its
    subscription and the publisher's matched-subscription count covers every graph subscriber
    (the DDS endpoints matched, so reliable messages published from now on reach it).
    """
    missing = []
    for topic, pub in publishers.items():
        infos = node.get_subscriptions_info_by_topic(topic)
        present = {i.node_name for i in infos}
        matched = pub.get_subscription_count() >= len(infos)
        for name in names:
            if name not in present or not matched:
                missing.append(f'{name} on {topic}')
    return missing


def node_names(text: str) -> list[str]:
    """'a, b' -> ['a', 'b']."""
    return [t.strip() for t in text.split(',') if t.strip()]


UNKNOWN = ('', '_NODE_NAME_UNKNOWN_')  # rmw's name of an endpoint whose node is not known yet


class PublisherWatch:
    """Every publisher of ``topics`` (relative names of the topic table) checked against the
    table's ``publisher``: the graph's publishers with their node names, every ``period`` wall
    seconds, and the DDS writers matched to the node's subscriptions (``subs``: {topic:
    Subscription}), so a writer the graph never names is counted too. ``on_foreign(why)`` is
    called once per foreign publisher (run_checks.foreign_publisher says why); a publisher
    listed before its node's name is known is decided once it is, or at :meth:`finish`."""

    def __init__(self, node, topics, on_foreign, subs: dict | None = None,
                 period: float = 0.1) -> None:
        from rclpy.clock import Clock, ClockType

        from snake_ros_common.run_checks import foreign_publisher
        self.node, self.topics, self.on_foreign = node, list(topics), on_foreign
        self.subs, self.seen = dict(subs or {}), set()
        self.unnamed: dict[bytes, str] = {}  # gid -> topic, listed without a node name yet
        self.named: dict[str, set] = {t: set() for t in self.topics}  # gids the graph named
        self.most: dict[str, int] = {t: 0 for t in self.topics}  # most matched writers
        self._foreign = foreign_publisher
        self.timer = node.create_timer(period, self.check,
                                       clock=Clock(clock_type=ClockType.STEADY_TIME))

    def check(self) -> None:
        ns = self.node.get_namespace()
        for topic in self.topics:
            fq = self.node.resolve_topic_name(topic)
            for info in self.node.get_publishers_info_by_topic(fq):
                gid = bytes(info.endpoint_gid)
                if info.node_name in UNKNOWN:  # its node's name not yet discovered
                    self.unnamed[gid] = fq
                    continue
                self.unnamed.pop(gid, None)
                self.named[topic].add(gid)
                why = self._foreign(topic, info.node_name, info.node_namespace, ns)
                if why and gid not in self.seen:
                    self.seen.add(gid)
                    self.on_foreign(why)
            sub = self.subs.get(topic)
            if sub is not None:
                self.most[topic] = max(self.most[topic], sub.get_publisher_count())

    def finish(self) -> None:
        """Last check: writers the graph never named count as foreign."""
        self.check()
        for gid, fq in self.unnamed.items():
            if gid not in self.seen:
                self.seen.add(gid)
                self.on_foreign(f'a publisher of unknown node on {fq} (never named in the '
                                f'graph): run not clean')
        for topic in self.topics:
            extra = self.most[topic] - len(self.named[topic])
            if extra > 0 and ('unnamed', topic) not in self.seen:
                self.seen.add(('unnamed', topic))
                self.on_foreign(f'{extra} unidentified publisher(s) on '
                                f'{self.node.resolve_topic_name(topic)}: run not clean')
