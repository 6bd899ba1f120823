"""The ROS 2 world (the ``ros`` extra): rosbag2 recordings (:mod:`.bag`) and a live Foxglove
view (:mod:`.live`) of an assembly task, fed by one watch over the executive and the belief
frames (:mod:`.scene`), and the way back (:mod:`.replay`: perceptions recorded in a bag, replayed
into a task). :mod:`.scene` needs no extra; the others import ``rosbags`` / ``foxglove-sdk``."""

from .scene import LogicalClock, PartView, Sink, TaskWatch, Transform, wall_clock

__all__ = ["LogicalClock", "PartView", "Sink", "TaskWatch", "Transform", "wall_clock"]
