"""Pose publications of the belief state (paper §3).

Object poses are published rarely: when an object's reference frame changes (it entered or left
an assembly, or a grasp/ungrasp happened), and at a large periodic interval.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

from .pose import Pose


class EventReason(StrEnum):
    """Why a pose was published."""

    ADDED = "added"
    ENTERED_ASSEMBLY = "entered_assembly"
    LEFT_ASSEMBLY = "left_assembly"
    GRASPED = "grasped"
    RELEASED = "released"
    REPUBLISH = "republish"


@dataclass(frozen=True, slots=True)
class PoseEvent:
    """``object`` is fixed in ``parent`` at ``pose`` (``T_parent_object``), published at ``stamp``."""

    object: str
    parent: str
    pose: Pose
    reason: EventReason
    stamp: float


PoseListener = Callable[[PoseEvent], None]
