"""Headless pictures of the shipped views (rviz/snake.rviz, foxglove/snake_layout.json) from a
recorded bag: the same data the viewers draw, rendered with matplotlib (no display, no RViz).

What is drawn, as the views configure it: the robot model from the bag's robot_description
(each link's URDF cylinder placed at its frame from tf/tf_static, composed to ``odom``), the TF
frames as axes, the simulator's markers (grounded and lifted links, the CM), the CM's odometry
path and a grid in ``odom``; the Foxglove picture adds its plots (CM speed, E_yaw and E_pitch,
the normal forces per link at the same time). A rendering of the bag's data, not a screenshot.

    python -m snake_bags.view_render RUN_OR_BAG --out docs/figures [--time T]
"""

from __future__ import annotations

import argparse
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from snake_ros_common import topics
from snake_ros_common.topics import resolve

from snake_bags.bag_analysis import bag_namespace, resolve_bag


@dataclass
class ViewData:
    urdf: str
    static: dict[str, tuple[str, np.ndarray]]  # child -> (parent, 4x4 in parent)
    tf: list[tuple[int, dict[str, tuple[str, np.ndarray]]]]  # (stamp ns, transforms)
    markers: list[tuple[int, Any]]  # (stamp ns, MarkerArray)
    cm: np.ndarray  # (C, 3): t [s], x, y
    energy: list[Any]
    forces: list[Any]


def _stamp(h: Any) -> int:
    return int(h.stamp.sec) * 1_000_000_000 + int(h.stamp.nanosec)


def _matrix(t: Any) -> np.ndarray:
    """4x4 of a geometry_msgs/Transform."""
    x, y, z, w = t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w
    m = np.eye(4)
    m[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    m[:3, 3] = t.translation.x, t.translation.y, t.translation.z
    return m


def read_view(bag_path: str | Path) -> ViewData:
    from rosbags.highlevel import AnyReader
    bag = resolve_bag(bag_path)
    with AnyReader([bag]) as reader:
        ns = bag_namespace({c.topic for c in reader.connections}, bag)
        names = {resolve(n, ns): n for n in (topics.ROBOT_DESCRIPTION, topics.TF,
                                             topics.TF_STATIC, topics.MARKERS, topics.CM_ODOM,
                                             topics.ENERGY_STATE, topics.NORMAL_FORCES)}
        out: dict[str, list] = {n: [] for n in names.values()}
        conns = [c for c in reader.connections if c.topic in names]
        for c, _t, raw in reader.messages(connections=conns):
            out[names[c.topic]].append(reader.deserialize(raw, c.msgtype))

    def transforms(msg: Any) -> dict[str, tuple[str, np.ndarray]]:
        return {t.child_frame_id: (t.header.frame_id, _matrix(t.transform))
                for t in msg.transforms}

    static: dict[str, tuple[str, np.ndarray]] = {}
    for m in out[topics.TF_STATIC]:
        static.update(transforms(m))
    tf = sorted(((_stamp(m.transforms[0].header), transforms(m)) for m in out[topics.TF]
                 if m.transforms), key=lambda x: x[0])
    markers = sorted(((_stamp(m.markers[0].header), m) for m in out[topics.MARKERS]
                      if m.markers), key=lambda x: x[0])
    cm = np.array([(_stamp(m.header) * 1e-9, m.pose.pose.position.x, m.pose.pose.position.y)
                   for m in out[topics.CM_ODOM]]).reshape(-1, 3)
    cm = cm[np.argsort(cm[:, 0])]
    urdf = out[topics.ROBOT_DESCRIPTION][-1].data if out[topics.ROBOT_DESCRIPTION] else ''
    return ViewData(urdf, static, tf, markers, cm, out[topics.ENERGY_STATE],
                    out[topics.NORMAL_FORCES])


def frames_in(root: str, static: dict, dynamic: dict) -> dict[str, np.ndarray]:
    """Every frame's 4x4 pose in ``root``, composing the transforms (a tf2 lookup)."""
    edges = {**static, **dynamic}
    out: dict[str, np.ndarray] = {root: np.eye(4)}

    def pose(frame: str, depth: int = 0) -> np.ndarray | None:
        if frame in out:
            return out[frame]
        if frame not in edges or depth > 1000:
            return None
        parent, m = edges[frame]
        p = pose(parent, depth + 1)
        if p is None:
            return None
        out[frame] = p @ m
        return out[frame]

    for f in edges:
        pose(f)
    return out


def _cylinders(urdf: str) -> list[tuple[str, np.ndarray, float, float]]:
    """(link, 4x4 of the visual in the link, radius, length) of every cylinder visual."""
    out = []
    for link in ET.fromstring(urdf).findall('link'):
        for vis in link.findall('visual'):
            cyl = vis.find('geometry/cylinder')
            if cyl is None:
                continue
            o = vis.find('origin')
            xyz = [float(v) for v in (o.get('xyz', '0 0 0') if o is not None else '0 0 0').split()]
            r, p, y = [float(v) for v in (o.get('rpy', '0 0 0') if o is not None
                                          else '0 0 0').split()]
            cr, sr, cp, sp = np.cos(r), np.sin(r), np.cos(p), np.sin(p)
            cy, sy = np.cos(y), np.sin(y)
            m = np.eye(4)
            m[:3, :3] = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                         [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                         [-sp, cp * sr, cp * cr]]
            m[:3, 3] = xyz
            out.append((link.get('name'), m, float(cyl.get('radius')), float(cyl.get('length'))))
    return out


Z_TOP = 0.08  # [m] height shown, at the scale of x and y


def _at(seq: list[tuple[int, Any]], t_ns: int) -> Any:
    """The latest item stamped at or before t_ns (the first one before any)."""
    stamps = [s for s, _ in seq]
    k = max(int(np.searchsorted(stamps, t_ns, side='right')) - 1, 0)
    return seq[k][1]


def draw_scene(ax, v: ViewData, t_ns: int, dark: bool = True) -> None:
    """The 3D scene at time t_ns on a matplotlib 3D axes, fixed frame odom."""
    world = frames_in('odom', v.static, _at(v.tf, t_ns))
    fg = '#dddddd' if dark else '#333333'
    if dark:
        ax.set_facecolor('#303030')
    body = np.array([m[:3, 3] for f, m in world.items() if f.startswith('link_')])
    lo, hi = body.min(axis=0)[:2], body.max(axis=0)[:2]
    base, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) + 0.08
    for g in np.arange(np.floor((base[0] - half) / 0.1) * 0.1, base[0] + half + 1e-9, 0.1):
        ax.plot([g, g], [base[1] - half, base[1] + half], [0, 0], color='#a0a0a4', lw=0.4,
                alpha=0.5)  # the grid in odom, 0.1 m cells
    for g in np.arange(np.floor((base[1] - half) / 0.1) * 0.1, base[1] + half + 1e-9, 0.1):
        ax.plot([base[0] - half, base[0] + half], [g, g], [0, 0], color='#a0a0a4', lw=0.4,
                alpha=0.5)
    u = np.linspace(0, 2 * np.pi, 16)
    for link, vis, r, length in _cylinders(v.urdf):  # the robot model
        if link not in world:
            continue
        m = world[link] @ vis
        zs = np.array([-length / 2, length / 2])
        uu, zz = np.meshgrid(u, zs)
        pts = np.stack([r * np.cos(uu), r * np.sin(uu), zz, np.ones_like(uu)], axis=-1) @ m.T
        ax.plot_surface(pts[..., 0], pts[..., 1], pts[..., 2], color='#1a991a', alpha=0.85,
                        linewidth=0, shade=True)
    for f, m in world.items():  # TF axes
        if f.startswith('yaw_'):
            continue
        o = m[:3, 3]
        for k, c in enumerate(('r', 'g', 'b')):
            e = o + 0.03 * m[:3, k]
            ax.plot([o[0], e[0]], [o[1], e[1]], [o[2], e[2]], color=c, lw=1.0)
    if v.markers:  # the simulator's markers, in odom
        for mk in _at(v.markers, t_ns).markers:
            col = (mk.color.r, mk.color.g, mk.color.b)
            if mk.type == 5:  # LINE_LIST
                p = np.array([(q.x, q.y, q.z) for q in mk.points]).reshape(-1, 2, 3)
                for a, b in p:
                    ax.plot(*zip(a, b, strict=True), color=col, lw=2.5 if mk.id == 0 else 1.5)
            elif mk.type == 2:  # SPHERE
                ax.scatter([mk.pose.position.x], [mk.pose.position.y], [mk.pose.position.z],
                           color=col, s=30)
    cm = v.cm[v.cm[:, 0] <= t_ns * 1e-9 + 1e-9]
    ax.plot(cm[:, 1], cm[:, 2], np.zeros(len(cm)), color='#ffcc00', lw=1.2, label='CM path')
    ax.set_xlim(base[0] - half, base[0] + half)
    ax.set_ylim(base[1] - half, base[1] + half)
    ax.set_zlim(0.0, Z_TOP)
    ax.set_box_aspect((1, 1, Z_TOP / (2 * half)), zoom=1.3)
    ax.view_init(elev=18, azim=-75)
    ax.set_axis_off()  # as the viewers: the grid (0.1 m cells in odom) is the scale
    ax.text2D(0.02, 0.02, 'grid: 0.1 m cells in odom; green: the URDF links at their tf frames\n'
              '(lifted ones raised); lines: the markers (orange: lifted); yellow: CM path',
              transform=ax.transAxes, color=fg, fontsize=7)


def render(bag: str | Path, out_dir: str | Path, t: float | None = None) -> list[Path]:
    """view_rviz.png and view_foxglove.png of the bag at sim time t (default: its last tf)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    v = read_view(bag)
    t_ns = v.tf[-1][0] if t is None else int(round(t * 1e9))
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    title = f't = {t_ns * 1e-9:.2f} s'
    fig = plt.figure(figsize=(8, 5.5), facecolor='#303030')
    ax = fig.add_subplot(projection='3d')
    draw_scene(ax, v, t_ns)
    ax.set_title(f'rviz/snake.rviz, rendered from the bag ({title}): RobotModel, TF, markers, '
                 'CM path; fixed frame odom', color='#dddddd',
                 fontsize=8)
    fig.subplots_adjust(0, 0, 1, 0.95)
    paths = [out_dir / 'view_rviz.png']
    fig.savefig(paths[0], dpi=110, facecolor=fig.get_facecolor())
    plt.close(fig)

    fig = plt.figure(figsize=(11, 5.5))
    grid = fig.add_gridspec(3, 2, width_ratios=(3, 2))
    ax = fig.add_subplot(grid[:, 0], projection='3d')
    draw_scene(ax, v, t_ns, dark=False)
    ax.set_title(f'3D panel: URDF layer from /robot_description, markers ({title})',
                 fontsize=8)
    e = [m for m in v.energy if _stamp(m.header) <= t_ns]
    te = np.array([_stamp(m.header) * 1e-9 for m in e])
    ax1 = fig.add_subplot(grid[0, 1])
    ax1.plot(te, [m.speed for m in e], label='speed')
    ax1.set_ylabel('CM speed [m/s]', fontsize=7)
    ax2 = fig.add_subplot(grid[1, 1])
    ax2.plot(te, [m.e_yaw_total for m in e], label='E_yaw')
    ax2.plot(te, [m.e_pitch_total for m in e], label='E_pitch')
    ax2.set_ylabel('energy [J]', fontsize=7)
    ax3 = fig.add_subplot(grid[2, 1])
    nf = _at(sorted(((_stamp(m.header), m) for m in v.forces), key=lambda x: x[0]), t_ns)
    ax3.plot(np.arange(len(nf.p)), nf.p, marker='o', label='p (now)')
    ax3.set_ylabel('normal force [N]', fontsize=7)
    ax3.set_xlabel('link index', fontsize=7)
    for a in (ax1, ax2, ax3):
        a.legend(fontsize=7, loc='best')
        a.tick_params(labelsize=7)
        a.grid(alpha=0.3)
    ax2.set_xlabel('sim time [s]', fontsize=7)
    fig.suptitle('foxglove/snake_layout.json, rendered from the bag (not a screenshot)',
                 fontsize=9)
    paths.append(out_dir / 'view_foxglove.png')
    fig.savefig(paths[1], dpi=110)
    plt.close(fig)
    return paths


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('bag')
    ap.add_argument('--out', default='docs/figures')
    ap.add_argument('--time', type=float, default=None, help='sim time [s] (default: the end)')
    a = ap.parse_args(argv)
    for p in render(a.bag, a.out, a.time):
        print(p)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
