"""The perception–action loop (paper Figure 1): an executive interface over the planner, and a
simulated assembly cell that closes the loop without a robot."""

from .executive import ActionRequest, AssemblyTask, Failure, NoAction, ReportResult, TaskObserver, TaskUpdate
from .simulation import FaultSpec, SimulatedCell, simulate

__all__ = [
           "ActionRequest",
           "AssemblyTask",
           "Failure",
           "FaultSpec",
           "NoAction",
           "ReportResult",
           "SimulatedCell",
           "TaskObserver",
           "TaskUpdate",
           "simulate",
]
