"""Render a recorded run from its rosbag2 bag: a matplotlib 3-D view of the ``/tf`` frames at the
end (parts coloured as the last ``/owlassembly/markers`` colours them, each frame linked to the
frame it is fixed in) and the gripper's path over the run. The bag is read with ``rosbags`` alone
(the Jazzy typestore, the project's types from the bag's own definitions).

    python tools/bag_picture.py run_bag -o docs/ros-plane.png

Needs the ``ros`` and ``plot`` extras. README's picture (docs/ros-plane.png) is made this way from
``owlassembly simulate --product plane --faults slip=0.3 --seed 2 --record run_bag``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from owlassembly.belief import Pose
from owlassembly.ros.scene import Transform, world_poses


def short(name: str) -> str:
    return name.rsplit("#", 1)[-1].rsplit("/", 1)[-1]


def read(bag: Path):
    ts = get_typestore(Stores.ROS2_JAZZY)
    tfs: list[Transform] = []
    gripper: list[tuple[float, float, float]] = []
    colours: dict[str, tuple] = {}
    n = 0
    with Reader(bag) as r:
        for c in r.connections:
            if c.msgtype not in ts.types:
                ts.register(get_types_from_msg(c.msgdef.data, c.msgtype))
        for c, _stamp, raw in r.messages():
            m = ts.deserialize_cdr(raw, c.msgtype)
            n += 1
            if c.topic in ("/tf", "/tf_static"):
                for x in m.transforms:
                    t, q = x.transform.translation, x.transform.rotation
                    tfs.append(Transform(x.header.frame_id, x.child_frame_id,
                                         Pose((t.x, t.y, t.z), (q.x, q.y, q.z, q.w))))
                    if x.child_frame_id == "gripper":
                        gripper.append((t.x, t.y, t.z))
            elif c.topic == "/owlassembly/markers":
                colours = {mk.header.frame_id: (mk.color.r, mk.color.g, mk.color.b) for mk in m.markers}
    return tfs, gripper, colours, n


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bag", type=Path)
    ap.add_argument("-o", "--output", type=Path, required=True)
    ap.add_argument("--title", default=None)
    args = ap.parse_args(argv)
    tfs, gripper, colours, n = read(args.bag)
    world = world_poses(tfs)
    latest = {t.child: t for t in tfs}
    fig = plt.figure(figsize=(9, 7), dpi=110)
    ax = fig.add_subplot(projection="3d")
    for name, t in sorted(latest.items()):
        if t.parent in world:
            a, b = world[t.parent].translation, world[name].translation
            ax.plot(*zip(a, b, strict=True), color="0.6", linewidth=0.8)
    for name, p in sorted(world.items()):
        x, y, z = p.translation
        if name == "gripper":
            ax.scatter([x], [y], [z], marker="^", s=60, color="black")
            ax.text(x, y, z + 0.01, "gripper", fontsize=7)
            continue
        ax.scatter([x], [y], [z], s=40, color=colours.get(name, (0.3, 0.3, 0.3)), depthshade=False)
        ax.text(x, y, z + 0.004, short(name), fontsize=6)
    if gripper:
        ax.plot(*zip(*gripper, strict=True), linestyle="--", linewidth=0.7, color="black", alpha=0.5,
                label="gripper path")
        ax.legend(loc="upper left", fontsize=8)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(args.title or f"{args.bag.name}: /tf frames at the end ({n} messages)", fontsize=10)
    fig.tight_layout()
    fig.savefig(args.output)
    print(f"wrote {args.output} ({len(world)} frames)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
