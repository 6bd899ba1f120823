"""Perceptions and strategy switches checked before they change anything (issue 11).

A perception names terms of the knowledge base: parts, affordances, connections and classes.
Without a check, ``part-vanished`` of a property deletes TBox triples, ``retyped`` can turn a part
into the product class, ``connected`` can make a part a connection, and a strategy switch can name
any individual. :func:`check_event` validates, for each kind of event,

* its fields: the required ones are there, no others are, names are texts;
* the kind of each term: an *individual* (not a class, not a property) of the right sort — a part
  (an instance of MechanicalPart, AtomicPart or FixedPart), an affordance (one a part has), a
  connection (an instance of AssemblyConnection) — or a *named class* of the right sort (a part
  class, a connection class);
* that the change is consistent with the TBox: no disjointness axiom is violated by the types the
  individual has afterwards, and a class that is a sub-class of two disjoint classes is refused.

:func:`check_strategy` checks that a strategy IRI names a strategy individual. A failed check
raises :class:`PerceptionError` (a :class:`~owlassembly.errors.BeliefConflictError`: the service
answers 409, as for an unknown individual) or :class:`StrategyError` (bad input: 400, as for an
unknown strategy IRI) naming the event, the term and the rule, before anything is changed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..agenda.strategy import strategy_individuals
from ..classexpr import Named
from ..errors import BeliefConflictError, OwlAssemblyError, UnknownTermError
from ..reasoning.notation import expr_str

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

#: kind -> (required fields, optional fields); ``kind`` itself is always there
FIELDS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "part-appeared": (("part", "type"), ()),
    "part-vanished": (("part",), ()),
    "retyped": (("part", "type"), ()),
    "pose-changed": (("part", "pose"), ()),
    "connected": (("type", "affordances"), ("connection",)),
    "detached": (("connection",), ()),
}
POSE_FIELDS = ("translation", "quaternion")


class PerceptionError(BeliefConflictError):
    """A perception or strategy switch names a term of the wrong kind, or would make the beliefs
    inconsistent with the TBox; nothing was changed."""


class StrategyError(OwlAssemblyError, ValueError):
    """A strategy switch names a term that is not a strategy individual (bad input: the service
    answers 400, like an unknown strategy IRI); nothing was changed."""


class _Terms:
    """What kind of term an id is, in one task's knowledge base."""

    def __init__(self, task) -> None:
        self.task, self.kb, self.m = task, task.kb, task.model
        self.tb = self.kb.tbox
        t = self.kb.terms.find_iri
        v = self.m.v
        self.part_classes = [Named(c) for c in (t(v.MechanicalPart), t(v.AtomicPart), t(v.FixedPart)) if c is not None]

    # ------------------------------------------------------------------ names
    def resolve(self, ev_kind: str, field: str, name) -> int:
        if not isinstance(name, str) or not name.strip():
            raise PerceptionError(f"{ev_kind}: '{field}' must be a non-empty IRI or prefix:name, got {name!r}")
        try:
            return self.kb.iri(name)
        except UnknownTermError as e:
            raise PerceptionError(f"{ev_kind}: {field} {name!r}: {e}") from None

    def label(self, x: int) -> str:
        return self.kb.qname(x)

    # ------------------------------------------------------------------ kinds
    def is_class(self, x: int) -> bool:
        return x in self.tb.named_classes

    def is_property(self, x: int) -> bool:
        return x in self.tb.properties or any(True for _ in self.kb.store.match(None, x, None))

    def what(self, x: int) -> str:
        """A short description of what x is, for error messages."""
        if self.is_property(x):
            return "a property"
        if self.is_class(x):
            if self.tb.is_subclass(Named(x), self.m.ASSEMBLAGE):
                return "an assemblage class"
            if self.is_connection_class(x):
                return "a connection class"
            if self.is_part_class(x):
                return "a part class"
            return "a class"
        if self.m.is_assemblage(x):
            return "an assemblage"
        if self.is_part(x):
            return "a part"
        if self.is_connection(x):
            return "a connection"
        if self.is_affordance(x):
            return "an affordance"
        kinds = [self.kb.name(c) for c in self.kb.store.objects(x, self.kb.RDF_TYPE) if self.kb.terms.is_iri(c)]
        return f"an individual of {', '.join(kinds)}" if kinds else "an untyped term"

    def _individual(self, x: int) -> bool:
        return not self.is_class(x) and not self.is_property(x)

    def is_part(self, x: int) -> bool:
        return (self._individual(x) and any(self.m.r.is_instance(x, c) for c in self.part_classes)
                and not self.m.is_assemblage(x))

    def is_connection(self, x: int) -> bool:
        return self._individual(x) and self.m.r.is_instance(x, self.m.CONNECTION)

    def is_affordance(self, x: int) -> bool:
        return self._individual(x) and self.m.part_of_affordance(x) is not None

    def is_part_class(self, c: int) -> bool:
        return (self.is_class(c) and any(self.tb.is_subclass(Named(c), pc) for pc in self.part_classes)
                and not self.tb.is_subclass(Named(c), self.m.ASSEMBLAGE)
                and not self.tb.is_subclass(Named(c), self.m.CONNECTION))

    def is_connection_class(self, c: int) -> bool:
        return self.is_class(c) and self.tb.is_subclass(Named(c), self.m.CONNECTION)

    # ------------------------------------------------------------------ TBox consistency
    def disjoint_with(self, c: int, others: list[int]) -> tuple | None:
        """A disjointness axiom (a, b) that class c violates together with the classes ``others``
        (c itself included: a class below two disjoint classes is unsatisfiable)."""
        tb = self.tb
        mine = Named(c)
        for a, b in tb.disjoint_pairs:
            for x, y in ((a, b), (b, a)):
                if tb.is_subclass(mine, x) and (tb.is_subclass(mine, y) or
                                               any(tb.is_subclass(Named(o), y) for o in others)):
                    return x, y
        return None

    def consistent(self, ev_kind: str, x_text: str, c: int, others: list[int]) -> None:
        hit = self.disjoint_with(c, others)
        if hit is not None:
            a, b = hit
            raise PerceptionError(f"{ev_kind}: {x_text} cannot be a {self.label(c)}: {self.label(c)} is a "
                                  f"{expr_str(self.kb, a)}, which is disjoint with {expr_str(self.kb, b)} "
                                  "(the change would contradict the TBox)")


def check_event(task, event) -> None:
    """Raise :class:`PerceptionError` unless ``event`` is a well-formed perception whose terms are
    of the right kind and whose change is consistent with the TBox. Changes nothing."""
    if not isinstance(event, dict):
        raise PerceptionError("a perception is a JSON object with a 'kind'")
    kind = event.get("kind")
    if kind not in FIELDS:
        return  # the executive reports an unknown kind with the list of kinds
    required, optional = FIELDS[kind]
    extra = sorted(set(event) - {"kind", *required, *optional})
    if extra:
        raise PerceptionError(f"{kind}: unknown field(s) {', '.join(map(repr, extra))}; a {kind} event has "
                              f"{', '.join(required + optional)}")
    missing = [f for f in required if event.get(f) in (None, "", [])]
    if missing:
        raise PerceptionError(f"a {kind} event needs {', '.join(map(repr, missing))} "
                              f"(fields: {', '.join(required + optional)})")
    T = _Terms(task)
    if kind in ("part-vanished", "retyped", "pose-changed"):
        part = T.resolve(kind, "part", event["part"])
        if not T.is_part(part):
            raise PerceptionError(f"{kind}: {event['part']} is {T.what(part)}, not a part; 'part' must name a part "
                                  "individual (an instance of a part class)")
    if kind in ("part-appeared", "retyped"):
        cls = T.resolve(kind, "type", event["type"])
        if not T.is_part_class(cls):
            raise PerceptionError(f"{kind} {event['part']}: type {event['type']} is {T.what(cls)}, not a part class; 'type' must "
                                  "name a named class of parts (a sub-class of MechanicalPart, AtomicPart or FixedPart)")
        T.consistent(kind, str(event["part"]), cls, [])
    if kind == "part-appeared":
        name = event["part"]
        if not isinstance(name, str):
            raise PerceptionError(f"part-appeared: 'part' must be a new IRI or name, got {name!r}")
    if kind == "pose-changed":
        pose = event["pose"]
        if not isinstance(pose, dict) or "translation" not in pose:
            raise PerceptionError("a pose-changed event needs 'pose': {translation, quaternion}")
        extra = sorted(set(pose) - set(POSE_FIELDS))
        if extra:
            raise PerceptionError(f"pose-changed: unknown pose field(s) {', '.join(map(repr, extra))}; a pose has "
                                  "translation [x, y, z] and quaternion [x, y, z, w]")
        _numbers("pose-changed: translation", pose["translation"], 3)
        if pose.get("quaternion") is not None:
            _numbers("pose-changed: quaternion", pose["quaternion"], 4)
    if kind == "detached":
        c = T.resolve(kind, "connection", event["connection"])
        if not T.is_connection(c):
            raise PerceptionError(f"detached: {event['connection']} is {T.what(c)}, not a connection; 'connection' "
                                  "must name a connection individual")
    if kind == "connected":
        cls = T.resolve(kind, "type", event["type"])
        if not T.is_connection_class(cls):
            raise PerceptionError(f"connected: type {event['type']} is {T.what(cls)}, not a connection class; "
                                  "'type' must name a sub-class of AssemblyConnection")
        T.consistent(kind, "the connection", cls, [])
        affs = event["affordances"]
        if not isinstance(affs, list) or not all(isinstance(a, str) for a in affs):
            raise PerceptionError("connected: 'affordances' must be a list of affordance IRIs")
        ids = []
        for a in affs:
            x = T.resolve(kind, "affordance", a)
            if not T.is_affordance(x):
                raise PerceptionError(f"connected: {a} is {T.what(x)}, not an affordance; 'affordances' must name "
                                      "affordances of parts")
            ids.append(x)
        if len(set(ids)) != len(ids):
            raise PerceptionError("connected: an affordance is listed twice")
        name = event.get("connection")
        if name is not None:
            if not isinstance(name, str) or not name.strip():
                raise PerceptionError(f"connected: 'connection' must be an IRI, got {name!r}")
            try:
                known: int | None = task.kb.iri(name)
            except UnknownTermError:
                known = None  # a new connection individual
            if known is not None:
                if not T.is_connection(known):
                    raise PerceptionError(f"connected: connection {name} is {T.what(known)}, not a connection; "
                                          "name a new IRI or an existing connection")
                T.consistent(kind, name, cls, [t for t in task.kb.store.objects(known, task.kb.RDF_TYPE)
                                               if t in T.tb.named_classes])


def _numbers(what: str, xs, n: int) -> None:
    import math
    if (not isinstance(xs, (list, tuple)) or len(xs) != n
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in xs)):
        raise PerceptionError(f"{what} must be {n} finite numbers, got {xs!r}"[:300])


def check_strategy(kb: KnowledgeBase, iri) -> None:
    """Raise :class:`PerceptionError` unless ``iri`` names a strategy individual (of
    ``oag:Strategy`` or ``pl:AgendaStrategy``)."""

    if not isinstance(iri, str) or not iri.strip():
        raise StrategyError(f"strategy: the IRI must be a non-empty text, got {iri!r}")
    sid = kb.iri(iri)  # UnknownTermError names it
    known = strategy_individuals(kb)
    if sid not in known:
        names = ", ".join(kb.qname(s) for s in known) or "none"
        raise StrategyError(f"strategy: {iri} is not a strategy individual (an instance of oag:Strategy or "
                              f"pl:AgendaStrategy); the strategies loaded: {names}")


__all__ = ["FIELDS", "PerceptionError", "StrategyError", "check_event", "check_strategy"]
