"""Agenda items (paper §5.1, Figure 3): classify, decompose, integrate, detach."""

from __future__ import annotations

import heapq
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING

from ..classexpr import ClassExpr
from ..reasoning.explain import Individual, Individuals
from ..reasoning.notation import expr_str, prop_str

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

if TYPE_CHECKING:
    from typing_extensions import TypeIs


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
    domain: ClassExpr | Individual | Individuals
    card: int
    depth: int
    cause: tuple[int, ClassExpr] | Item | None  # (individual, restriction) or another Item; None for a probe
    inhibition: int = 0
    vector: tuple = field(default=(), compare=False)
    #: where the item sits on the agenda: (vector, descending; insertion sequence) (Planner.insert)
    order: tuple = field(default=(), compare=False)
    #: (individual, restriction) of the conjunct of the cause this item answers (see
    #: Reasoner.up_to_local); its validity is checked against that conjunct only
    local: tuple[int, ClassExpr] | None = None
    #: (value, filler) the item's derivation descended to below ``local`` through nested
    #: existentials (Reasoner.up_to_routes), or None: while ``local`` is unmet, the item's
    #: validity is checked from there
    inner: tuple[int, ClassExpr] | None = None

    def __post_init__(self) -> None:
        if self.card < 1:
            raise ValueError("an agenda item needs a positive cardinality")

    def key(self) -> tuple:
        assert self.cause is not None, "a probe item has no key"
        cause = self.cause if isinstance(self.cause, tuple) else ("item", self.cause.serial)
        return (self.kind, self.subject, self.prop, self.domain, cause)

    def describe(self, kb: KnowledgeBase) -> str:
        """The item in the reference notation: ``decompose S −P→ D``."""
        if self.kind is ItemKind.CLASSIFY:
            return f"classify {kb.name(self.subject)} {expr_str(kb, self.domain)}"
        dom = expr_str(kb, self.domain)
        card = f" ×{self.card}" if self.card > 1 else ""
        return f"{self.kind.value} {kb.name(self.subject)} −{prop_str(kb, self.prop)}→ {dom}{card}"


def is_individual_domain(d: object) -> TypeIs[Individual | Individuals]:
    return type(d) in (Individual, Individuals)


class Desc:
    """A selection vector that sorts in descending order."""

    __slots__ = ("v",)

    def __init__(self, v: tuple) -> None:
        self.v = v

    def __lt__(self, other: Desc) -> bool:
        return other.v < self.v

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Desc) and self.v == other.v

    __hash__ = None  # type: ignore[assignment]


def order_of(item: Item) -> tuple:
    return item.order


class Agenda:
    """The agenda: items in (selection vector descending, insertion sequence) order — the best
    item first, FIFO among equals (paper §5.3). A binary heap keyed by ``Item.order`` with lazy
    deletion, and the items present by serial: push, pop and discard in O(log n).

    An item's ``order`` is fixed when it is pushed (:meth:`Planner.insert`); an item pushed again
    (deferred, restricted) gets a new order and its old heap entry is skipped."""

    __slots__ = ("_heap", "_live")

    def __init__(self, items: Iterable[Item] = ()) -> None:
        self._heap: list[tuple[tuple, Item]] = []
        self._live: dict[int, Item] = {}
        for it in items:
            self.push(it)

    def push(self, item: Item) -> None:
        self._live[item.serial] = item
        heapq.heappush(self._heap, (item.order, item))  # orders are unique: items never compared

    def _current(self, order: tuple, item: Item) -> bool:
        return self._live.get(item.serial) is item and item.order is order

    def pop(self) -> Item:
        """The best item, removed. Raises IndexError on an empty agenda."""
        heap = self._heap
        while heap:
            order, item = heapq.heappop(heap)
            if self._current(order, item):
                del self._live[item.serial]
                return item
        raise IndexError("pop from an empty agenda")

    def discard(self, item: Item) -> bool:
        """Remove the item if it is on the agenda; whether it was."""
        if self._live.get(item.serial) is item:
            del self._live[item.serial]
            if len(self._heap) > 64 and len(self._heap) > 4 * len(self._live):
                self._compact()
            return True
        return False

    def replace(self, items: Iterable[Item]) -> None:
        """The agenda holds exactly ``items`` (in their existing order)."""
        self._live = {it.serial: it for it in items}
        self._compact()

    def _compact(self) -> None:
        self._heap = [(it.order, it) for it in self._live.values()]
        heapq.heapify(self._heap)

    def __len__(self) -> int:
        return len(self._live)

    def __bool__(self) -> bool:
        return bool(self._live)

    def __contains__(self, item: object) -> bool:
        return isinstance(item, Item) and self._live.get(item.serial) is item

    def __iter__(self) -> Iterator[Item]:
        """The items in agenda order (best first)."""
        return iter(sorted(self._live.values(), key=order_of))

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Agenda):
            return list(self) == list(other)
        if isinstance(other, list):
            return list(self) == other
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]
