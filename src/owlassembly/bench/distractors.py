"""Distractor parts for the Figure 7 (left) experiment (paper §7).

"We assert n random toy plane parts in addition to the 21 parts that are required. The parts are
asserted together with their affordances, which yields, depending on the part type, from 8 up to
29 triples for each of the asserted parts."

A part type is a concrete part class of the product: a named class below the vocabulary's
``MechanicalPart`` that is no assemblage and no fixture (holders stay on the table), has no named
sub-class, and requires at least one affordance through ``hasAffordance exactly n X`` (or ``min n X``)
restrictions; generic ``some`` restrictions (``hasAffordance some AssemblyAffordance``, inherited
from the upper ontology) are met by those and add no individual. A distractor part of type C is a fresh individual with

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

from ..assembly.vocabulary import detect
from ..classexpr import Card, Named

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


def part_types(kb, namespace: str | None = None) -> list[PartType]:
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


def add_distractors(kb, n: int, seed: int, types: list[PartType] | None = None,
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
        # the triples as one flat int array (s, p, o, s, p, o, ...): what add_bulk takes fastest
        flat = array("i")
        push = flat.extend
        for i in range(n):
            cls, name, affs = plans[draw(n_types)]
            iri = f"{prefix}{name}_{i}"
            k = len(terms)
            part = intern_iri(iri)
            if part != k:
                raise ValueError(f"distractor IRI {iri} exists already (same seed added twice?)")
            push((part, rdf_type, cls, part, rdf_type, named_ind))
            j = 0
            for acls in affs:
                j += 1
                aff = intern_iri(f"{prefix}a{i}_{j}")
                push((aff, rdf_type, acls, aff, rdf_type, named_ind, part, has_aff, aff))
            parts.append(part)
            by_type[name] += 1
        st.add_bulk(flat)
        del flat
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


__all__ = ["DISTRACTOR_NS", "DistractorReport", "PartType", "add_distractors", "part_types"]
