"""Agenda items (paper §5.1, Figure 3): classify, decompose, integrate, detach."""

from __future__ import annotations

import heapq
from collections.abc import Callable, Iterator
from dataclasses import dataclass, fields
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


@dataclass(frozen=True, eq=False, slots=True)
class Item:
    """One agenda item, immutable: the loop changes an item (restricts its domain, lowers its
    cardinality, counts a pop in its inhibition) by making a new version with :meth:`evolve`;
    the ``serial`` stays, and is the item's identity and a monotone tie-breaker. Where the item
    sits on the agenda is the agenda's business (:class:`Agenda`), not the item's."""

    serial: int
    kind: ItemKind
    subject: int
    prop: int
    domain: ClassExpr | Individual | Individuals
    card: int
    depth: int
    cause: tuple[int, ClassExpr] | Item | None  # (individual, restriction) or another Item; None for a probe
    inhibition: int = 0
    #: (individual, restriction) of the conjunct of the cause this item answers (see
    #: Reasoner.up_to_local); its validity is checked against that conjunct only
    local: tuple[int, ClassExpr] | None = None
    #: (value, filler) the item's derivation descended to below ``local`` through nested
    #: existentials (Reasoner.up_to_routes), or None: while ``local`` is unmet, the item's
    #: validity is checked from there
    inner: tuple[int, ClassExpr] | None = None

    def evolve(self, **changes) -> Item:
        """A new version of this item (same serial) with ``changes`` (what ``dataclasses.replace``
        does, without its per-call introspection: the planner evolves an item on every pop)."""
        if not changes.keys() <= _ITEM_FIELD_SET:
            raise TypeError(f"Item has no field {sorted(changes.keys() - _ITEM_FIELD_SET)[0]!r}")
        g = changes.get
        return Item(g("serial", self.serial), g("kind", self.kind), g("subject", self.subject),
                    g("prop", self.prop), g("domain", self.domain), g("card", self.card),
                    g("depth", self.depth), g("cause", self.cause), g("inhibition", self.inhibition),
                    g("local", self.local), g("inner", self.inner))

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


_ITEM_FIELD_SET = frozenset(f.name for f in fields(Item))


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


class Agenda:
    """The agenda: items in (selection vector descending, insertion sequence) order — the best
    item first, FIFO among equals (paper §5.3). A binary heap with lazy deletion, and the items
    present by serial: push, pop and discard in O(log n).

    An item's ``order`` — ``(Desc(vector), insertion sequence)`` — is given when it is pushed
    (:meth:`Planner.insert`); an item pushed again (deferred, restricted) gets a new order and its
    old heap entry is skipped. :meth:`swap` puts a new version of an item (:meth:`Item.evolve`)
    in the old one's place."""

    __slots__ = ("_heap", "_live", "_tick")

    def __init__(self) -> None:
        #: (order, tick, item); the tick is unique, so two entries are never compared by item
        self._heap: list[tuple[tuple, int, Item]] = []
        #: serial -> the item's current heap entry
        self._live: dict[int, tuple[tuple, int, Item]] = {}
        self._tick = 0

    def push(self, item: Item, order: tuple) -> None:
        self._tick += 1
        entry = (order, self._tick, item)
        self._live[item.serial] = entry
        heapq.heappush(self._heap, entry)

    def swap(self, new: Item) -> None:
        """Put ``new`` in the place of the item of its serial, which must be on the agenda."""
        self.push(new, self._live[new.serial][0])

    def order(self, item: Item) -> tuple:
        """Where an item on the agenda sits (its order when pushed)."""
        return self._live[item.serial][0]

    def current(self, serial: int) -> Item | None:
        """The version of the item with this serial on the agenda, or None."""
        entry = self._live.get(serial)
        return None if entry is None else entry[2]

    def pop(self) -> Item:
        """The best item, removed. Raises IndexError on an empty agenda."""
        heap, live = self._heap, self._live
        while heap:
            entry = heapq.heappop(heap)
            serial = entry[2].serial
            if live.get(serial) is entry:
                del live[serial]
                return entry[2]
        raise IndexError("pop from an empty agenda")

    def discard(self, item: Item) -> bool:
        """Remove the item (any version of it) if it is on the agenda; whether it was."""
        if self._live.pop(item.serial, None) is None:
            return False
        if len(self._heap) > 64 and len(self._heap) > 4 * len(self._live):
            self._compact()
        return True

    def retain(self, keep: Callable[[Item], bool]) -> None:
        """Keep the items for which ``keep`` is true (in their order), drop the others."""
        self._live = {s: e for s, e in self._live.items() if keep(e[2])}
        self._compact()

    def _compact(self) -> None:
        self._heap = list(self._live.values())
        heapq.heapify(self._heap)

    def __len__(self) -> int:
        return len(self._live)

    def __bool__(self) -> bool:
        return bool(self._live)

    def __contains__(self, item: object) -> bool:
        if not isinstance(item, Item):
            return False
        entry = self._live.get(item.serial)
        return entry is not None and entry[2] is item

    def __iter__(self) -> Iterator[Item]:
        """The items in agenda order (best first)."""
        return (e[2] for e in sorted(self._live.values()))

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Agenda):
            return list(self) == list(other)
        if isinstance(other, list):
            return list(self) == other
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]
