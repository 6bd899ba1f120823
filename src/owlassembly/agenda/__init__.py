"""Consistency agenda, strategies and the planning loop (paper §5)."""

from .items import Agenda, Item, ItemKind
from .planner import Planner, PlannerOptions, Step
from .specification import SPECIFICATION_METHODS, Defer, Pick, Restrict, register_specification_method
from .strategy import (
                            Criterion,
                            CriterionKind,
                            Pattern,
                            Strategy,
                            load_knowrob_strategy,
                            load_owlassembly_strategy,
                            load_strategy,
                            strategy_individuals,
)

__all__ = [
                            "SPECIFICATION_METHODS",
                            "Agenda",
                            "Criterion",
                            "CriterionKind",
                            "Defer",
                            "Item",
                            "ItemKind",
                            "Pattern",
                            "Pick",
                            "Planner",
                            "PlannerOptions",
                            "Restrict",
                            "Step",
                            "Strategy",
                            "load_knowrob_strategy",
                            "load_owlassembly_strategy",
                            "load_strategy",
                            "register_specification_method",
                            "strategy_individuals",
]
