"""What every node of the suite shares: parameter tables, the node runner, QoS, discovery,
message fields and the command checks (what nav2_util is to navigation2)."""

__all__ = ["parameters", "node_runner", "qos", "discovery", "message_fields", "commands"]
