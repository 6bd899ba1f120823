"""Distractor parts for the Figure 7 (left) experiment (paper §7).

"We assert n random toy plane parts in addition to the 21 parts that are required. The parts are
asserted together with their affordances, which yields, depending on the part type, from 8 up to
29 triples for each of the asserted parts."

A part type is a concrete part class of the product: a named class below the vocabulary's
``MechanicalPart`` that is no assemblage and no fixture (holders stay on the table), has no named
sub-class, and requires at least one affordance through ``hasAffordance exactly n X`` (or ``min n X``)
restrictions; generic ``some`` restrictions (``hasAffordance some AssemblyAffordance``, inherited
from the upper ontology) are met by those and add no individual. A distractor part of type C is a fresh individual with

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

    part rdf:type C, owl:NamedIndividual
    for every required affordance X, n times:
        aff  rdf:type X, owl:NamedIndividual
        part hasAffordance aff

i.e. 2 + 3k triples for k affordances (8 to 29 for the Battat plane's parts with 2 to 9
affordances, the paper's range). They go straight into the store (no serialisation round trip),
after the original data and as one all-or-nothing unit (:meth:`TripleStore.add_bulk`: inside a
transaction it is logged as usual, outside one its undo record is a compact array instead of
millions of change-log entries), so the original parts keep coming first in enumeration order
and a failure leaves the knowledge base as it was.
"""

from __future__ import annotations

import gc
import random
from array import array
from collections import Counter
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..assembly.vocabulary import detect
from ..classexpr import Card, Named

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

#: IRIs of generated individuals start with this
DISTRACTOR_NS = "http://owlassembly.org/bench/distractors#"


@dataclass(frozen=True)
class PartType:
    """A concrete part class and the affordance individuals one of its instances needs."""

    cls: int
    name: str
    affordances: tuple[tuple[int, str, int], ...]  # (affordance class id, its local name, count)

    @property
    def n_affordances(self) -> int:
        return sum(n for _c, _name, n in self.affordances)

    @property
    def triples(self) -> int:
        return 2 + 3 * self.n_affordances


@dataclass
class DistractorReport:
    n: int
    seed: int
    triples: int = 0
    parts: list[int] = field(default_factory=list)
    by_type: Counter = field(default_factory=Counter)


def _namespace(iri: str) -> str:
    for sep in ("#", "/"):
        if sep in iri:
            return iri.rsplit(sep, 1)[0] + sep
    return iri


def part_types(kb: KnowledgeBase, namespace: str | None = None) -> list[PartType]:
    """The concrete part types of the loaded product (in TBox order), optionally only those whose
    IRI starts with ``namespace``."""
    tb = kb.tbox
    v = detect(kb)
    find = kb.terms.find_iri
    mech, asm, fixed, has_aff = (find(x) for x in (v.MechanicalPart, v.Assemblage, v.FixedPart, v.hasAffordance))
    if mech is None or has_aff is None:
        return []
    out: list[PartType] = []
    for c in tb.named_subclasses(mech):
        if c == mech or (namespace and not kb.text(c).startswith(namespace)):
            continue
        subs = tb.named_subclasses(c)
        if any(x != c for x in subs):
            continue  # not concrete: it has a named sub-class
        sup = tb.supers(Named(c))
        if (asm is not None and Named(asm) in sup) or (fixed is not None and Named(fixed) in sup):
            continue
        need: dict[int, int] = {}
        for res in tb.restrictions(Named(c)):
            if not tb.is_subproperty(res.prop, has_aff) or res.prop < 0:
                continue
            f = getattr(res, "filler", None)
            if type(f) is not Named or f == tb.THING:
                continue
            k = res.min if type(res) is Card else 0
            if k > 0:
                need[f.id] = max(need.get(f.id, 0), k)
        if need:
            out.append(PartType(c, kb.name(c), tuple((a, kb.name(a), k) for a, k in need.items())))
    return out


def add_distractors(kb: KnowledgeBase, n: int, seed: int, types: list[PartType] | None = None,
                    namespace: str | None = None, freeze_gc: bool = False) -> DistractorReport:
    """Assert n random parts (types drawn uniformly with ``random.Random(seed)``) with their
    affordances into kb's store, all or nothing. Returns what was added.

    ``freeze_gc``: the new index entries are millions of dicts, strings and ints without reference
    cycles. The cyclic collector is switched off while they go in (it would re-scan the growing
    heap again and again: nearly half the load time) and they are then moved to its permanent
    generation (:func:`gc.freeze`), so that no later collection, e.g. in the middle of planning,
    scans them (at 500,000 parts that scan costs seconds). Refcounting still frees them with the
    knowledge base. A process-wide choice, so off by default (the harness turns it on);
    ``False`` leaves the collector alone."""
    rep = DistractorReport(n, seed)
    if n <= 0:
        return rep
    types = types if types is not None else part_types(kb, namespace)
    if not types:
        raise ValueError("the knowledge base has no concrete part types to draw distractors from")
    rng = random.Random(seed)
    terms, st = kb.terms, kb.store
    rdf_type = kb.RDF_TYPE
    named_ind = kb.tbox.NAMED_INDIVIDUAL
    has_aff = terms.iri(detect(kb).hasAffordance)
    intern_iri = terms.iri
    prefix = DISTRACTOR_NS + f"s{seed}_"
    parts, by_type = rep.parts, rep.by_type
    # per type: (class, name, the affordance class of each affordance individual in order)
    plans = [(pt.cls, pt.name, tuple(a for a, _name, k in pt.affordances for _ in range(k))) for pt in types]
    n_types = len(plans)
    draw = rng.randrange

    before, n_terms = len(st), len(terms)
    gc_was_on = gc.isenabled()
    if freeze_gc:
        gc.disable()
    try:
        # the random draws and the IRIs in the order the terms are interned (a part, then its
        # affordances); all new and distinct: interned in one go, the triples built as arrays
        below = getattr(rng, "_randbelow", None)  # what randrange(n) calls: the same draws
        picks = [below(n_types) for _ in range(n)] if below else [draw(n_types) for _ in range(n)]
        names: list[str] = []
        add_name, add_names = names.append, names.extend
        part_prefix = [f"{prefix}{pl[1]}_" for pl in plans]
        suffixes = [[str(j) for j in range(1, len(pl[2]) + 1)] for pl in plans]
        for i, t in enumerate(picks):
            si = str(i)
            add_name(part_prefix[t] + si)
            pa = f"{prefix}a{si}_"
            add_names([pa + j for j in suffixes[t]])
        ids = terms.iri_many(names)
        if type(ids) is range:
            del names
            triples = _triple_array(picks, plans, ids.start, rdf_type, named_ind, has_aff)
            for t in picks:
                by_type[plans[t][1]] += 1
            parts.extend(_part_ids(picks, plans, ids.start))
        else:  # some IRI existed already (or repeats): one by one, as the first error says
            terms.truncate(n_terms)
            del names, ids
            triples = array("q")
            push = triples.extend
            for i, t in enumerate(picks):
                cls, name, affs = plans[t]
                iri = f"{prefix}{name}_{i}"
                k = len(terms)
                part = intern_iri(iri)
                if part != k:
                    raise ValueError(f"distractor IRI {iri} exists already (same seed added twice?)")
                push((part, rdf_type, cls, part, rdf_type, named_ind))
                for j, acls in enumerate(affs, 1):
                    aff = intern_iri(f"{prefix}a{i}_{j}")
                    push((aff, rdf_type, acls, aff, rdf_type, named_ind, part, has_aff, aff))
                parts.append(part)
                by_type[name] += 1
        st.add_bulk(triples)
        del triples
    except BaseException:
        if not st._tx_depth:  # the store undid its part (or never began); forget the new terms too
            terms.truncate(n_terms)
        parts.clear()
        by_type.clear()
        raise
    else:
        if freeze_gc:
            gc.freeze()
    finally:
        if gc_was_on:
            gc.enable()
    rep.triples = len(st) - before
    return rep


def _sizes(picks, plans):
    import numpy as np
    t = np.asarray(picks, dtype=np.int64)
    k = np.asarray([len(pl[2]) for pl in plans], dtype=np.int64)[t]
    return t, k


def _part_ids(picks, plans, first: int) -> list[int]:
    """Ids of the parts when part i and then its k_i affordances took consecutive ids."""
    import numpy as np
    _t, k = _sizes(picks, plans)
    start = np.zeros(len(k), np.int64)
    np.cumsum(1 + k[:-1], out=start[1:])
    return (start + first).tolist()


def _triple_array(picks, plans, first: int, rdf_type: int, named_ind: int, has_aff: int):
    """The (n, 3) int32 array of the distractor triples, in the order the loop would yield them:
    part a C, part a NamedIndividual, then per affordance: aff a X, aff a NamedIndividual,
    part hasAffordance aff."""
    import numpy as np
    t, k = _sizes(picks, plans)
    n = len(t)
    pid = np.zeros(n, np.int64)
    np.cumsum(1 + k[:-1], out=pid[1:])
    pid += first
    rows = 2 + 3 * k
    r0 = np.zeros(n, np.int64)
    np.cumsum(rows[:-1], out=r0[1:])
    out = np.empty((int(rows.sum()), 3), np.int32)
    cls = np.asarray([pl[0] for pl in plans], dtype=np.int64)[t]
    out[r0, 0] = pid
    out[r0, 1] = rdf_type
    out[r0, 2] = cls
    out[r0 + 1, 0] = pid
    out[r0 + 1, 1] = rdf_type
    out[r0 + 1, 2] = named_ind
    # affordances: owner part, local number j (1..k), class
    owner = np.repeat(np.arange(n), k)
    astart = np.zeros(n, np.int64)
    np.cumsum(k[:-1], out=astart[1:])
    j = np.arange(len(owner)) - astart[owner] + 1
    width = max([len(pl[2]) for pl in plans] + [1])
    table = np.zeros((len(plans), width), np.int64)
    for x, pl in enumerate(plans):
        table[x, :len(pl[2])] = pl[2]
    acls = table[t[owner], j - 1]
    aid = pid[owner] + j
    r = r0[owner] + 2 + 3 * (j - 1)
    out[r, 0] = aid
    out[r, 1] = rdf_type
    out[r, 2] = acls
    out[r + 1, 0] = aid
    out[r + 1, 1] = rdf_type
    out[r + 1, 2] = named_ind
    out[r + 2, 0] = pid[owner]
    out[r + 2, 1] = has_aff
    out[r + 2, 2] = aid
    return out


__all__ = ["DISTRACTOR_NS", "DistractorReport", "PartType", "add_distractors", "part_types"]
