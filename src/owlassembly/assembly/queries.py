"""The belief-state queries of the paper (§3, §7), as functions returning data.

* parts contained in an assemblage, directly or through its sub-assemblages: :func:`parts`;
* parts (possibly indirectly) connected to a part: :func:`connected_parts`;
* the transform between two connected parts: :func:`part_transform`;
* the assembly affordances used in an assemblage: :func:`used_affordances`;
* incomplete sub-assemblages of an assemblage: :func:`incomplete_subassemblages`;
* why an assemblage is incomplete: :func:`why_incomplete`;
* whether and how a part can be grasped for a connection: :func:`grasp_options`.

Individuals are term ids of the knowledge base (as everywhere in :mod:`owlassembly.assembly`);
every answer has ``to_json(kb)`` (IRIs as full strings) and ``lines(kb)`` (short names).

*Which* connections count as made is the belief state's business: an assemblage is established
when the knowledge base says so (``assemblageEstablished true``) or when it is in the
``established`` set passed in — e.g. the assemblages of the plan's actions, for the state after
executing the plan (see :func:`final_state_established`), or those of the actions before a given
one, for the state in which that action is executed (:func:`state_before`).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..belief.pose import Pose
from ..classexpr import Named, inv
from ..errors import OwlAssemblyError
from ..reasoning.notation import explanation_str, expr_json, expr_str
from .actions import ActionPlanner, AssembleAction, Grasp
from .model import AssemblyModel

if TYPE_CHECKING:
    from ..kb import KnowledgeBase


class QueryError(OwlAssemblyError, ValueError):
    """A query that has no answer in this belief state (e.g. the parts are not connected)."""


def _planner(model: AssemblyModel, established: Iterable[int] = ()) -> ActionPlanner:
    ap = ActionPlanner(model)
    ap.established = set(established)
    return ap


def _sorted(kb: KnowledgeBase, xs: Iterable[int]) -> list[int]:
    return sorted(dict.fromkeys(xs), key=kb.text)


def _type_of(model: AssemblyModel, x: int) -> int | None:
    ts = [t for t in model.r.most_specific_types(x) if type(t) is Named]
    return ts[0].id if ts else None


# ======================================================================================
# the belief state a query runs against
# ======================================================================================
def final_state_established(actions: Iterable[AssembleAction]) -> frozenset[int]:
    """The assemblages that are established once every action has been executed."""
    return frozenset(a.assemblage for a in actions)


def state_before(actions: list[AssembleAction], connection: int) -> tuple[frozenset[int], AssembleAction | None]:
    """The assemblages established when the action making ``connection`` starts, and that action
    (``(all, None)`` when no action makes it)."""
    for i, a in enumerate(actions):
        if a.connection == connection:
            return frozenset(x.assemblage for x in actions[:i]), a
    return final_state_established(actions), None


# ======================================================================================
# parts
# ======================================================================================
@dataclass(frozen=True)
class PartsAnswer:
    assemblage: int
    recursive: bool
    parts: tuple[int, ...]

    def to_json(self, kb: KnowledgeBase) -> dict:
        return {"query": "parts", "assemblage": kb.text(self.assemblage), "recursive": self.recursive,
                "parts": [kb.text(p) for p in self.parts]}

    def lines(self, kb: KnowledgeBase) -> list[str]:
        how = "directly or through its sub-assemblages" if self.recursive else "directly"
        head = f"{kb.name(self.assemblage)} contains {len(self.parts)} part(s) {how}"
        return [head + (":" if self.parts else "")] + [f"  {kb.name(p)}" for p in self.parts]


def parts(model: AssemblyModel, assemblage: int, recursive: bool = False) -> PartsAnswer:
    """Parts of an assemblage (those with an affordance its connection consumes); with
    ``recursive`` also the parts of all its sub-assemblages."""
    if not model.is_assemblage(assemblage):
        raise QueryError(f"{model.kb.name(assemblage)} is not an assemblage")
    ps = model.all_parts(assemblage) if recursive else model.parts(assemblage)
    return PartsAnswer(assemblage, recursive, tuple(ps))


# ======================================================================================
# connected parts
# ======================================================================================
@dataclass(frozen=True)
class ConnectedAnswer:
    part: int
    through_fixtures: bool
    parts: tuple[int, ...]
    connections: tuple[int, ...]    # the established connections that were followed

    def to_json(self, kb: KnowledgeBase) -> dict:
        return {"query": "connected", "part": kb.text(self.part), "through_fixtures": self.through_fixtures,
                "parts": [kb.text(p) for p in self.parts], "connections": [kb.text(c) for c in self.connections]}

    def lines(self, kb: KnowledgeBase) -> list[str]:
        how = " (also through fixtures)" if self.through_fixtures else ""
        if not self.parts:
            return [f"{kb.name(self.part)} is connected to no other part{how}"]
        return ([f"{kb.name(self.part)} is connected to {len(self.parts)} part(s){how}:"]
                + [f"  {kb.name(p)}" for p in self.parts]
                + ["through " + ", ".join(kb.name(c) for c in self.connections)])


def connected_parts(model: AssemblyModel, part: int, *, through_fixtures: bool = False,
                    established: Iterable[int] = ()) -> ConnectedAnswer:
    """Parts connected to ``part``, directly or indirectly, through established connections.

    Fixtures (holders) are neither followed nor reported unless ``through_fixtures``: two parts
    that sit on the same holder are not connected to each other.
    """
    ap = _planner(model, established)
    seen: dict[int, None] = {part: None}
    conns: dict[int, None] = {}
    todo = [part]
    while todo:
        p = todo.pop(0)
        if p != part and model.is_fixed_part(p) and not through_fixtures:
            continue
        for c in ap.established_connections_of(p):
            qs = model.connection_parts(c)
            if not through_fixtures and any(model.is_fixed_part(q) for q in qs if q != p) \
                    and all(model.is_fixed_part(q) for q in qs if q != p):
                continue  # a holder connection
            conns[c] = None
            for q in qs:
                if q in seen or (model.is_fixed_part(q) and not through_fixtures):
                    continue
                seen[q] = None
                todo.append(q)
    kb = model.kb
    return ConnectedAnswer(part, through_fixtures, tuple(_sorted(kb, (q for q in seen if q != part))),
                           tuple(_sorted(kb, conns)))


# ======================================================================================
# transforms
# ======================================================================================
@dataclass(frozen=True)
class TransformHop:
    """``connection`` places ``placed`` at ``pose`` relative to ``reference`` (``T_reference_placed``)."""

    connection: int
    reference: int
    placed: int
    pose: Pose


@dataclass(frozen=True)
class TransformAnswer:
    """``pose`` is ``T_a_b``: the pose of ``b`` in the frame of ``a``."""

    a: int
    b: int
    pose: Pose
    path: tuple[TransformHop, ...]
    source: str = "connections"     # or "belief frames": no chain of connection transforms exists

    def to_json(self, kb: KnowledgeBase) -> dict:
        return {"query": "transform", "from": kb.text(self.a), "to": kb.text(self.b), "source": self.source,
                "translation": list(self.pose.translation), "quaternion_xyzw": list(self.pose.quaternion),
                "path": [{"connection": kb.text(h.connection), "reference": kb.text(h.reference),
                          "placed": kb.text(h.placed), "translation": list(h.pose.translation),
                          "quaternion_xyzw": list(h.pose.quaternion)} for h in self.path]}

    def lines(self, kb: KnowledgeBase) -> list[str]:
        t, q = self.pose.translation, self.pose.quaternion
        out = [f"pose of {kb.name(self.b)} in the frame of {kb.name(self.a)}:",
               "  translation " + " ".join(f"{v:.6g}" for v in t),
               "  quaternion  " + " ".join(f"{v:.6g}" for v in q) + "  (x y z w)"]
        if self.source != "connections":
            out.append(f"from the {self.source} (the connection transforms give no chain between them)")
            return out
        out.append("from the connection transforms:")
        for h in self.path:
            out.append(f"  {kb.name(h.connection)}: {kb.name(h.placed)} relative to {kb.name(h.reference)} "
                       f"at {' '.join(f'{v:.6g}' for v in h.pose.translation)} / "
                       f"{' '.join(f'{v:.6g}' for v in h.pose.quaternion)}")
        return out


def connection_hop(model: AssemblyModel, c: int, mobile: int | None = None,
                   planner: ActionPlanner | None = None) -> TransformHop | None:
    """The relative pose connection ``c`` prescribes: its transform places one part (the part that
    is moved, ``mobile`` when known) relative to the connection's reference part. ``None`` if the
    connection has no transform or the placed part cannot be determined."""
    ap = planner or ActionPlanner(model)
    ps = model.connection_parts(c)
    ref, tr = ap.connection_transform(c, ps, mobile if mobile is not None else -1)
    if tr is None or ref is None:
        return None
    if mobile is None or mobile == ref:
        others = [p for p in ps if p != ref]
        movable = [p for p in others if not model.is_fixed_part(p)]
        if len(others) == 1:
            mobile = others[0]
        elif len(movable) == 1:
            mobile = movable[0]
        else:
            users = model.assemblages_using(c)
            try:
                mobile = ap.choose_mobile(users[0], c, ps).part if users else None
            except OwlAssemblyError:
                mobile = None
            if mobile == ref:
                mobile = None
    if mobile is None:
        return None
    return TransformHop(c, ref, mobile, Pose(tr[0], tr[1]))


def part_transform(model: AssemblyModel, a: int, b: int, *, established: Iterable[int] = (),
                   actions: Iterable[AssembleAction] = (), through_fixtures: bool = False,
                   beliefs=None) -> TransformAnswer:
    """``T_a_b`` for two (possibly indirectly) connected parts, composed from the transforms of the
    connections on a path between them (each relative to its connection's reference part).

    ``actions`` tell which part each planned connection moves (for connections of more than two
    parts); their assemblages count as established unless ``established`` is given. A connection
    of several parts only places its moved part relative to its reference part; when that leaves
    no chain between ``a`` and ``b``, the transform is read from ``beliefs`` (an
    :class:`~owlassembly.assembly.beliefs.AssemblyBeliefs` in the same state) if given.
    """
    kb = model.kb
    actions = list(actions)
    est = set(established) if established else set(final_state_established(actions))
    conn = connected_parts(model, a, through_fixtures=through_fixtures, established=est)
    if a == b:
        return TransformAnswer(a, b, Pose.identity(), ())
    if b not in conn.parts:
        raise QueryError(f"{kb.name(a)} and {kb.name(b)} are not connected (through established connections"
                         + ("" if through_fixtures else ", not counting fixtures") + ")")
    ap = _planner(model, est)
    mobile_of = {x.connection: x.mobile for x in actions}
    # adjacency: part -> [(other part, T_part_other, hop)]
    adj: dict[int, list[tuple[int, Pose, TransformHop]]] = {}
    for c in conn.connections:
        hop = connection_hop(model, c, mobile_of.get(c), ap)
        if hop is None:
            continue
        adj.setdefault(hop.reference, []).append((hop.placed, hop.pose, hop))
        adj.setdefault(hop.placed, []).append((hop.reference, hop.pose.inverse(), hop))
    # breadth-first: the shortest chain of connections, ties broken by IRI
    prev: dict[int, tuple[int, Pose, TransformHop] | None] = {a: None}
    todo = [a]
    while todo and b not in prev:
        p = todo.pop(0)
        for q, t, hop in sorted(adj.get(p, []), key=lambda e: (kb.text(e[0]), kb.text(e[2].connection))):
            if q not in prev:
                prev[q] = (p, t, hop)
                todo.append(q)
    if b not in prev and beliefs is not None:
        fa, fb = beliefs.frame(a), beliefs.frame(b)
        if fa in beliefs.frames and fb in beliefs.frames:
            return TransformAnswer(a, b, beliefs.frames.transform(fa, fb), (), "belief frames")
    if b not in prev:
        raise QueryError(f"{kb.name(a)} and {kb.name(b)} are connected, but their connections give no "
                         "chain of transforms between them")
    chain: list[tuple[Pose, TransformHop]] = []
    x = b
    while prev[x] is not None:
        p, t, hop = prev[x]  # type: ignore[misc]
        chain.append((t, hop))
        x = p
    chain.reverse()
    pose = Pose.identity()
    for t, _hop in chain:
        pose = pose @ t
    return TransformAnswer(a, b, pose, tuple(h for _t, h in chain))


# ======================================================================================
# affordances used
# ======================================================================================
@dataclass(frozen=True)
class UsedAffordance:
    affordance: int
    affordance_type: int | None
    part: int | None
    connection: int
    assemblage: int


@dataclass(frozen=True)
class AffordancesAnswer:
    assemblage: int
    recursive: bool
    affordances: tuple[UsedAffordance, ...]

    def to_json(self, kb: KnowledgeBase) -> dict:
        def t(x):
            return kb.text(x) if x is not None else None
        return {"query": "affordances", "assemblage": kb.text(self.assemblage), "recursive": self.recursive,
                "affordances": [{"affordance": kb.text(u.affordance), "type": t(u.affordance_type),
                                 "part": t(u.part), "connection": kb.text(u.connection),
                                 "assemblage": kb.text(u.assemblage)} for u in self.affordances]}

    def lines(self, kb: KnowledgeBase) -> list[str]:
        if not self.affordances:
            return [f"{kb.name(self.assemblage)} uses no assembly affordance (no connection yet)"]
        out = [f"assembly affordances used in {kb.name(self.assemblage)}:"]
        for u in self.affordances:
            ty = f" ({kb.name(u.affordance_type)})" if u.affordance_type is not None else ""
            part = kb.name(u.part) if u.part is not None else "no part"
            where = f" [{kb.name(u.connection)}]" if self.recursive else ""
            out.append(f"  {kb.name(u.affordance)}{ty} of {part}{where}")
        return out


def used_affordances(model: AssemblyModel, assemblage: int, recursive: bool = False) -> AffordancesAnswer:
    """The assembly affordances the assemblage's connection consumes, each with its part (with
    ``recursive``, also those of its sub-assemblages)."""
    if not model.is_assemblage(assemblage):
        raise QueryError(f"{model.kb.name(assemblage)} is not an assemblage")
    out: list[UsedAffordance] = []
    todo, seen = [assemblage], set()
    while todo:
        x = todo.pop(0)
        if x in seen:
            continue
        seen.add(x)
        c = model.connection(x)
        if c is not None:
            for aff in model.consumed(c):
                out.append(UsedAffordance(aff, _type_of(model, aff), model.part_of_affordance(aff), c, x))
        if recursive:
            todo.extend(model.subassemblages(x))
    return AffordancesAnswer(assemblage, recursive, tuple(out))


# ======================================================================================
# incomplete sub-assemblages
# ======================================================================================
@dataclass(frozen=True)
class IncompleteAssemblage:
    assemblage: int
    parent: int | None           # the assemblage it was reached from (None: the queried one)
    depth: int
    underspecified: bool         # its own restrictions are unsatisfied (else only a sub-assemblage is)


@dataclass(frozen=True)
class IncompleteAnswer:
    assemblage: int
    specified: bool
    incomplete: tuple[IncompleteAssemblage, ...]

    def to_json(self, kb: KnowledgeBase) -> dict:
        return {"query": "incomplete", "assemblage": kb.text(self.assemblage), "specified": self.specified,
                "incomplete": [{"assemblage": kb.text(i.assemblage), "depth": i.depth,
                                "parent": kb.text(i.parent) if i.parent is not None else None,
                                "underspecified": i.underspecified} for i in self.incomplete]}

    def lines(self, kb: KnowledgeBase) -> list[str]:
        if not self.incomplete:
            return [f"{kb.name(self.assemblage)} is fully specified: no incomplete sub-assemblage"]
        out = [f"incomplete assemblages in {kb.name(self.assemblage)}:"]
        for i in self.incomplete:
            why = "underspecified" if i.underspecified else "has an incomplete sub-assemblage"
            out.append("  " + "  " * i.depth + f"{kb.name(i.assemblage)} ({why})")
        return out


def incomplete_subassemblages(model: AssemblyModel, assemblage: int, include_self: bool = True) -> IncompleteAnswer:
    """The assemblage and its sub-assemblages, recursively, that are not fully specified (the
    queried assemblage itself is listed first when it is incomplete and ``include_self``)."""
    if not model.is_assemblage(assemblage):
        raise QueryError(f"{model.kb.name(assemblage)} is not an assemblage")
    out: list[IncompleteAssemblage] = []
    todo: list[tuple[int, int | None, int]] = [(assemblage, None, 0)]
    seen: set[int] = set()
    while todo:
        x, parent, depth = todo.pop(0)
        if x in seen:
            continue
        seen.add(x)
        if (x != assemblage or include_self) and not model.specified(x):
            out.append(IncompleteAssemblage(x, parent, depth, model.underspecified(x)))
        todo.extend((b, x, depth + 1) for b in model.subassemblages(x))
    return IncompleteAnswer(assemblage, model.specified(assemblage), tuple(out))


# ======================================================================================
# why incomplete
# ======================================================================================
@dataclass(frozen=True)
class UnsatisfiedReason:
    assemblage: int
    individual: int               # the assemblage or its connection
    restriction: object
    specializable: bool
    statements: tuple[object, ...]  # satisfied-up-to statements (paper §4.3)


@dataclass(frozen=True)
class WhyAnswer:
    assemblage: int
    specified: bool
    reasons: tuple[UnsatisfiedReason, ...]

    def to_json(self, kb: KnowledgeBase) -> dict:
        return {"query": "why", "assemblage": kb.text(self.assemblage), "specified": self.specified,
                "reasons": [{"assemblage": kb.text(r.assemblage), "individual": kb.text(r.individual),
                             "restriction": expr_json(kb, r.restriction), "text": expr_str(kb, r.restriction),
                             "specializable": r.specializable,
                             "statements": [explanation_str(kb, s) for s in r.statements]} for r in self.reasons]}

    def lines(self, kb: KnowledgeBase) -> list[str]:
        if self.specified:
            return [f"{kb.name(self.assemblage)} is fully specified"]
        out = [f"{kb.name(self.assemblage)} is incomplete:"]
        for r in self.reasons:
            head = f"  {kb.name(r.individual)} does not satisfy {expr_str(kb, r.restriction)}"
            if r.assemblage != self.assemblage:
                head += f"  (in sub-assemblage {kb.name(r.assemblage)})"
            if not r.specializable:
                out.append(head + ": no assertion can satisfy it from this state")
                continue
            out.append(head + ", because of:")
            out.extend(f"    {explanation_str(kb, s)}" for s in r.statements)
        return out


def why_incomplete(model: AssemblyModel, assemblage: int, recursive: bool = True) -> WhyAnswer:
    """Each restriction that keeps the assemblage (or, with ``recursive``, one of its
    sub-assemblages) from being specified, with the satisfied-up-to statements that say what is
    missing (paper §4.3)."""
    inc = incomplete_subassemblages(model, assemblage)
    out: list[UnsatisfiedReason] = []
    for i in inc.incomplete:
        if i.assemblage != assemblage and not recursive:
            continue
        for x, res in model.unsatisfied(i.assemblage):
            ups = model.r.up_to(x, res)
            out.append(UnsatisfiedReason(i.assemblage, x, res, bool(ups) or model.r.specializable(x, res), tuple(ups)))
    return WhyAnswer(assemblage, inc.specified, tuple(out))


# ======================================================================================
# grasps
# ======================================================================================
@dataclass(frozen=True)
class RejectedGrasp:
    affordance: int
    owner: int           # the part that has the grasping affordance
    reason: str


@dataclass(frozen=True)
class GraspAnswer:
    part: int
    connection: int
    grasps: tuple[Grasp, ...]            # best first (the one the action planner would use)
    rejected: tuple[RejectedGrasp, ...]
    fixture_links: tuple[tuple[int, int], ...]   # (connection, fixture) to release before moving

    @property
    def possible(self) -> bool:
        return bool(self.grasps)

    def to_json(self, kb: KnowledgeBase) -> dict:
        def t(x):
            return kb.text(x) if x is not None else None
        return {"query": "grasp", "part": kb.text(self.part), "connection": kb.text(self.connection),
                "possible": self.possible,
                "grasps": [{"affordance": kb.text(g.affordance), "specification": t(g.specification),
                            "via": t(g.via)} for g in self.grasps],
                "rejected": [{"affordance": kb.text(r.affordance), "part": kb.text(r.owner), "reason": r.reason}
                             for r in self.rejected],
                "release_from_fixtures": [{"connection": kb.text(c), "fixture": kb.text(f)}
                                          for c, f in self.fixture_links]}

    def lines(self, kb: KnowledgeBase) -> list[str]:
        p, c = kb.name(self.part), kb.name(self.connection)
        if self.possible:
            out = [f"{p} can be grasped for {c}:"]
            for g in self.grasps:
                s = f"  through {kb.name(g.affordance)}"
                if g.via is not None:
                    s += f" of the connected part {kb.name(g.via)}"
                if g.specification is not None:
                    s += f" with grasp {kb.name(g.specification)}"
                out.append(s)
            for cc, f in self.fixture_links:
                out.append(f"  first release it from {kb.name(f)} ({kb.name(cc)})")
        else:
            out = [f"{p} cannot be grasped for {c}"]
        for r in self.rejected:
            out.append(f"  not {kb.name(r.affordance)} of {kb.name(r.owner)}: {r.reason}")
        return out


def grasp_options(model: AssemblyModel, part: int, connection: int, *,
                  established: Iterable[int] = ()) -> GraspAnswer:
    """How ``part`` can be grasped to make ``connection``: through an unblocked grasping affordance
    of the part, or of a part rigidly connected to it, that the connection does not consume
    (the action planner's rule, paper §6); every other grasping affordance with the reason it
    cannot be used."""
    kb = model.kb
    ap = _planner(model, established)
    consumed = set(model.consumed(connection))
    grasps = tuple(ap.possible_grasps(part, connection)) if not model.is_fixed_part(part) else ()
    usable = {g.affordance for g in grasps}
    rejected: list[RejectedGrasp] = []
    owners = ap.linked_parts(part) if not model.is_fixed_part(part) else [part]
    for p in owners:
        for aff in model.r.values(p, model.hasAffordance):
            if aff in usable or not model.r.is_instance(aff, model.GRASP_AFF):
                continue
            if model.is_fixed_part(part):
                reason = "the part is a fixture"
            elif aff in consumed:
                reason = f"consumed by {kb.name(connection)} itself"
            else:
                blockers = [c for c in model.r.values(aff, inv(model.blocks)) if ap.conn_established(c)]
                reason = ("blocked by " + ", ".join(kb.name(c) for c in _sorted(kb, blockers))) if blockers \
                    else "not usable"
            rejected.append(RejectedGrasp(aff, p, reason))
    links = tuple(ap.fixture_links(part)) if grasps else ()
    return GraspAnswer(part, connection, grasps, tuple(rejected), links)


def resolve_connection(model: AssemblyModel, part: int, x: int) -> int:
    """A connection individual from ``x``: a connection, an assemblage (its connection), or a
    connection class (the connection of that class that consumes an affordance of ``part``)."""
    kb = model.kb
    if model.r.is_instance(x, model.CONNECTION):
        return x
    if model.is_assemblage(x):
        c = model.connection(x)
        if c is None:
            raise QueryError(f"assemblage {kb.name(x)} has no connection yet")
        return c
    if x in kb.tbox.named_classes:
        cands = [c for c in model.r.instances_of(Named(x))
                 if part in model.connection_parts(c) or not model.connection_parts(c)]
        with_part = [c for c in cands if part in model.connection_parts(c)]
        pick = with_part or cands
        if len(pick) == 1:
            return pick[0]
        if not pick:
            raise QueryError(f"no connection of type {kb.name(x)} involves {kb.name(part)} "
                             "(plan first with --plan?)")
        raise QueryError(f"several connections of type {kb.name(x)} involve {kb.name(part)}: "
                         + ", ".join(kb.name(c) for c in _sorted(kb, pick)))
    raise QueryError(f"{kb.name(x)} is neither a connection, an assemblage nor a connection class")


__all__ = [
    "AffordancesAnswer", "ConnectedAnswer", "GraspAnswer", "IncompleteAnswer", "IncompleteAssemblage",
    "PartsAnswer", "QueryError", "RejectedGrasp", "TransformAnswer", "TransformHop", "UnsatisfiedReason",
    "UsedAffordance", "WhyAnswer", "connected_parts", "connection_hop", "final_state_established",
    "grasp_options", "incomplete_subassemblages", "part_transform", "parts", "resolve_connection",
    "state_before", "used_affordances", "why_incomplete",
]
