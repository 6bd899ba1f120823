"""Consistency strategies held as data (paper §5.2, Figure 5): attention (focus patterns),
prioritized selection criteria and specification methods. Loadable from the KnowRob planning
vocabulary (strategy individuals in OWL) or built in code / from the project's own format."""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from .. import vocab as V
from ..classexpr import ClassExpr, Named, Only, Some, Value
from ..errors import PlanningError
from .items import ItemKind

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

_KIND_CLASSES = {
    "ClassifyAgendaItem": (ItemKind.CLASSIFY,),
    "DecomposeAgendaItem": (ItemKind.DECOMPOSE,),
    "IntegrateAgendaItem": (ItemKind.INTEGRATE,),
    "DetachAgendaItem": (ItemKind.DETACH,),
    "PropertyAgendaItem": (ItemKind.DECOMPOSE, ItemKind.INTEGRATE),
}


@dataclass(frozen=True)
class Pattern:
    """A partial item description: item kinds, subject (individual or classes), property, domain."""

    name: str = ""
    kinds: tuple[ItemKind, ...] | None = None
    subject: int | None = None
    subject_classes: tuple = ()
    prop: int | None = None        # None means rdf:type (classify items)
    domain: ClassExpr | None = None  # None means owl:Thing


class CriterionKind(enum.Enum):
    """The selection criteria of the reference strategy (paper §5.2) and user functions."""

    INHIBITION = "inhibition"    # items popped fewer times first
    CONTINUITY = "continuity"    # items on the subject of the last step first
    DEPTH = "depth"              # deeper items first
    PATTERN = "pattern"          # items matching a pattern first
    CUSTOM = "custom"            # a function item -> number


@dataclass(frozen=True)
class Criterion:
    """A selection criterion (``kind`` a :class:`CriterionKind` or its value)."""

    kind: CriterionKind
    priority: float
    pattern: Pattern | None = None
    name: str = ""
    func: Callable | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "kind", CriterionKind(self.kind))
        except ValueError:
            raise ValueError(f"unknown selection criterion kind {self.kind!r}; one of: "
                             + ", ".join(k.value for k in CriterionKind)) from None
        if self.kind is CriterionKind.PATTERN and self.pattern is None:
            raise ValueError("a pattern criterion needs a pattern")
        if self.kind is CriterionKind.CUSTOM and self.func is None:
            raise ValueError("a custom criterion needs a function item -> number")


@dataclass(frozen=True)
class Strategy:
    name: str
    decomposable: tuple[int, ...]          # properties (and their sub-properties) that decompose
    focus: tuple[Pattern, ...]
    selection: tuple[Criterion, ...]       # sorted by priority, highest first
    perform: tuple[tuple[Pattern, str], ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "selection",
                           tuple(sorted(self.selection, key=lambda c: -c.priority)))


@dataclass(frozen=True)
class StrategyVocabulary:
    """Where a strategy vocabulary keeps its knowledge pieces (KnowRob's pl:, the project's oag:)."""

    ns: str
    subject: str            # item -> subject property used in patterns (pl:itemOf, oag:about)
    kinds: dict             # local names of item classes -> item kinds
    pattern_class: str      # the pattern class itself (not an item kind)
    priority: str
    perform: str            # strategy -> perform / specification pattern
    method: str             # perform pattern -> method individual
    decomposable: str       # root of the decomposable properties


KNOWROB_STRATEGY = StrategyVocabulary(V.PL, "itemOf", _KIND_CLASSES, "AgendaPattern", "selectionPriority",
                                      "performPattern", "perform", "decomposablePredicate")
_OAG = V.AGENDA_NS
OWLASSEMBLY_STRATEGY = StrategyVocabulary(
    _OAG, "about", {"ClassifyItem": (ItemKind.CLASSIFY,), "DecomposeItem": (ItemKind.DECOMPOSE,),
                    "IntegrateItem": (ItemKind.INTEGRATE,), "DetachItem": (ItemKind.DETACH,),
                    "PropertyItem": (ItemKind.DECOMPOSE, ItemKind.INTEGRATE)},
    "AgendaPattern", "priority", "specification", "method", "decomposableProperty")


def read_strategy(kb: KnowledgeBase, iri: str | int, voc: StrategyVocabulary) -> Strategy:
    """Read a strategy individual (reference §1.2, §1.4; agenda.ttl) into a :class:`Strategy`."""
    st, tb = kb.store, kb.tbox
    sid = kb.iri(iri) if isinstance(iri, str) else iri
    P = lambda local: kb.terms.iri(voc.ns + local)
    if not any(True for _ in st.objects(sid, kb.RDF_TYPE)):
        raise PlanningError(f"strategy {kb.qname(sid)} has no type; is it a strategy individual?")
    subject = P(voc.subject)

    def pattern(pid: int) -> Pattern:
        kinds: list[ItemKind] = []
        classes, prop, dom = [], None, None
        for t in st.objects(pid, kb.RDF_TYPE):
            if kb.terms.is_iri(t):
                if kb.text(t).startswith(voc.ns) and kb.name(t) != voc.pattern_class:
                    kinds.extend(voc.kinds.get(kb.name(t), ()))
                continue
            e = tb.expr(t)
            if type(e) is Only and e.prop == subject:
                f = e.filler
                if type(f) is Named:
                    classes.append(f)
                elif type(f) is Some or type(f) is Only:
                    prop, dom = f.prop, f.filler
                elif type(f) is Value:
                    prop, dom = f.prop, f
        subj = None
        for o in st.objects(pid, subject):
            subj = o
        return Pattern(kb.name(pid), tuple(kinds) or None, subj, tuple(classes), prop,
                       None if dom == tb.THING else dom)

    focus = [pattern(pid) for f in st.objects(sid, P("focus")) for pid in st.objects(f, P("pattern"))]
    sel = []
    for c in st.objects(sid, P("selection")):
        types = {kb.name(t) for t in st.objects(c, kb.RDF_TYPE) if kb.terms.is_iri(t)}
        pr = st.first_object(c, P(voc.priority))
        if pr is None:
            raise PlanningError(f"selection criterion {kb.qname(c)} has no priority ({voc.priority})")
        lit = kb.literal(pr)
        if lit is None:
            raise PlanningError(f"selection criterion {kb.qname(c)}: the priority {kb.text(pr)} is not a literal")
        prio = float(lit.lexical)
        if "InhibitionSelection" in types:
            sel.append(Criterion(CriterionKind.INHIBITION, prio, name=kb.name(c)))
        elif "ContinuitySelection" in types:
            sel.append(Criterion(CriterionKind.CONTINUITY, prio, name=kb.name(c)))
        elif "DepthSelection" in types:
            sel.append(Criterion(CriterionKind.DEPTH, prio, name=kb.name(c)))
        elif "PatternSelection" in types:
            pid = st.first_object(c, P("pattern"))
            if pid is None:
                raise PlanningError(f"selection {kb.qname(c)} has no pattern")
            sel.append(Criterion(CriterionKind.PATTERN, prio, pattern(pid), name=kb.name(c)))
        else:
            raise PlanningError(f"selection criterion {kb.qname(c)} has an unknown type {sorted(types)}")
    perform = []
    for pp in st.objects(sid, P(voc.perform)):
        pid = st.first_object(pp, P("pattern"))
        meth = st.first_object(pp, P(voc.method))
        if pid is not None and meth is not None:
            perform.append((pattern(pid), kb.name(meth)))
    return Strategy(kb.name(sid), (P(voc.decomposable),), tuple(focus), tuple(sel), tuple(perform))


def load_knowrob_strategy(kb: KnowledgeBase, iri: str | int) -> Strategy:
    """Read a KnowRob ``pl:AgendaStrategy`` individual."""
    return read_strategy(kb, iri, KNOWROB_STRATEGY)


def load_owlassembly_strategy(kb: KnowledgeBase, iri: str | int = _OAG + "DefaultAssemblyStrategy") -> Strategy:
    """Read an ``oag:Strategy`` individual of the project's agenda ontology."""
    return read_strategy(kb, iri, OWLASSEMBLY_STRATEGY)


def strategy_individuals(kb: KnowledgeBase) -> list[int]:
    """Strategy individuals of either vocabulary (KnowRob pl:AgendaStrategy, oag:Strategy)."""
    out: list[int] = []
    for cls in (V.PL + "AgendaStrategy", _OAG + "Strategy"):
        cid = kb.terms.find_iri(cls)
        if cid is not None:
            out.extend(x for x in kb.store.subjects(kb.RDF_TYPE, cid) if kb.terms.is_iri(x))
    return out


def load_strategy(kb: KnowledgeBase, iri: str | int) -> Strategy:
    """Load a strategy individual of either vocabulary."""
    sid = kb.iri(iri) if isinstance(iri, str) else iri
    oag = kb.terms.find_iri(_OAG + "Strategy")
    if oag is not None and sid in kb.store.subjects(kb.RDF_TYPE, oag):
        return load_owlassembly_strategy(kb, sid)
    return load_knowrob_strategy(kb, sid)
