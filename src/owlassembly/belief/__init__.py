"""Assembly belief state: object frames, connections and grasps (paper §3).

Plain string names only; wiring to the OWL knowledge base happens elsewhere.
"""

from .events import EventReason, PoseEvent, PoseListener
from .frames import FrameCycleError, FrameError, FrameTree, UnknownFrameError
from .pose import Pose
from .state import BeliefFrames, FrameKind

__all__ = [
    "BeliefFrames",
    "EventReason",
    "FrameCycleError",
    "FrameError",
    "FrameKind",
    "FrameTree",
    "Pose",
    "PoseEvent",
    "PoseListener",
    "UnknownFrameError",
]
