"""Agenda items (paper §5.1, Figure 3): classify, decompose, integrate, detach."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from ..reasoning.explain import Individual, Individuals
from ..reasoning.notation import expr_str, prop_str


class ItemKind(Enum):
    CLASSIFY = "classify"
    DECOMPOSE = "decompose"
    INTEGRATE = "integrate"
    DETACH = "detach"


@dataclass(eq=False)
class Item:
    """One agenda item. Mutable where the loop changes it (domain restriction, cardinality,
    inhibition); identity is the ``serial``, a monotone tie-breaker."""

    serial: int
    kind: ItemKind
    subject: int
    prop: int
    domain: object            # class expression, Individual or Individuals
    card: int
    depth: int
    cause: object             # (individual, restriction) or another Item
    inhibition: int = 0
    vector: tuple = field(default=(), compare=False)
    #: where the item sits on the agenda: (vector, descending; insertion sequence) (Planner.insert)
    order: tuple = field(default=(), compare=False)
    #: (individual, restriction) of the conjunct of the cause this item answers (see
    #: Reasoner.up_to_local); its validity is checked against that conjunct only
    local: object = None
    #: (value, filler) the item's derivation descended to below ``local`` through nested
    #: existentials (Reasoner.up_to_routes), or None: while ``local`` is unmet, the item's
    #: validity is checked from there
    inner: object = None

    def __post_init__(self) -> None:
        if self.card < 1:
            raise ValueError("an agenda item needs a positive cardinality")

    def key(self) -> tuple:
        cause = self.cause if isinstance(self.cause, tuple) else ("item", self.cause.serial)
        return (self.kind, self.subject, self.prop, self.domain, cause)

    def describe(self, kb) -> str:
        """The item in the reference notation: ``decompose S −P→ D``."""
        if self.kind is ItemKind.CLASSIFY:
            return f"classify {kb.name(self.subject)} {expr_str(kb, self.domain)}"
        dom = expr_str(kb, self.domain)
        card = f" ×{self.card}" if self.card > 1 else ""
        return f"{self.kind.value} {kb.name(self.subject)} −{prop_str(kb, self.prop)}→ {dom}{card}"


def is_individual_domain(d) -> bool:
    return type(d) in (Individual, Individuals)
