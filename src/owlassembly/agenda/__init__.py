"""Consistency agenda, strategies and the planning loop (paper §5)."""

from .items import Item, ItemKind
from .planner import PlanResult, Planner, PlannerOptions, Step
from .specification import (SPECIFICATION_METHODS, Defer, Pick, Restrict,
                            register_specification_method)
from .strategy import (Criterion, Pattern, Strategy, load_knowrob_strategy, load_owlassembly_strategy,
                       load_strategy, strategy_individuals)

__all__ = ["SPECIFICATION_METHODS", "Defer", "Pick", "Restrict", "register_specification_method", "Criterion", "Item", "ItemKind", "Pattern", "PlanResult", "Planner", "PlannerOptions", "Step",
           "Strategy", "load_knowrob_strategy", "load_owlassembly_strategy", "load_strategy",
           "strategy_individuals"]
