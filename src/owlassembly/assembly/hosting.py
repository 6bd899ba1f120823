"""Can a part still be a direct part of a new sub-assemblage? A class-level look ahead that finds
dead ends before the agenda walks into them (issue 19: a stack of N identical blocks).

The agenda never takes a decision back. A decompose item that builds a new connection around a
part's free affordance, for a new assemblage of class X (``a −needsAffordance⁻→ usesConnection⁻
some X``), decides which part X is built around. X's connection must in turn link every
sub-assemblage X requires (``usesConnection exactly 1 (K ⊓ linksAssemblage some Y)``), and
``linksAssemblage`` is ``needsAffordance ∘ hasAffordance⁻ ∘ hasAtomicPart⁻``: each Y has, as a
direct part, a part of X's connection — the part the item chose, with its other free
affordances, or a part the connection still has to take for another of the affordances it
consumes — and Y's connection consumes one of that part's free affordances. Recursively, Y's
own sub-assemblages, down to the innermost one.

:class:`SubassemblyHosting` follows that recursion over the TBox (connection classes: the
affordance classes they consume; assemblage classes: the connection and the sub-assemblages they
require) and the affordance types of the parts in the scene, optimistically: a part the
connection still has to take is any scene part that affords the role, with all its other
affordances free; several required sub-assemblages may share parts; what the look ahead cannot
read (a union of connection classes, a connection that may need affordances beyond those it
consumes, a ``linksAssemblage`` told in the data, a part type no scene part has) counts as
possible, and so do the assemblages there before the plan and those the chosen part already is
in. So when it finds no way, no plan has one: the choice is a dead end for that requirement, and
the planner forbids it until the requirement is met (Planner.dead_end, Reasoner.forbid and allow)
— what the search (``assembly.planning``) would otherwise learn only after the attempt failed, N
steps later. What goes on through fresh parts is memoised per (class, affordance types) for the
whole plan, so a chain of N sub-assemblages costs O(N).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..classexpr import And, Card, Named, Only, Or, Some, inv

if TYPE_CHECKING:
    from ..agenda.items import Item
    from .model import AssemblyModel

#: a part described by the types of its free affordances: a sorted tuple of tokens, each token
#: the sorted tuple of one affordance's most specific named types
Tokens = tuple

#: "anything goes": the look ahead could not read the connection (see the module docstring)
_OPEN = None


class SubassemblyHosting:
    """Dead-end test of decompose items that build a sub-assemblage around a part (see the module
    documentation). One per plan call: the scene's parts are read once."""

    def __init__(self, model: AssemblyModel) -> None:
        self.m = model
        self.r = model.r
        self.kb = model.kb
        self.tb = model.kb.tbox
        self._enabled: bool | None = None
        self._via_memo: dict = {}
        self._host_memo: dict = {}
        self._options: dict = {}
        self._role_memo: dict = {}
        self._fresh: dict = {}
        self._match: dict = {}
        self._scene: list[Tokens] | None = None
        self._index: tuple | None = None  # see _scene_index
        self._call_memo: dict = {}
        self._prior_memo: dict = {}
        #: the assemblages there before the plan (created before its root)
        self._prior = tuple(model.assemblages())
        #: how many items the test found dead (for tests and the benchmark's record)
        self.dead = 0

    # ------------------------------------------------------------------ the planner's hook
    def dead_end(self, item: Item) -> bool:
        """Is ``item`` (``a −needsAffordance⁻→ usesConnection⁻ some X`` on an existing affordance
        a) a way no plan completes: can no new X built around a's part through a link every
        sub-assemblage X requires?"""
        m, tb = self.m, self.tb
        p = item.prop
        if p >= 0 or not tb.is_subproperty(inv(p), m.needs) or not self.enabled():
            return False
        x = self._target_class(item.domain)
        if x is None:
            return False
        a = item.subject
        part = m.part_of_affordance(a)
        if part is None:
            return False
        opt = self._connection_option(x)
        if opt is _OPEN:
            return False
        if not opt[1]:
            # X requires no sub-assemblage: whether the affordance can take one of the
            # connection's roles is all _via asks, whatever the part's other affordances and
            # assemblages (a panel's N holes are not walked for each of its N screws)
            if self._via(x, self._token(a), (), ()):
                return False
            self.dead += 1
            return True
        rest = []
        for aff in self.r.values(part, m.hasAffordance):
            if aff != a and not self._consumed_for_good(aff):
                rest.append(self._token(aff))
        inside = tuple(sorted(set(self._sub_assemblages_of(part))))
        # what goes on through the part depends on the belief state: memoised for this call only
        self._call_memo = {}
        if self._via(x, self._token(a), tuple(sorted(rest)), inside):
            return False
        self.dead += 1
        return True

    def enabled(self) -> bool:
        """The look ahead reads linksAssemblage and hasAtomicPart as the assembly ontologies
        define them (property chains), and neither has values told in the data."""
        if self._enabled is None:
            m, tb, st = self.m, self.tb, self.kb.store
            ok = tb.chain(m.links) == (m.needs, inv(m.hasAffordance), inv(m.hasPart)) and \
                tb.chain(m.hasPart) == (m.uses, m.needs, inv(m.hasAffordance))
            if ok:
                for base in (m.links, m.hasPart):
                    for q in tb.subprops(base):
                        if q >= 0 and next(iter(st.subjects_of_property(q)), None) is not None:
                            ok = False
            self._enabled = ok
        return self._enabled

    # ------------------------------------------------------------------ the belief state
    def _target_class(self, d) -> int | None:
        """X of a domain ``usesConnection⁻ some X`` (X a named assemblage class), else None."""
        m, tb = self.m, self.tb
        if type(d) is Some and d.prop < 0 and tb.is_subproperty(inv(d.prop), m.uses) \
                and type(d.filler) is Named and m.is_assemblage_class(d.filler):
            return d.filler.id
        return None

    def _consumed_for_good(self, aff: int) -> bool:
        """Consumed by a connection an assemblage uses (a holder's connection, which no
        assemblage uses, may still be detached; a new connection still waits for its assemblage)."""
        m = self.m
        return any(m.assemblages_using(c) for c in self.r.values(aff, inv(m.consumes)))

    def _sub_assemblages_of(self, part: int) -> list[int]:
        """The assemblages that already have ``part`` as a direct part (their connection consumes
        one of its affordances): a sub-assemblage the new one requires may be one of them."""
        m = self.m
        out: list[int] = []
        for aff in self.r.values(part, m.hasAffordance):
            for c in self.r.values(aff, inv(m.consumes)):
                out.extend(m.assemblages_using(c))
        return out

    def _token(self, aff: int) -> tuple:
        return tuple(sorted(t.id for t in self.r.most_specific_types(aff) if type(t) is Named))

    def _scene_parts(self) -> list[Tokens]:
        """Every part's affordance types (each part with all its affordances free), once per
        distinct multiset, in store order."""
        if self._scene is None:
            m, st = self.m, self.kb.store
            seen: dict = {}
            for part in dict.fromkeys(st.subjects_of_property(m.hasAffordance)):
                ms = tuple(sorted(self._token(a) for a in self.r.values(part, m.hasAffordance)))
                seen.setdefault(ms, None)
            self._scene = list(seen)
        return self._scene

    # ------------------------------------------------------------------ the TBox
    def _matches(self, token: tuple, role: int) -> bool:
        """Can an affordance of these types take the role (be specialised to its class)?"""
        key = (token, role)
        r = self._match.get(key)
        if r is None:
            rc = Named(role)
            spec = self.r.specializable
            r = self._match[key] = any([spec(Named(t), rc) for t in token])  # a list: see _placements
        return r

    def _connection_option(self, x: int):
        """For assemblage class x: ``(roles, required)`` — the affordance classes its one
        connection consumes, one slot per affordance, and the sub-assemblage classes it must
        link — or _OPEN when the look ahead cannot tell (see the module documentation)."""
        if x in self._options:
            return self._options[x]
        self._options[x] = _OPEN
        m, tb = self.m, self.tb
        conn_classes: list[int] = []
        required: list = []
        single = False
        for res in tb.restrictions(Named(x)):
            if not tb.is_subproperty(res.prop, m.uses) or res.prop < 0:
                continue
            t = type(res)
            if t is Card and res.max == 1 and (res.filler == self.tb.THING or tb.is_subclass(m.CONNECTION, res.filler)):
                single = True
            if t is Only:
                if type(res.filler) is not Named:
                    return _OPEN
                conn_classes.append(res.filler.id)
                continue
            if not ((t is Card and res.min >= 1) or t is Some):
                continue
            f = res.filler
            for mem in (f.members if isinstance(f, And) else (f,)):
                if isinstance(mem, Named):
                    conn_classes.append(mem.id)
                elif isinstance(mem, Or):
                    return _OPEN
                elif isinstance(mem, (Some, Card)) and (not isinstance(mem, Card) or mem.min >= 1) \
                        and mem.prop >= 0 and tb.is_subproperty(mem.prop, m.links):
                    required.append(mem.filler.id if isinstance(mem.filler, Named) else _OPEN)
        if not single:
            return _OPEN  # an assemblage with several connections: not this look ahead's shape
        key = tuple(dict.fromkeys(conn_classes))
        if key not in self._role_memo:
            self._role_memo[key] = self._roles(list(key))
        roles = self._role_memo[key]
        if roles is _OPEN:
            return _OPEN
        out = (roles, tuple(required))
        self._options[x] = out
        return out

    def _roles(self, classes: list[int]):
        """The affordance slots a connection of all ``classes`` consumes: one per ``consumes
        exactly n A`` (n slots); _OPEN when the connection may need affordances beyond them (no
        ``needsAffordance only (A ⊔ …)`` whose members are all consumed exactly) or a
        needsAffordance restriction asks for more than they give."""
        m, tb = self.m, self.tb
        cards: dict = {}
        needs_only = []
        needs_min = []
        for c in dict.fromkeys(classes):
            for res in tb.restrictions(Named(c)):
                q = res.prop
                if q < 0 or not tb.is_subproperty(q, m.needs):
                    continue
                t = type(res)
                if t is Only:
                    needs_only.append(res.filler)
                elif t is Card or t is Some:
                    lo = res.min if t is Card else 1
                    hi = res.max if t is Card else None
                    if lo < 1 and hi is None:
                        continue
                    if type(res.filler) is not Named:
                        return _OPEN
                    if tb.is_subproperty(q, m.consumes):
                        k = res.filler.id
                        old = cards.get(k)
                        cards[k] = (max(lo, old[0]) if old else lo,
                                    hi if old is None else (old[1] if hi is None else hi if old[1] is None else min(hi, old[1])))
                    elif lo >= 1:
                        needs_min.append((res.filler, lo))
        slots: list[int] = []
        for k, (lo, _hi) in cards.items():
            slots.extend([k] * lo)
        if not slots:
            return _OPEN
        # saturated: some only-restriction's members are all consumed classes at their maximum
        saturated = False
        for f in needs_only:
            members = {mm.id if type(mm) is Named else None for mm in (f.members if type(f) is Or else (f,))}
            if members == set(cards) and all(hi == lo for lo, hi in cards.values()):
                saturated = True
        if not saturated:
            return _OPEN
        for f, lo in needs_min:
            if sum(1 for k in slots if tb.is_subclass(Named(k), f)) < lo:
                return _OPEN
        return tuple(slots)

    def _fresh_parts(self, role: int) -> list[Tokens]:
        """A part the connection still has to take for ``role``: each scene part type that
        affords it, with that affordance taken and the others free."""
        hit = self._fresh.get(role)
        if hit is None:
            out: dict = {}
            scene = self._scene_parts()
            for k in self._candidates(role):
                ms = scene[k]
                for i, tok in enumerate(ms):
                    if self._matches(tok, role):
                        out.setdefault(ms[:i] + ms[i + 1:], None)
            hit = self._fresh[role] = list(out)
        return hit

    def _candidates(self, role: int) -> list[int]:
        """The positions (in scene order) of the part multisets that may afford ``role``: one of
        their affordance types t is role, a sub- or super-class of it, or shares a named
        sub-class with it — what class-level specialisability of two named classes needs
        (:meth:`_matches` decides). A product with N module kinds has N roles and N multisets:
        testing every pair was N² (a 1,000-part product: 15 s and 1 GB)."""
        by_sub, by_super, by_type, anything = self._scene_index()
        tb = self.tb
        pos: set[int] = set(anything)
        if role == tb.THING_ID:
            return list(range(len(self._scene_parts())))
        for c in tb.named_subclasses(role):     # a common named sub-class (role itself among them)
            pos.update(by_sub.get(c, ()))
        pos.update(by_super.get(role, ()))       # t ⊑ role
        for x in tb.super_set(Named(role)):      # role ⊑ t
            if type(x) is Named:
                pos.update(by_type.get(x.id, ()))
        return sorted(pos)

    def _scene_index(self) -> tuple:
        """For :meth:`_candidates`: class id -> positions of the multisets with an affordance type
        t that has it as a named sub-class / as a super-class / as t itself; and the positions
        with an owl:Thing affordance (it specialises to anything)."""
        if self._index is None:
            tb = self.tb
            by_sub: dict[int, set[int]] = {}
            by_super: dict[int, set[int]] = {}
            by_type: dict[int, set[int]] = {}
            anything: set[int] = set()
            for k, ms in enumerate(self._scene_parts()):
                for t in {t for tok in ms for t in tok}:
                    if t == tb.THING_ID:
                        anything.add(k)
                    by_type.setdefault(t, set()).add(k)
                    for c in tb.named_subclasses(t):
                        by_sub.setdefault(c, set()).add(k)
                    for x in tb.super_set(Named(t)):
                        if type(x) is Named:
                            by_super.setdefault(x.id, set()).add(k)
            self._index = (by_sub, by_super, by_type, anything)
        return self._index

    # ------------------------------------------------------------------ the look ahead
    def _placements(self, x: int, token: tuple) -> list:
        """Ways a new connection of a new x can take an affordance of type ``token``: for each,
        the other roles' fresh parts (a list of alternatives per role) or _OPEN for "anything",
        and the sub-assemblages to link. A list, not a generator: the look ahead recurses once
        per level of a chain of sub-assemblages, and CPython (3.11) closes a generator left
        suspended by raising GeneratorExit in it, which walks every frame of the recursion (a
        stack of N blocks: N² — 0.7 s at N = 5,000)."""
        opt = self._connection_option(x)
        if opt is _OPEN:
            return [(_OPEN, ())]
        roles, required = opt
        out: list = []
        # the connection needs nothing beyond its slots (_roles): the affordance fills one
        for j, role in enumerate(roles):
            if not self._matches(token, role):
                continue
            others = [self._fresh_parts(k) for i, k in enumerate(roles) if i != j]
            for alts in others:
                if not alts:
                    # no scene part affords a role: a part is missing, which the agenda reports
                    # by name when it looks for one; the look ahead proves dead ends from the
                    # product's structure only
                    out.append((_OPEN, ()))
                    return out
            out.append((others, required))
        return out

    def _via(self, x: int, token: tuple, rest: Tokens, inside: tuple = ()) -> bool:
        """Can a new x be built whose connection takes an affordance of type ``token`` of a part
        whose other free affordances are ``rest``? ``inside``: the assemblages that part already
        is a direct part of (the item's own part, and every level that goes on through it; a
        fresh part is in none)."""
        memo = self._call_memo if inside else self._via_memo
        key = (x, token, rest, inside)
        r = memo.get(key)
        if r is not None:
            return r
        memo[key] = True  # a cycle of requirements: optimistic
        r = False
        # loops, not any()/all() over generators: see _placements
        for others, required in self._placements(x, token):
            if others is not _OPEN:
                for y in required:
                    if y is not _OPEN and not self._linked(y, rest, others, inside):
                        break
                else:
                    r = True
                    break
                continue
            r = True
            break
        memo[key] = r
        return r

    def _linked(self, y: int, rest: Tokens, others: list, inside: tuple) -> bool:
        """Can the connection link a y: one that was there before the plan, or a new one through
        the part's other free affordances, or through one of the parts it still takes?"""
        if self._before(y) or self._hosts(y, rest, inside):
            return True
        for alts in others:
            for alt in alts:
                if self._hosts(y, alt, ()):
                    return True
        return False

    def _before(self, y: int) -> bool:
        """Was an assemblage there before the plan that is (or may become) a y? Its own parts
        are what they are (established, or left by a fault); the look ahead takes it as given."""
        r = self._prior_memo.get(y)
        if r is None:
            yc = Named(y)
            spec = self.r.specializable
            r = self._prior_memo[y] = any([spec(b, yc) for b in self._prior])  # a list: see _placements
        return r

    def _hosts(self, y: int, tokens: Tokens, inside: tuple) -> bool:
        """Can a part with free affordances ``tokens`` be a direct part of a y: a new one, or one
        of the assemblages it already is in (``inside``)?"""
        if inside:
            yc = Named(y)
            for b in inside:  # a loop: see _placements
                if self.r.specializable(b, yc):
                    return True
        memo = self._call_memo if inside else self._host_memo
        key = (y, tokens, inside)
        r = memo.get(key)
        if r is not None:
            return r
        memo[key] = True  # a cycle: optimistic
        r = False
        for i, tok in enumerate(tokens):
            if i and tok == tokens[i - 1]:
                continue
            if self._via(y, tok, tokens[:i] + tokens[i + 1:], inside):
                r = True
                break
        memo[key] = r
        return r
