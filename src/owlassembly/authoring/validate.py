"""Semantic checks of a product model, and the derived facts the compiler needs.

The checks reject models that the planner could not satisfy or that repeat KnowRob's data
defects (reference report §6.2): undefined references, consumed affordances that no part offers,
grasp affordances without a grasp specification, requires-links between assemblages that share no
part (unsatisfiable ``linksAssemblage some X``), requires-cycles, ambiguous reference parts, and
scene individuals that do not fit their types.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .. import limits
from .schema import Model, PartRef, Where, unknown


@dataclass(frozen=True)
class Slot:
    """A part of a connection: the part type that offers the consumed affordances, and how many."""

    part: str
    count: int


@dataclass
class SceneAffordance:
    name: str
    affordance: str
    part: str


class Index:
    """Derived facts about a model: ancestry of part and affordance types, offers, connection slots."""

    def __init__(self, model: Model) -> None:
        self.m = model
        self._part_anc: dict[str, list[str]] = {}
        self._aff_anc: dict[str, list[str]] = {}
        self._consumed: dict[str, list[tuple[str, SceneAffordance]]] = {}
        self._declaring: dict[str, list[str]] | None = None
        self._offers: dict[str, list[tuple[str, int]]] = {}

    # -- parts --------------------------------------------------------------------------------
    def part_ancestors(self, p: str) -> list[str]:
        """p and its user-defined ancestors, nearest first (parents in the order written)."""
        if p not in self._part_anc:
            out, todo = [], [p]
            while todo:
                x = todo.pop(0)
                if x in out or x not in self.m.parts:
                    continue
                out.append(x)
                todo.extend(self.m.parts[x].parents)
            self._part_anc[p] = out
        return self._part_anc[p]

    def roots(self, p: str) -> set[str]:
        """The built-in classes (MobilePart / FixedPart) p falls under."""
        return {q for a in self.part_ancestors(p) for q in self.m.parts[a].parents if q not in self.m.parts}

    def is_fixed(self, p: str) -> bool:
        return "FixedPart" in self.roots(p)

    def part_sub(self, a: str, b: str) -> bool:
        """a ⊑ b for part types."""
        return b in self.part_ancestors(a)

    def compatible(self, a: str, b: str) -> bool:
        """One individual can be an instance of both part types (one is a sub-class of the other)."""
        return self.part_sub(a, b) or self.part_sub(b, a)

    def offers(self, p: str) -> list[tuple[str, int]]:
        """Effective affordance offers of p (inherited ones first), as (affordance type, count)."""
        hit = self._offers.get(p)
        if hit is None:
            out: dict[str, int] = {}
            for a in reversed(self.part_ancestors(p)):
                for o in self.m.parts[a].offers:
                    out.setdefault(o.affordance, o.count)
            hit = self._offers[p] = list(out.items())
        return list(hit)

    def offered_count(self, p: str, aff: str) -> int:
        """How many affordances of p are instances of affordance type aff."""
        return sum(n for x, n in self.offers(p) if self.aff_sub(x, aff))

    # -- affordances --------------------------------------------------------------------------
    def aff_ancestors(self, a: str) -> list[str]:
        if a not in self._aff_anc:
            out: list[str] = []
            x: str | None = a
            while x is not None and x in self.m.affordances and x not in out:
                out.append(x)
                x = self.m.affordances[x].parent
            self._aff_anc[a] = out
        return self._aff_anc[a]

    def aff_sub(self, a: str, b: str) -> bool:
        return b in self.aff_ancestors(a)

    def aff_related(self, a: str, b: str) -> bool:
        return self.aff_sub(a, b) or self.aff_sub(b, a)

    def assembly_kinds(self, a: str) -> list[str]:
        return [k for x in self.aff_ancestors(a) for k in self.m.affordances[x].assembly_kinds]

    def grasp_kinds(self, a: str) -> list[str]:
        return [k for x in self.aff_ancestors(a) for k in self.m.affordances[x].grasp_kinds]

    def grasp_spec_owner(self, a: str) -> str | None:
        """The affordance type (a or an ancestor) whose grasp specification applies to a."""
        for x in self.aff_ancestors(a):
            if self.m.affordances[x].grasp is not None:
                return x
        return None

    def declaring_parts(self, aff: str) -> list[str]:
        """Part types that declare (not inherit) an offer of an affordance of type aff, in the
        model's order of parts."""
        if self._declaring is None:
            # one pass over the parts for every affordance type (asked once per consumed
            # affordance of every connection: a scan of all parts each time was quadratic)
            out: dict[str, list[str]] = {}
            for p in self.m.parts.values():
                covered: dict[str, None] = {}
                for o in p.offers:
                    covered.update(dict.fromkeys(self.aff_ancestors(o.affordance)))
                for a in covered:
                    out.setdefault(a, []).append(p.name)
            self._declaring = out
        return list(self._declaring.get(aff, ()))

    # -- connections --------------------------------------------------------------------------
    def slots(self, c: str) -> list[Slot]:
        """The parts of connection type c, from the owners of its consumed affordances (in order)."""
        out: dict[str, int] = {}
        for cons in self.m.connections[c].consumes:
            owners = self.declaring_parts(cons.affordance)
            if len(owners) != 1:
                continue
            owner = owners[0]
            need = math.ceil(cons.count / max(1, self.offered_count(owner, cons.affordance)))
            out[owner] = max(out.get(owner, 0), need)
        return [Slot(p, n) for p, n in out.items()]

    def owner_sets(self, c: str) -> list[list[str]]:
        return [self.declaring_parts(cons.affordance) for cons in self.m.connections[c].consumes]

    # -- assemblages --------------------------------------------------------------------------
    def assemblage_chain(self, a: str) -> list[str]:
        out: list[str] = []
        x: str | None = a
        while x is not None and x in self.m.assemblages and x not in out:
            out.append(x)
            x = self.m.assemblages[x].extends
        return out

    def connection_of(self, a: str) -> str | None:
        for x in self.assemblage_chain(a):
            if self.m.assemblages[x].connection is not None:
                return self.m.assemblages[x].connection
        return None

    def default_parts(self, c: str) -> list[PartRef]:
        return [PartRef(s.part, s.count, self.m.connections[c].where) for s in self.slots(c)]

    def parts_of(self, a: str) -> list[PartRef]:
        """The direct part types of assemblage type a: its own list, or the connection's parts; an
        extending type inherits them, with the sub-types it lists replacing the general ones."""
        at = self.m.assemblages[a]
        if at.extends is None:
            assert at.connection is not None, "the reader requires 'connection' or 'extends'"
            return at.parts if at.parts is not None else self.default_parts(at.connection)
        base = self.parts_of(at.extends)
        if at.parts is None:
            return base
        out = []
        for r in base:
            sub = next((x for x in at.parts if self.part_sub(x.part, r.part)), None)
            out.append(PartRef(sub.part, r.count, sub.where) if sub is not None else r)
        return out

    def requires_of(self, a: str) -> list[str]:
        return [r for x in self.assemblage_chain(a) for r, _ in self.m.assemblages[x].requires]

    def shared_part(self, parent_conn: str, child_conn: str) -> str | None:
        """A part type through which the parent's connection can link an assemblage built with the child's
        connection: one part individual offers an affordance consumed by each (paper §2.2, linksAssemblage)."""
        P, C = self.m.connections[parent_conn], self.m.connections[child_conn]
        for pc in P.consumes:
            for t1 in self.declaring_parts(pc.affordance):
                for cc in C.consumes:
                    for t2 in self.declaring_parts(cc.affordance):
                        if not self.compatible(t1, t2):
                            continue
                        s = t1 if self.part_sub(t1, t2) else t2
                        if not self.aff_related(pc.affordance, cc.affordance):
                            return s
                        general = pc.affordance if self.aff_sub(cc.affordance, pc.affordance) else cc.affordance
                        if self.offered_count(s, general) >= pc.count + cc.count:
                            return s
        return None

    # -- scene --------------------------------------------------------------------------------
    def scene_affordances(self, part: str) -> list[SceneAffordance]:
        assert self.m.scene is not None, "asked for the scene of a product that has one"
        sp = self.m.scene.parts[part]
        return [SceneAffordance(f"{part}_{aff}_{i}", aff, part)
                for aff, n in self.offers(sp.type) for i in range(1, n + 1)]

    def scene_consumption(self, conn: str) -> list[tuple[str, SceneAffordance]]:
        return self._consumed[conn]


# ---------------------------------------------------------------------------------- validation
def validate(model: Model, target_where: Where) -> Index:
    ix = Index(model)
    model.index = ix
    _check_affordances(model, ix)
    _check_parts(model, ix)
    _check_connections(model, ix)
    _check_assemblages(model, ix)
    _check_connection_parts(model, ix)
    _check_offered_in_scene(model, ix)
    model.warnings = unconsumed_affordances(model, ix)
    if model.target not in model.assemblages:
        raise unknown(target_where, "assemblage type", model.target, model.assemblages)
    if model.scene is not None:
        _check_scene(model, ix)
    _check_names(model, ix)
    return ix


def _check_affordances(m: Model, ix: Index) -> None:
    for a in m.affordances.values():
        if a.parent is not None:
            if a.parent not in m.affordances:
                raise unknown(a.parent_where or a.where, "parent affordance type", a.parent, m.affordances)
            chain: list[str] = [a.name]
            x: str | None = a.parent
            while x is not None:
                if x in chain:
                    raise (a.parent_where or a.where).error(
                        "affordance type hierarchy has a cycle: " + " → ".join([*chain, x]))
                chain.append(x)
                x = m.affordances[x].parent
    for a in m.affordances.values():
        if ix.grasp_kinds(a.name) and ix.grasp_spec_owner(a.name) is None:
            raise a.where.error(f"grasping affordance {a.name!r} has no grasp specification; add "
                                "grasp: {kind, force, opening}")


def _check_parts(m: Model, ix: Index) -> None:
    for p in m.parts.values():
        for q in p.parents:
            if q not in m.parts and q not in ("MobilePart", "FixedPart"):
                raise unknown(p.parent_where or p.where, "parent part type", q,
                                    [*m.parts, "MobilePart", "FixedPart"])
            if q == p.name:
                raise (p.parent_where or p.where).error(f"part type {p.name!r} cannot be its own parent")
    for p in m.parts.values():
        # cycle check over user-defined parents
        stack: list[tuple[str, tuple[str, ...]]] = [(p.name, (p.name,))]
        seen: set[str] = set()
        while stack:
            x, path = stack.pop()
            for q in m.parts[x].parents:
                if q == p.name:
                    raise (p.parent_where or p.where).error(
                        "part type hierarchy has a cycle: " + " → ".join((*path, q)))
                if q in m.parts and q not in seen:
                    seen.add(q)
                    stack.append((q, (*path, q)))
    for p in m.parts.values():
        roots = ix.roots(p.name)
        if {"MobilePart", "FixedPart"} <= roots:
            raise (p.parent_where or p.where).error(f"part type {p.name!r} is both a MobilePart and a FixedPart")
        seen_offers: dict[str, str] = {}
        for a in reversed(ix.part_ancestors(p.name)):
            for o in m.parts[a].offers:
                if o.affordance in seen_offers and a == p.name and seen_offers[o.affordance] != a:
                    raise o.where.error(f"affordance {o.affordance!r} is already offered by parent part type "
                                        f"{seen_offers[o.affordance]!r}")
                seen_offers.setdefault(o.affordance, a)
        if p.abstract:
            continue
        offers = ix.offers(p.name)
        if not any(ix.assembly_kinds(a) for a, _ in offers):
            raise p.where.error(f"part type {p.name!r} offers no assembly affordance (every atomic part needs "
                                "at least one; mark general classes with abstract: true)")
        if (not ix.is_fixed(p.name) and p.graspable and not any(ix.grasp_kinds(a) for a, _ in offers)):
            raise p.where.error(f"mobile part type {p.name!r} offers no grasping affordance; add one (an "
                                "affordance with grasp: {kind, force, opening}) or set graspable: false")


def _check_connections(m: Model, ix: Index) -> None:
    for c in m.connections.values():
        for cons in c.consumes:
            if cons.affordance not in m.affordances:
                raise unknown(cons.where, "affordance type", cons.affordance, m.affordances)
            if not ix.declaring_parts(cons.affordance):
                raise cons.where.error(f"no part type offers affordance type {cons.affordance!r}, so the "
                                       "connection could never be made")
        for i, cons in enumerate(c.consumes):
            for other in c.consumes[:i]:
                if ix.aff_related(cons.affordance, other.affordance):
                    raise cons.where.error(f"affordance types {other.affordance!r} and {cons.affordance!r} "
                                           "overlap (one is a sub-type of the other); consume the specific "
                                           "types only")
        for b in c.blocks:
            if b.affordance not in m.affordances:
                raise unknown(b.where, "affordance type", b.affordance, m.affordances)
            if any(ix.aff_related(b.affordance, x.affordance) for x in c.consumes):
                raise b.where.error(f"affordance type {b.affordance!r} is consumed, which already blocks it")
            owners = set(p for s in ix.owner_sets(c.name) for p in s)
            if not any(ix.compatible(o, d) for d in ix.declaring_parts(b.affordance) for o in owners):
                raise b.where.error(f"affordance type {b.affordance!r} is not offered by a part of this "
                                    "connection")
        owner_types = [o for s in ix.owner_sets(c.name) for o in s]
        fixed = [o for o in owner_types if ix.is_fixed(o)]
        if c.holder and not fixed:
            raise c.where.error(f"holder connection {c.name!r} consumes no affordance of a fixed part "
                                "(holder or fixture)")
        if not c.holder and fixed:
            raise c.where.error(f"connection {c.name!r} consumes an affordance of the fixed part type "
                                f"{fixed[0]!r}; mark it holder: true")
        ref = c.transform.reference
        if ref not in m.parts:
            raise unknown(c.transform.where, "reference part type", ref, m.parts)
        matching = [o for o in dict.fromkeys(owner_types) if ix.compatible(o, ref)]
        if not matching:
            raise c.transform.where.error(f"reference part type {ref!r} is not a part of connection {c.name!r} "
                                          f"(its parts: {', '.join(dict.fromkeys(owner_types))})")
        if len(matching) > 1 or any(s.count > 1 for s in ix.slots(c.name) if ix.compatible(s.part, ref)):
            raise c.transform.where.error(f"reference part type {ref!r} is ambiguous: the connection has "
                                          "several parts of that type (paper §2.2)")


_SEXES = ("Male", "Female")


def _sexed_kinds(ix: Index, aff: str) -> set[tuple[str, str]]:
    """(sex, kind) of an affordance type's assembly classes, e.g. ("Male", "Screwing"); a generic class
    (SlidingAffordance, AssemblyAffordance) gives ("", kind)."""
    out = set()
    for k in ix.assembly_kinds(aff):
        sex = next((x for x in _SEXES if k.startswith(x)), "")
        out.add((sex, k[len(sex):].replace("Affordance", "")))
    return out


def _check_connection_parts(m: Model, ix: Index) -> None:
    """A connection joins at least two distinct parts, and its male and female affordances pair up."""
    listing: dict[str, list] = {}  # connection type -> the assemblage types that list their parts
    for a in m.assemblages.values():
        if a.connection is not None and a.parts is not None:
            listing.setdefault(a.connection, []).append(a)
    for c in m.connections.values():
        owners = list(dict.fromkeys(o for s in ix.owner_sets(c.name) for o in s))
        n_parts = sum(s.count for s in ix.slots(c.name))
        listed = listing.get(c.name, [])
        if len(owners) == 1 and n_parts < 2 and not any(sum(r.count for r in a.parts or []) >= 2 for a in listed):
            raise c.where.error(
                f"connection {c.name!r} joins a single part: every affordance it consumes "
                f"({', '.join(x.affordance for x in c.consumes)}) is offered by part type {owners[0]!r}, and a "
                "connection joins at least two distinct parts",
                hint="consume an affordance of the other part; if two parts of the same type are joined, list "
                     f"them in the assemblage: parts: [{{type: {owners[0]}, count: 2}}]")
        sexed = [_sexed_kinds(ix, x.affordance) for x in c.consumes]
        if any(not k or any(sex == "" for sex, _ in k) for k in sexed):
            continue  # a generic affordance (no male/female) pairs with anything
        kinds = {kind for k in sexed for _, kind in k}
        if not any({("Male", kind), ("Female", kind)} <= set().union(*sexed) for kind in kinds):
            shown = ", ".join(f"{x.affordance} ({'/'.join(s + k for s, k in sorted(ks))})"
                              for x, ks in zip(c.consumes, sexed, strict=True))
            raise c.where.error(
                f"connection {c.name!r} has no male and female affordance of the same kind to pair: {shown}",
                hint="a connection joins a male affordance (…AffordanceM) with a female one (…AffordanceF) "
                     "of the same kind (slide, screw or snap); use the generic type (e.g. SlideInAffordance) "
                     "for an affordance without a sex")


def _check_offered_in_scene(m: Model, ix: Index) -> None:
    """Every consumed affordance is offered by a part type that can be in the scene (not abstract)."""
    # the affordance types some concrete part type offers (offered_count(p, t) > 0 for some p):
    # one pass over the parts, not one per consumed affordance
    offered: set[str] = set()
    for p in m.parts:
        if m.parts[p].abstract:
            continue
        totals: dict[str, int] = {}
        for x, n in ix.offers(p):
            for t in ix.aff_ancestors(x):
                totals[t] = totals.get(t, 0) + n
        offered.update(t for t, n in totals.items() if n)
    for c in m.connections.values():
        for cons in c.consumes:
            if cons.affordance not in offered:
                raise cons.where.error(
                    f"affordance type {cons.affordance!r} is offered only by abstract part types "
                    f"({', '.join(ix.declaring_parts(cons.affordance))}), which cannot be in the scene, so "
                    "the connection could never be made", hint="offer it on a concrete part type too")


def unconsumed_affordances(m: Model, ix: Index) -> list[str]:
    """Warnings: assembly affordances that a part type offers but no connection consumes."""
    out = []
    consumed = {x.affordance for c in m.connections.values() for x in c.consumes}
    # aff_related(a, b) for some consumed b: b is a or an ancestor of a, or a is an ancestor of b
    above_consumed = {t for b in consumed for t in ix.aff_ancestors(b)}
    for p in m.parts.values():
        for o in p.offers:
            if not ix.assembly_kinds(o.affordance):
                continue  # grasp affordances are used by the robot's hand, not by connections
            if o.affordance not in above_consumed and consumed.isdisjoint(ix.aff_ancestors(o.affordance)):
                out.append(f"{o.where.file}:{o.where.line}: {o.where.path}: warning: affordance "
                           f"{o.affordance!r} of part type {p.name!r} is consumed by no connection")
    return out


def _check_assemblages(m: Model, ix: Index) -> None:
    for a in m.assemblages.values():
        if a.extends is not None:
            if a.extends not in m.assemblages:
                raise unknown(a.extends_where or a.where, "assemblage type", a.extends, m.assemblages)
            chain: list[str] = [a.name]
            x: str | None = a.extends
            while x is not None:
                if x in chain:
                    raise (a.extends_where or a.where).error(
                        "assemblage extends-cycle: " + " → ".join([*chain, x]))
                chain.append(x)
                x = m.assemblages[x].extends
        elif a.connection not in m.connections:
            assert a.connection is not None, "the reader requires 'connection' or 'extends'"
            raise unknown(a.connection_where or a.where, "connection type", a.connection, m.connections)
    for a in m.assemblages.values():
        conn = ix.connection_of(a.name)
        assert conn is not None, "checked above: every assemblage type has a connection type"
        c = m.connections[conn]
        if a.parts is None and a.extends is None:
            for cons, owners in zip(c.consumes, ix.owner_sets(conn), strict=True):
                if len(owners) > 1:
                    raise a.where.error(f"several part types offer {cons.affordance!r} ({', '.join(owners)}); "
                                        "list the assemblage's parts")
        if a.parts is not None:
            for ref in a.parts:
                if ref.part not in m.parts:
                    raise unknown(ref.where, "part type", ref.part, m.parts)
            if a.extends is None:
                owners = list(dict.fromkeys(o for s in ix.owner_sets(conn) for o in s))
                for ref in a.parts:
                    if not any(ix.compatible(ref.part, o) for o in owners):
                        raise ref.where.error(f"part type {ref.part!r} offers no affordance that connection "
                                              f"{conn!r} consumes (its parts: {', '.join(owners)})")
                for cons, os_ in zip(c.consumes, ix.owner_sets(conn), strict=True):
                    if not any(ix.compatible(r.part, o) for r in a.parts for o in os_):
                        raise a.where.error(f"parts list misses the part that offers {cons.affordance!r} "
                                            f"({' or '.join(os_)}); the connection's parts are direct parts")
            else:
                inherited = ix.parts_of(a.extends)
                for ref in a.parts:
                    if not any(ix.part_sub(ref.part, r.part) for r in inherited):
                        raise ref.where.error(f"part type {ref.part!r} is not a sub-type of a part of "
                                              f"{a.extends!r} ({', '.join(r.part for r in inherited)}); an "
                                              "extending assemblage can only make its parts more specific")
        for r, where in a.requires:
            if r not in m.assemblages:
                raise unknown(where, "assemblage type", r, m.assemblages)
            if r == a.name:
                raise where.error(f"assemblage type {a.name!r} cannot require itself")
        for r, where in a.parents:
            if r not in m.assemblages:
                raise unknown(where, "assemblage type", r, m.assemblages)
            if r == a.name:
                raise where.error(f"assemblage type {a.name!r} cannot be its own parent")
    # requires-cycles: an edge child -> parent for every requires and parents entry (inherited too)
    edges: dict[str, list[tuple[str, Where]]] = {n: [] for n in m.assemblages}
    for a in m.assemblages.values():
        for x in ix.assemblage_chain(a.name):
            for r, where in m.assemblages[x].requires:
                edges[r].append((a.name, where))
        for r, where in a.parents:
            edges[a.name].append((r, where))
    _find_cycle(m, edges)
    # satisfiability of each link: the two connections must share a part (reference §6.2 #3)
    for a in m.assemblages.values():
        conn = ix.connection_of(a.name)
        assert conn is not None, "checked above: every assemblage type has a connection type"
        for r, where in a.requires:
            child_conn = ix.connection_of(r)
            assert child_conn is not None
            if ix.shared_part(conn, child_conn) is None:
                raise where.error(f"{a.name!r} cannot require {r!r}: connection {conn!r} consumes no affordance "
                                  f"of a part that the connection of {r!r} ({child_conn!r}) also connects, so "
                                  f"'linksAssemblage some {r}' can never hold")
        for r, where in a.parents:
            parent_conn = ix.connection_of(r)
            assert parent_conn is not None
            if ix.shared_part(parent_conn, conn) is None:
                raise where.error(f"{r!r} cannot be a parent of {a.name!r}: its connection {parent_conn!r} "
                                  f"shares no part with {conn!r}, so 'linkedByAssemblage exactly 1 {r}' can "
                                  "never hold")


def _find_cycle(m: Model, edges: dict[str, list[tuple[str, Where]]]) -> None:
    WHITE, GREY, BLACK = 0, 1, 2
    colour = {n: WHITE for n in edges}
    for start in edges:
        if colour[start] != WHITE:
            continue
        stack = [(start, iter(edges[start]))]
        path = [start]
        colour[start] = GREY
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                colour[node] = BLACK
                stack.pop()
                path.pop()
                continue
            succ, where = nxt
            if colour[succ] == GREY:
                cyc = [*path[path.index(succ):], succ]
                raise where.error("requires-cycle between assemblages: " + " → ".join(cyc) +
                                  " (each must be built before the next)")
            if colour[succ] == WHITE:
                colour[succ] = GREY
                path.append(succ)
                stack.append((succ, iter(edges[succ])))


def _check_scene(m: Model, ix: Index) -> None:

    sc = m.scene
    assert sc is not None, "the caller checks for a scene"
    total = 0
    for sp in sc.parts.values():
        if sp.type not in m.parts:
            raise unknown(sp.type_where or sp.where, "part type", sp.type, m.parts)
        # the scene's affordance individuals, counted before any is made
        total += sum(n for _aff, n in ix.offers(sp.type))
        if total > limits.MAX_SCENE_AFFORDANCES:
            raise sp.where.error(f"the scene's parts have more than {limits.MAX_SCENE_AFFORDANCES:,} affordances "
                                 "in all (the limit for one product); lower the counts or the number of parts")
        if m.parts[sp.type].abstract:
            subs = [p for p in m.parts if p != sp.type and ix.part_sub(p, sp.type) and not m.parts[p].abstract]
            raise (sp.type_where or sp.where).error(
                f"part type {sp.type!r} is abstract (a general class); use a concrete one"
                + (f": {', '.join(subs)}" if subs else ""))
    for sp in sc.parts.values():
        if sp.pose is None or sp.pose.relative_to is None:
            continue
        if sp.pose.relative_to not in sc.parts:
            raise unknown(sp.pose.where, "scene part", sp.pose.relative_to, sc.parts)
        chain: list[str] = [sp.name]
        x: str | None = sp.pose.relative_to
        while x is not None:
            if x in chain:
                raise sp.pose.where.error("poses are relative to each other in a cycle: " + " → ".join([*chain, x]))
            chain.append(x)
            pose = sc.parts[x].pose
            x = pose.relative_to if pose is not None else None
    consumed: dict[str, str] = {}
    for c in sc.connections.values():
        if c.type not in m.connections:
            raise unknown(c.type_where or c.where, "connection type", c.type, m.connections)
        for p, where in c.parts:
            if p not in sc.parts:
                raise unknown(where, "scene part", p, sc.parts)
        ct = m.connections[c.type]
        picked: list[tuple[str, SceneAffordance]] = []
        used_parts: set[str] = set()
        for cons in ct.consumes:
            need = cons.count
            for p, _ in c.parts:
                for sa in ix.scene_affordances(p):
                    if need and ix.aff_sub(sa.affordance, cons.affordance) and sa.name not in consumed \
                            and all(sa.name != x.name for _, x in picked):
                        picked.append((cons.affordance, sa))
                        used_parts.add(p)
                        need -= 1
            if need:
                raise c.where.error(f"none of the parts {', '.join(p for p, _ in c.parts)} has a free affordance "
                                    f"of type {cons.affordance!r} for connection type {c.type!r}")
        for p, where in c.parts:
            if p not in used_parts:
                raise where.error(f"scene part {p!r} has no affordance that connection type {c.type!r} consumes")
        for _, sa in picked:
            consumed[sa.name] = c.name
        ix._consumed[c.name] = picked
    used: dict[str, str] = {}
    for a in sc.assemblages.values():
        if a.type not in m.assemblages:
            raise unknown(a.type_where or a.where, "assemblage type", a.type, m.assemblages)
        if a.connection not in sc.connections:
            raise unknown(a.connection_where or a.where, "scene connection", a.connection, sc.connections)
        if a.connection in used:
            raise (a.connection_where or a.where).error(f"connection {a.connection!r} is already used by "
                                                        f"assemblage {used[a.connection]!r}")
        used[a.connection] = a.name
        want = ix.connection_of(a.type)
        have = sc.connections[a.connection].type
        if have != want:
            raise (a.connection_where or a.where).error(f"assemblage type {a.type!r} uses connection type "
                                                        f"{want!r}, but {a.connection!r} is a {have!r}")
        parts = list(dict.fromkeys(sa.part for _, sa in ix._consumed[a.connection]))
        for ref in ix.parts_of(a.type):
            n: int = sum(1 for p in parts if ix.part_sub(sc.parts[p].type, ref.part))
            if n != ref.count:
                raise a.where.error(f"assemblage type {a.type!r} needs exactly {ref.count} {ref.part!r} as "
                                    f"direct part, connection {a.connection!r} links {n}")


def _check_names(m: Model, ix: Index) -> None:
    """Every generated IRI is unique in the product namespace."""
    taken: dict[str, str] = {}

    def claim(name: str, what: str, where: Where) -> None:
        if name in taken:
            raise where.error(f"name {name!r} ({what}) is already used by {taken[name]}")
        taken[name] = f"the {what} at {where.path} (line {where.line})"

    # generated names first, so that a clash is reported at the name the user wrote
    for p in m.parts.values():
        if p.offers:
            claim(group_class(p.name), "generated affordance class of part type " + repr(p.name), p.where)
    for a in m.affordances.values():
        if a.grasp is not None:
            claim(grasp_spec_name(a.name), "generated grasp specification of " + repr(a.name),
                  a.grasp.where or a.where)
    for c in m.connections.values():
        claim(transform_name(c.name), "generated transform of connection type " + repr(c.name), c.transform.where)
    if m.scene is not None:
        for sp in m.scene.parts.values():
            if sp.pose is not None:
                claim(pose_name(sp.name), "generated pose of " + repr(sp.name), sp.pose.where)
            for sa in ix.scene_affordances(sp.name):
                claim(sa.name, "generated affordance individual of " + repr(sp.name), sp.where)
    for p in m.parts.values():
        claim(p.name, "part type", p.where)
    for a in m.affordances.values():
        claim(a.name, "affordance type", a.where)
    for c in m.connections.values():
        claim(c.name, "connection type", c.where)
    for at in m.assemblages.values():
        claim(at.name, "assemblage type", at.where)
    if m.scene is not None:
        for sp in m.scene.parts.values():
            claim(sp.name, "scene part", sp.where)
        for sc in m.scene.connections.values():
            claim(sc.name, "scene connection", sc.where)
        for scene_asm in m.scene.assemblages.values():
            claim(scene_asm.name, "scene assemblage", scene_asm.where)


def group_class(part: str) -> str:
    return f"{part}Affordance"


def grasp_spec_name(aff: str) -> str:
    return f"{aff}Spec"


def transform_name(conn: str) -> str:
    return f"{conn}Transform"


def pose_name(part: str) -> str:
    return f"{part}_Pose"


__all__ = [
    "Index",
    "SceneAffordance",
    "Slot",
    "grasp_spec_name",
    "group_class",
    "pose_name",
    "transform_name",
    "validate",
]
