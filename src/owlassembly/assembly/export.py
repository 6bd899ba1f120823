"""A plan's result as OWL (``owlassembly plan --export-result OUT.ttl``): the final belief state —
parts, affordances, connections, assemblages, transforms, as asserted in the knowledge base after
planning — and the action designators, in the project's vocabulary (``oa:`` and the plan
ontology ``oap:``), with the alignment to SOMA/DUL (KnowRob 2).

The document imports the models it was planned from, the plan ontology and the SOMA bridge
(``models/ontologies/soma-bridge.ttl``). What the assembly ontology's property chains derive is
written out: an assemblage's atomic parts (``oa:hasAtomicPart``, a ``dul:hasPart`` by the
bridge) and its sub-assemblages (``dul:hasPart``). Each action is also written the way SOMA describes
actions: a ``soma:PhysicalAction`` that ``dul:executesTask`` a ``soma:Assembling`` (or
``soma:Grasping``) task, ``dul:hasParticipant`` its parts, ``soma:hasExecutionState``
``soma:ExecutionState_Pending`` (planned) or ``..._Succeeded`` (executed). Loaded next to SOMA
it can be queried with SOMA's terms.

Deterministic: the triples are sorted; the action individuals are named after the root
assemblage and their index.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import pyoxigraph as ox

from ..classexpr import inv
from ..errors import OwlAssemblyError
from ..reasoning import Reasoner
from ..terms import IRI, BNode, Literal
from ..vocab import (
    AGENDA_NS,
    ASSEMBLY_ONTOLOGY,
    DUL,
    OWL,
    PLAN_NS,
    PLAN_ONTOLOGY,
    RDF,
    RDF_TYPE,
    RDFS,
    SOMA,
    SOMA_BRIDGE_ONTOLOGY,
    WELL_KNOWN_PREFIXES,
    XSD,
)
from .actions import plan_actions

if TYPE_CHECKING:
    from .planning import Plan


class ExportError(OwlAssemblyError, OSError):
    """The result could not be written."""


_XSD_INT = XSD + "integer"
_XSD_STRING = XSD + "string"


def _node(t):
    if type(t) is IRI:
        return ox.NamedNode(t.value)
    if type(t) is BNode:
        return ox.BlankNode("b" + "".join(c if c.isalnum() else "_" for c in t.label))
    if type(t) is Literal:
        if t.language:
            return ox.Literal(t.lexical, language=t.language)
        return ox.Literal(t.lexical, datatype=ox.NamedNode(t.datatype))
    raise TypeError(t)


def result_triples(plan: Plan, *, executed: bool = False) -> list[tuple]:
    """The triples of the exported result, as (s, p, o) terms (IRI, BNode, Literal), sorted."""
    kb = plan.kb
    terms, st, tb = kb.terms, kb.store, kb.tbox
    classes = set(tb.named_classes)
    props = set(tb.properties)
    meta_ns = (RDF, RDFS, OWL)
    ontologies = {kb.terms.find_iri(o) for o in kb.ontologies} - {None}
    # the individuals: typed by a named class (not the RDF/OWL vocabulary), or owl:NamedIndividual
    inds: set[int] = set()
    for s, _p, o in st.match(None, kb.RDF_TYPE, None):
        if s in classes or s in props or s in ontologies or not terms.is_iri(s) or kb.text(s).startswith(AGENDA_NS):
            continue   # (the agenda's strategies are no part of the belief state)
        if o in classes or o == tb.NAMED_INDIVIDUAL:
            inds.add(s)
    out: set[tuple] = set()
    for x in inds:
        for _s, p, o in st.match(x, None, None):
            pt = terms.term(p)
            ot = terms.term(o)
            if p == kb.RDF_TYPE:
                if o in classes or o == tb.NAMED_INDIVIDUAL:
                    out.add((terms.term(x), pt, ot))
                continue
            if type(pt) is IRI and pt.value.startswith(meta_ns):
                continue
            if type(ot) is BNode:
                continue   # anonymous structure is TBox, not belief state
            if type(ot) is IRI and o not in inds and o not in classes:
                continue   # a value that is no individual of the belief state
            out.add((terms.term(x), pt, ot))

    # what the chains of the assembly ontology derive, materialised for readers without a reasoner:
    # an assemblage's atomic parts (oa:hasAtomicPart, ⊑ dul:hasPart by the bridge) and its
    # sub-assemblages (the assemblages it links: dul:hasPart)
    r = Reasoner(kb)
    atomic = terms.find_iri(ASSEMBLY_ONTOLOGY + "#hasAtomicPart")
    linked_by = terms.find_iri(ASSEMBLY_ONTOLOGY + "#linkedByAssemblage")
    uses = terms.find_iri(ASSEMBLY_ONTOLOGY + "#usesConnection")
    if atomic is not None and uses is not None:
        for x in sorted({s for s, _p, _o in st.match(None, uses, None)} & inds):
            for v in r.values(x, atomic):
                if v in inds:
                    out.add((terms.term(x), terms.term(atomic), terms.term(v)))
            if linked_by is not None:
                for child in r.values(x, inv(linked_by)):
                    if child in inds and child != x:
                        out.add((terms.term(x), IRI(DUL + "hasPart"), terms.term(child)))

    base = kb.text(plan.root)
    onto = IRI(base + "_result")
    typ = IRI(RDF_TYPE)

    def i(v: str) -> IRI:
        return IRI(v)

    out.add((onto, typ, i(OWL + "Ontology")))
    for imp in sorted({*kb.ontologies, PLAN_ONTOLOGY, SOMA_BRIDGE_ONTOLOGY} - {ASSEMBLY_ONTOLOGY}):
        if imp.startswith("http://owlassembly.org/ontology/agenda"):
            continue   # the strategies are no part of the result
        out.add((onto, i(OWL + "imports"), i(imp)))
    plan_iri = i(base + "_plan")
    out |= {(plan_iri, typ, i(PLAN_NS + "Plan")), (plan_iri, typ, i(OWL + "NamedIndividual")),
            (plan_iri, i(PLAN_NS + "plansAssemblage"), terms.term(plan.root)),
            (plan_iri, i(PLAN_NS + "targetClass"), terms.term(plan.target)),
            (plan_iri, i(PLAN_NS + "planStatus"), Literal(plan.status.value, _XSD_STRING, None))}
    state = i(SOMA + ("ExecutionState_Succeeded" if executed else "ExecutionState_Pending"))
    word = Literal("executed" if executed else "planned", _XSD_STRING, None)
    previous: IRI | None = None

    def action(node: IRI, cls: str, task: IRI, task_cls: str, mobile) -> set:
        """What a grasp and an assembling action both say: their classes, the part they move, their
        state, and the SOMA task they execute."""
        return {(node, typ, i(PLAN_NS + cls)), (node, typ, i(OWL + "NamedIndividual")),
                (node, typ, i(SOMA + "PhysicalAction")),
                (node, i(PLAN_NS + "movesPart"), mobile),
                (node, i(PLAN_NS + "executionState"), word),
                (node, i(DUL + "hasParticipant"), mobile),
                (node, i(DUL + "executesTask"), task), (task, typ, i(SOMA + task_cls)),
                (task, typ, i(OWL + "NamedIndividual")),
                (node, i(SOMA + "hasExecutionState"), state),
                (plan_iri, i(PLAN_NS + "hasAction"), node)}

    for a in plan_actions(plan):
        act = i(f"{base}_action_{a.index}")
        task = i(f"{base}_action_{a.index}_task")
        mobile = terms.term(a.mobile)
        chain = []
        if a.grasp is not None:
            grasp = i(f"{base}_action_{a.index}_grasp")
            gtask = i(f"{base}_action_{a.index}_grasp_task")
            out |= action(grasp, "GraspAction", gtask, "Grasping", mobile)
            out |= {(grasp, i(PLAN_NS + "graspsAffordance"), terms.term(a.grasp.affordance)),
                    (act, i(PLAN_NS + "precededByGrasp"), grasp)}
            chain.append(grasp)
        chain.append(act)
        out |= action(act, "AssembleTwoParts", task, "Assembling", mobile)
        out |= {(act, i(PLAN_NS + "actionIndex"), Literal(str(a.index), _XSD_INT, None)),
                (act, i(PLAN_NS + "withConnection"), terms.term(a.connection)),
                (act, i(PLAN_NS + "establishesAssemblage"), terms.term(a.assemblage))}
        for f in a.fixed:
            out |= {(act, i(PLAN_NS + "intoPart"), terms.term(f)), (act, i(DUL + "hasParticipant"), terms.term(f))}
        for step in chain:
            if previous is not None:
                out.add((previous, i(PLAN_NS + "nextAction"), step))
            previous = step
    return sorted(out, key=lambda t: tuple(_sort_key(x) for x in t))


def _sort_key(t) -> tuple:
    if type(t) is IRI:
        return (0, t.value)
    if type(t) is BNode:
        return (1, t.label)
    return (2, t.lexical, t.datatype, t.language or "")


def result_turtle(plan: Plan, *, executed: bool = False, triples: list[tuple] | None = None) -> bytes:
    """The exported result as Turtle (see the module documentation)."""
    if triples is None:
        triples = result_triples(plan, executed=executed)
    used = {x.value for t in triples for x in t if type(x) is IRI}
    prefixes = {k: v for k, v in WELL_KNOWN_PREFIXES.items() if k in ("rdf", "rdfs", "owl", "xsd", "dul", "soma", "oap")}
    prefixes["oa"] = ASSEMBLY_ONTOLOGY + "#"
    for pfx, ns in sorted(plan.kb.prefixes.items()):
        if (pfx not in prefixes and ns not in prefixes.values() and pfx.isidentifier()
                and any(v.startswith(ns) for v in used)):
            prefixes[pfx] = ns
    data = ox.serialize([ox.Triple(_node(s), _node(p), _node(o)) for s, p, o in triples],
                        format=ox.RdfFormat.TURTLE, prefixes=prefixes)
    assert data is not None   # no output file given: the bytes are returned
    return data


def write_result(plan: Plan, path: str | os.PathLike, *, executed: bool = False) -> int:
    """Write the result to ``path`` (Turtle); returns the number of triples. The directory must exist."""
    path = os.fspath(path)
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        raise ExportError(f"cannot write {path}: the directory {d} does not exist (create it first)")
    triples = result_triples(plan, executed=executed)
    data = result_turtle(plan, triples=triples)
    try:
        with open(path, "wb") as fh:
            fh.write(data)
    except OSError as e:
        raise ExportError(f"cannot write {path}: {e.strerror}") from None
    return len(triples)


__all__ = ["ExportError", "result_triples", "result_turtle", "write_result"]
