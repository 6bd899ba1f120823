"""Specification knowledge (paper §5.2, Figure 5): methods that compute the value for an agenda
item, further restrict its candidates, or defer it. A strategy's perform patterns map item patterns
to method names; methods are looked up in a registry, so applications add their own (e.g. "the
reachable part nearest to the gripper")."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..errors import PlanningError


@dataclass(frozen=True)
class Pick:
    """Use this individual as the value."""

    individual: int


@dataclass(frozen=True)
class Restrict:
    """Replace the item's domain by a more specific class expression (and keep looking)."""

    domain: object


@dataclass(frozen=True)
class Defer:
    """Not now: the item is inhibited and re-sorted (e.g. no candidate is reachable yet)."""

    reason: str


Decision = Pick | Restrict | Defer | None
#: method(planner, item, property, domain, taken) -> Decision; None means "no opinion"
SpecificationMethod = Callable[..., Decision]


def just_do_it(planner, item, prop, domain, taken) -> Decision:
    """The default: no restriction; the planner takes the first consistent value (reference §2.8)."""
    return None


SPECIFICATION_METHODS: dict[str, SpecificationMethod] = {
    "JustDoIt": just_do_it,                   # the project's oag:JustDoIt
    "AgendaPerform_JustDoIt": just_do_it,     # KnowRob's pl:AgendaPerform_JustDoIt
}


def register_specification_method(name: str, fn: SpecificationMethod) -> None:
    """Make a method available to strategies under ``name`` (the local name of its individual)."""
    if not callable(fn):
        raise TypeError("a specification method must be callable")
    SPECIFICATION_METHODS[name] = fn


def resolve(name: str) -> SpecificationMethod:
    fn = SPECIFICATION_METHODS.get(name)
    if fn is None:
        raise PlanningError(f"unknown specification method {name!r}; known: {', '.join(sorted(SPECIFICATION_METHODS))}"
                            " (register one with owlassembly.agenda.register_specification_method)")
    return fn
