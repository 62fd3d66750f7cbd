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
