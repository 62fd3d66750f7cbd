"""Two-process rclpy ping-pong, the floor of the graph's messaging on this machine.

``python bench/_pingpong.py echo|ping N``: the echo process sends every /bench_ping back on
/bench_pong; the ping process sends N (after 100 warm-up ones), one at a time, each once the
last came back, and prints one JSON line: median round trip [s] and the CPU time of each
process per round trip [s] (all its threads: rclpy, the executor, Fast DDS). Both spin the
rclpy EventsExecutor, as the nodes do, with the graph's state QoS (reliable, depth 50), and a
std_msgs/Header as message (a stamp and a frame id). Run by bench_graph.py on a private domain.
"""

from __future__ import annotations

import json
import statistics
import sys
import time

WARM = 100


def main(role: str, n: int) -> int:
    import rclpy
    from rclpy.experimental import EventsExecutor
    from snake_ros_common.qos import STATE_QOS
    from std_msgs.msg import Header

    rclpy.init()
    node = rclpy.create_node(f'bench_{role}')
    out, inp = ('/bench_ping', '/bench_pong') if role == 'ping' else ('/bench_pong', '/bench_ping')
    pub = node.create_publisher(Header, out, STATE_QOS)
    got: list[float] = []

    def on_msg(msg) -> None:
        if role == 'echo':
            pub.publish(msg)
        got.append(time.perf_counter())

    node.create_subscription(Header, inp, on_msg, STATE_QOS)
    ex = EventsExecutor()
    ex.add_node(node)
    deadline = time.monotonic() + 60.0
    if role == 'echo':
        cpu0 = None
        while len(got) < WARM + n and time.monotonic() < deadline:
            if cpu0 is None and len(got) >= WARM:
                cpu0 = time.process_time()
            ex.spin_once(timeout_sec=0.1)
        print(json.dumps({'echo_cpu': (time.process_time() - (cpu0 or 0.0)) / n}), flush=True)
    else:
        while (pub.get_subscription_count() < 1 or node.count_publishers(inp) < 1) and \
                time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        time.sleep(0.3)
        rtt, msg = [], Header(frame_id='bench')
        for i in range(WARM + n):
            if i == WARM:
                cpu0 = time.process_time()
            k, t0 = len(got), time.perf_counter()
            pub.publish(msg)
            while len(got) == k and time.monotonic() < deadline:
                ex.spin_once(timeout_sec=1.0)
            rtt.append(got[-1] - t0 if len(got) > k else float('nan'))
        print(json.dumps({'rtt': statistics.median(rtt[WARM:]),
                          'ping_cpu': (time.process_time() - cpu0) / n}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    raise SystemExit(main(sys.argv[1], int(sys.argv[2])))
