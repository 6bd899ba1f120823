"""Frozen OWL class expressions, normalized when built (And/Or flattened and de-duplicated).

Properties are ints: a named property is its term id ``p >= 0``; its inverse is ``~p`` (negative).
Member order is kept as written (it decides agenda order), duplicates are dropped.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    from typing_extensions import TypeIs

INF = None  # an unbounded max cardinality


def _cached_hash(self) -> int:
    """Expressions nest deeply and are dictionary keys everywhere in the reasoner: hash once."""
    h = self._h
    if h is None:
        h = hash((type(self).__name__, *(getattr(self, f) for f in self.__match_args__)))
        object.__setattr__(self, "_h", h)
    return h


def inv(p: int) -> int:
    """The inverse of a property reference (an involution: inv(inv(p)) == p)."""
    return ~p


class Named(NamedTuple):
    """A named class (its term id). A tuple, so that hashing and comparing it — the reasoner does
    so hundreds of times per planning step — runs in C; hash and repr are the same as a frozen
    dataclass's would be (``hash((id,))``, ``Named(id=5)``)."""

    id: int


@dataclass(frozen=True, slots=True)
class And:
    members: tuple[ClassExpr, ...]
    _h: int | None = field(default=None, init=False, repr=False, compare=False)
    __hash__ = _cached_hash

    def __post_init__(self) -> None:
        if not self.members:
            raise ValueError("an intersection needs at least one member")


@dataclass(frozen=True, slots=True)
class Or:
    members: tuple[ClassExpr, ...]
    _h: int | None = field(default=None, init=False, repr=False, compare=False)
    __hash__ = _cached_hash

    def __post_init__(self) -> None:
        if not self.members:
            raise ValueError("a union needs at least one member")


@dataclass(frozen=True, slots=True)
class Not:
    arg: ClassExpr
    _h: int | None = field(default=None, init=False, repr=False, compare=False)
    __hash__ = _cached_hash


@dataclass(frozen=True, slots=True)
class OneOf:
    items: tuple[int, ...]
    _h: int | None = field(default=None, init=False, repr=False, compare=False)
    __hash__ = _cached_hash


# The restrictions are tuples too (hashed and compared in C, thousands of times per planning
# step); the last field is a tag that tells the kinds apart (a Some and an Only on the same
# property and filler are different tuples). Their fillers are small or cache their own hash.
def _restriction_repr(self: Some | Only | Value | Card) -> str:
    return f"{type(self).__name__}(" + ", ".join(f"{f}={getattr(self, f)!r}" for f in self._fields[:-1]) + ")"


class Some(NamedTuple):
    prop: int
    filler: ClassExpr
    tag: int = 1

    def __repr__(self) -> str:
        return _restriction_repr(self)


class Only(NamedTuple):
    prop: int
    filler: ClassExpr
    tag: int = 2

    def __repr__(self) -> str:
        return _restriction_repr(self)


class Value(NamedTuple):
    prop: int
    value: int
    tag: int = 3

    def __repr__(self) -> str:
        return _restriction_repr(self)


class _Card(NamedTuple):
    prop: int
    min: int
    max: int | None
    filler: ClassExpr
    qualified_minmax: bool = False
    tag: int = 4


class Card(_Card):
    """min/max/exact cardinality. ``max is None`` means unbounded.

    ``qualified_minmax`` marks owl:min/maxQualifiedCardinality, which the reference reasoner ignores.
    """

    __slots__ = ()
    __repr__ = _restriction_repr

    def __new__(cls, prop: int, min: int, max: int | None, filler: ClassExpr,
                qualified_minmax: bool = False) -> Card:
        if min < 0 or (max is not None and max < 0):
            raise ValueError("cardinalities are non-negative")
        return super().__new__(cls, prop, min, max, filler, qualified_minmax)

    def __getnewargs__(self) -> tuple:  # pickling: the fields without the tag
        return tuple(self[:5])


Restriction = Some | Only | Value | Card
ClassExpr = Named | And | Or | Not | OneOf | Some | Only | Value | Card
RESTRICTIONS = (Some, Only, Value, Card)


def _flatten(kind, members):
    out: list = []
    seen: set = set()
    for m in members:
        sub = m.members if type(m) is kind else (m,)
        for x in sub:
            if x not in seen:
                seen.add(x)
                out.append(x)
    return tuple(out)


def and_of(*members) -> ClassExpr:
    ms = _flatten(And, members)
    return ms[0] if len(ms) == 1 else And(ms)


def or_of(*members) -> ClassExpr:
    ms = _flatten(Or, members)
    return ms[0] if len(ms) == 1 else Or(ms)


def is_restriction(e: object) -> TypeIs[Restriction]:
    return type(e) in RESTRICTIONS


def restriction_filler(e):
    """The class a restriction qualifies (Thing is returned as None)."""
    t = type(e)
    if t is Some or t is Only or t is Card:
        return e.filler
    return None
