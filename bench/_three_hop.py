"""The floor of the lockstep critical path: a three-process rclpy cycle, sim -> gait -> torque
-> sim.

``python bench/_three_hop.py ROLE N [--executor events|single|waitset] [--msgs tiny|ours]
[--qos reliable|best_effort]``, ROLE sim, gait or torque, the three on one private domain
(bench/bench_three_hop.py starts them). The sim process publishes progress k, the gait answers
with a target k, the torque process with torques k, and the sim then publishes k + 1: three
sequential hops per cycle, nothing pipelined. ``--msgs tiny``: a std_msgs/Header on every hop;
``ours``: NormalForces, YawTargets and PitchTorques of a 16-link robot, filled as the nodes fill
them. ``--executor``: the rclpy EventsExecutor or SingleThreadedExecutor spun with spin_once, or
a plain loop on an rclpy WaitSet that takes and handles the messages itself.

Each process prints one JSON line: its CPU time per cycle (all threads), the median wall and
main-thread CPU time of one publish call and, for the sim, the mean cycle time over N cycles
after 100 warm-up ones (and the median interval; pipelined, the steps come in bursts).

``--lookahead L`` (L > 0) pipelines the cycle as the graph does: the sim publishes progress k
once it holds target k (straight from the gait) and torques k; the gait keeps its targets L
steps ahead of the progress (steps 0..L at the start). Per step: 3 publishes and 4 deliveries
(progress to the gait, the target to the sim and the torque process, the torques to the sim),
the graph's control loop without the mask, the state topics and the energy monitor.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

WARM = 100
HOPS = {'sim': ('/hop/torques', '/hop/progress'), 'gait': ('/hop/progress', '/hop/targets'),
        'torque': ('/hop/targets', '/hop/torques')}  # role -> (in, out)


def message_types(kind: str) -> dict:
    from std_msgs.msg import Header
    if kind == 'tiny':
        return dict.fromkeys(('/hop/progress', '/hop/targets', '/hop/torques'), Header)
    from snake_msgs.msg import NormalForces, PitchTorques, YawTargets
    return {'/hop/progress': NormalForces, '/hop/targets': YawTargets,
            '/hop/torques': PitchTorques}


def fill(msg, k: int, n: int = 16) -> None:
    """The fields the graph's nodes fill, at their sizes for n links."""
    from array import array
    name = type(msg).__name__
    f = array('d', [0.1 * i for i in range(n)])
    g = array('d', [0.1 * i for i in range(n - 1)])
    if name == 'Header':
        msg.stamp.sec, msg.frame_id = k, 'bench'
    elif name == 'NormalForces':
        msg.step, msg.p, msg.grounded = k, f, [True] * n
    elif name == 'YawTargets':
        msg.step, msg.gait = k, 'sidewinding'
        msg.phi = msg.phi_dot = msg.phi_ddot = msg.phi_hold = g
    else:
        msg.step, msg.phi, msg.grounded = k, g, [True] * n
        msg.tau_hat, msg.n_roll, msg.f, msg.p = g, g, f, f


def step_of(msg) -> int:
    return msg.stamp.sec if hasattr(msg, 'stamp') else msg.step


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('role', choices=tuple(HOPS))
    ap.add_argument('n', type=int)
    ap.add_argument('--executor', default='events', choices=('events', 'single', 'waitset'))
    ap.add_argument('--msgs', default='tiny', choices=('tiny', 'ours'))
    ap.add_argument('--qos', default='reliable', choices=('reliable', 'best_effort'))
    ap.add_argument('--lookahead', type=int, default=0)
    a = ap.parse_args(argv)

    import rclpy
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    rel = ReliabilityPolicy.RELIABLE if a.qos == 'reliable' else ReliabilityPolicy.BEST_EFFORT
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50,
                     reliability=rel)
    types = message_types(a.msgs)
    rclpy.init()
    node = rclpy.create_node(f'hop_{a.role}')
    topic_in, topic_out = HOPS[a.role]
    pub = node.create_publisher(types[topic_out], topic_out, qos)
    out = types[topic_out]()
    state = {'k': -1, 'times': [], 'cpu0': None}
    total = WARM + a.n

    pub_wall: list[float] = []
    pub_cpu: list[float] = []

    def send(k: int) -> None:
        fill(out, k)
        w, c = time.perf_counter(), time.thread_time()
        pub.publish(out)
        pub_cpu.append(time.thread_time() - c)
        pub_wall.append(time.perf_counter() - w)

    held: dict[str, set[int]] = {'/hop/targets': set(), '/hop/torques': set()}
    sent = {'k': -1}

    def step_done(k: int) -> None:
        state['k'] = k
        if k == WARM:
            state['cpu0'] = time.process_time()
        state['times'].append(time.perf_counter())
        if k + 1 < total:
            send(k + 1)

    def advance() -> None:  # pipelined sim: step k once its target and torques are in
        while state['k'] + 1 in held['/hop/torques'] and state['k'] + 1 in held['/hop/targets']:
            step_done(state['k'] + 1)

    def on_msg(msg) -> None:
        k = step_of(msg)
        if a.role == 'sim' and a.lookahead:
            held['/hop/torques'].add(k)
            advance()
            return
        if a.role == 'sim':
            step_done(k)
            return
        state['k'] = k
        if k == WARM:
            state['cpu0'] = time.process_time()
        if a.role == 'gait' and a.lookahead:  # keep lookahead steps ahead of the progress
            while sent['k'] < min(k + a.lookahead, total - 1):
                sent['k'] += 1
                send(sent['k'])
        else:
            send(k)

    def on_target(msg) -> None:
        held['/hop/targets'].add(step_of(msg))
        advance()

    subs = [node.create_subscription(types[topic_in], topic_in, on_msg, qos)]
    if a.role == 'sim' and a.lookahead:
        subs.append(node.create_subscription(types['/hop/targets'], '/hop/targets', on_target,
                                             qos))
    deadline = time.monotonic() + 120.0
    if a.executor == 'waitset':
        ws = _rclpy.WaitSet(len(subs), 0, 0, 0, 0, 0, node.context.handle)

        def spin(timeout: float) -> None:
            ws.clear_entities()
            for sub in subs:
                ws.add_subscription(sub.handle)
            ws.wait(int(timeout * 1e9))
            ready = ws.get_ready_entities('subscription')
            for sub in subs:
                if sub.handle.pointer in ready:
                    while (got := sub.handle.take_message(sub.msg_type, False)) is not None:
                        sub.callback(got[0])
    else:
        if a.executor == 'events':
            from rclpy.experimental import EventsExecutor
            ex = EventsExecutor()
        else:
            ex = rclpy.executors.SingleThreadedExecutor()
        ex.add_node(node)

        def spin(timeout: float) -> None:
            ex.spin_once(timeout_sec=timeout)

    if a.role == 'sim':  # start once the cycle is connected end to end
        while (pub.get_subscription_count() < 1 or node.count_publishers(topic_in) < 1
               or node.count_publishers('/hop/targets') < 1) and time.monotonic() < deadline:
            spin(0.05)
        time.sleep(1.0)
        send(0)
    while state['k'] < total - 1 and time.monotonic() < deadline:
        spin(0.5)
    cpu = (time.process_time() - state['cpu0']) / a.n if state['cpu0'] is not None else None
    res = {f'{a.role}_cpu': cpu, f'{a.role}_pub_wall': statistics.median(pub_wall[WARM:]),
           f'{a.role}_pub_cpu': statistics.median(pub_cpu[WARM:])}
    if a.role == 'sim':
        t = state['times'][WARM:]
        res['cycle'] = (t[-1] - t[0]) / (len(t) - 1)  # throughput: bursts make medians lie
        res['cycle_median'] = statistics.median(b - a_ for a_, b in zip(t, t[1:], strict=False))
        res['cycles'] = len(t)
    print(json.dumps(res), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
