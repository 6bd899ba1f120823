"""TBox lint: modelling mistakes that can be found without a full DL reasoner.

``lint(kb)`` returns a sorted list of :class:`Finding`. The checks work on the compiled
:class:`~owlassembly.tbox.TBox` (told sub-class closure, declared ranges, disjointness axioms) and
on the raw triples for property declarations and literal values:

``disjoint-superclasses`` (error)
    a named class is (told) a sub-class of two classes declared disjoint (owl:disjointWith,
    owl:AllDisjointClasses), so it can have no instances. Reported at the most general class
    where the conflict appears (its sub-classes inherit it and are not reported again).
``disjoint-types`` (error)
    an individual is an instance of two classes declared disjoint: through its rdf:type
    assertions, the rdfs:domain of the properties it has values of and the rdfs:range of those
    it is a value of (super-properties and named inverses count), and the told super-classes of
    all of them (the OWL 2 RL rules cax-sco, prp-dom, prp-rng, prp-spo1, prp-inv and cax-dw), so
    the knowledge base is inconsistent. One finding per individual.
``filler-kind`` (error)
    a restriction stated on a class uses a filler that is disjoint with the rdfs:range of the
    property (ranges of super-properties count), e.g. ``needsAffordance only SomeConnection``
    where the range is ``Affordance`` and connections are disjoint with affordances.
``property-kind`` (error, warning for undeclared mixed use)
    a property declared as two kinds (object / datatype / annotation property: punning is not
    allowed for properties), declared as one kind and used with values of the other kind
    (restrictions and ABox triples), or undeclared and used with both literals and resources.
``datatype-range`` (error)
    a literal (a hasValue restriction or an ABox triple) whose datatype does not fit the declared
    datatype range of the property, e.g. ``"..."^^xsd:anyURI`` for an ``xsd:string`` range.
``non-simple-cardinality`` (warning)
    a cardinality restriction on a non-simple property (it has a property chain, is transitive,
    or is a super-property of such a property). OWL 2 DL forbids these; the planner's reasoner
    still evaluates them on the told property values. Not reported for the project's own
    properties (``oa:hasAtomicPart``: its chain is by design, every compiled product counts parts
    with it).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

from ..classexpr import And, Card, Named, Not, Only, Or, Restriction, Some, Value, inv
from ..reasoning.notation import expr_str
from ..terms import IRI, BNode, Literal
from ..vocab import OWL, PROJECT_ONTOLOGIES, RDF, RDFS, XSD

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

SEVERITIES = ("error", "warning")
CODES = ("datatype-range", "disjoint-superclasses", "disjoint-types", "filler-kind", "non-simple-cardinality", "property-kind")

#: datatype -> its base type (XSD built-in derivation); rdfs:Literal is the top
_XSD_BASE = {
    "integer": "decimal", "nonPositiveInteger": "integer", "negativeInteger": "nonPositiveInteger",
    "long": "integer", "int": "long", "short": "int", "byte": "short",
    "nonNegativeInteger": "integer", "positiveInteger": "nonNegativeInteger",
    "unsignedLong": "nonNegativeInteger", "unsignedInt": "unsignedLong", "unsignedShort": "unsignedInt",
    "unsignedByte": "unsignedShort",
    "normalizedString": "string", "token": "normalizedString", "language": "token", "Name": "token",
    "NMTOKEN": "token", "NCName": "Name", "ID": "NCName", "IDREF": "NCName", "ENTITY": "NCName",
    "dateTimeStamp": "dateTime",
}
#: value bounds of the integer datatypes (a literal of another integer type fits when its value does)
_INT_BOUNDS = {
    "integer": (None, None), "nonPositiveInteger": (None, 0), "negativeInteger": (None, -1),
    "long": (-2**63, 2**63 - 1), "int": (-2**31, 2**31 - 1), "short": (-2**15, 2**15 - 1), "byte": (-128, 127),
    "nonNegativeInteger": (0, None), "positiveInteger": (1, None), "unsignedLong": (0, 2**64 - 1),
    "unsignedInt": (0, 2**32 - 1), "unsignedShort": (0, 2**16 - 1), "unsignedByte": (0, 255),
}
_LITERAL_TOPS = {RDFS + "Literal", OWL + "real", RDF + "PlainLiteral"}
_MAX_LISTED = 5


@dataclass(frozen=True)
class Finding:
    """One lint finding. ``subject`` is the full IRI of the class or property it is about."""

    code: str
    severity: str  # 'error' | 'warning'
    subject: str
    message: str
    hint: str

    def to_json(self) -> dict:
        return asdict(self)


def _datatype_ancestors(dt: str) -> set[str]:
    out = {dt}
    if dt.startswith(XSD):
        local = dt[len(XSD):]
        while local in _XSD_BASE:
            local = _XSD_BASE[local]
            out.add(XSD + local)
    return out


def datatype_fits(lit_dt: str, lang: str | None, range_dt: str, lexical: str = "") -> bool:
    """Whether a literal with datatype ``lit_dt`` (language tag, lexical form) is in the datatype
    ``range_dt``: the same type or a derived one, or (integer types) a value inside the range's bounds."""
    if range_dt in _LITERAL_TOPS:
        if range_dt == OWL + "real":
            return bool(_datatype_ancestors(lit_dt) & {XSD + "decimal", XSD + "float", XSD + "double",
                                                       OWL + "real", OWL + "rational"})
        return True
    if lang:
        return range_dt in (RDF + "langString",)
    if range_dt == OWL + "rational":
        return XSD + "decimal" in _datatype_ancestors(lit_dt)
    if range_dt in _datatype_ancestors(lit_dt):
        return True
    r_local, l_anc = range_dt[len(XSD):], _datatype_ancestors(lit_dt)
    if range_dt.startswith(XSD) and r_local in _INT_BOUNDS and XSD + "integer" in l_anc:
        try:
            v = int(lexical.strip())
        except ValueError:
            return False
        lo, hi = _INT_BOUNDS[r_local]
        return (lo is None or v >= lo) and (hi is None or v <= hi)
    return False


class _Linter:
    def __init__(self, kb: KnowledgeBase) -> None:
        self.kb = kb
        self.tb = kb.tbox
        self.terms = kb.terms
        self.store = kb.store
        self.findings: list[Finding] = []
        t = self.terms
        self.type_id = kb.RDF_TYPE  # interned by every knowledge base
        self.datatype_class = t.find_iri(RDFS + "Datatype")
        annotation_property = t.find_iri(OWL + "AnnotationProperty")
        self.annotation_props = set(self.store.subjects(self.type_id, annotation_property)) \
            if annotation_property is not None else set()
        # symmetric disjointness map over class expressions
        self.disjoint: dict[object, set] = {}
        for a, b in self.tb.disjoint_pairs:
            self.disjoint.setdefault(a, set()).add(b)
            self.disjoint.setdefault(b, set()).add(a)
        self._stated: list[tuple[int, Restriction]] | None = None

    # ---------------------------------------------------------------- naming
    def q(self, tid: int) -> str:
        return self.kb.qname(tid) if self.terms.is_iri(tid) else self.kb.text(tid)

    def iri(self, tid: int) -> str:
        return self.kb.text(tid)

    def pname(self, p: int) -> str:
        return f"inverse({self.q(inv(p))})" if p < 0 else self.q(p)

    def show(self, e) -> str:
        return expr_str(self.kb, e, name=self.q, prop=self.pname)

    def listed(self, names: list[str]) -> str:
        """Sorted names, at most a few, blank nodes counted as anonymous nodes."""
        anon = {n for n in names if n.startswith("_:")}
        names = sorted(set(names) - anon)
        if anon:
            names.append(f"{len(anon)} anonymous node{'s' if len(anon) > 1 else ''}")
        if len(names) <= _MAX_LISTED:
            return ", ".join(names)
        return ", ".join(names[:_MAX_LISTED]) + f" and {len(names) - _MAX_LISTED} more"

    def add(self, code: str, severity: str, subject: int, message: str, hint: str) -> None:
        self.findings.append(Finding(code, severity, self.iri(subject), message, hint))

    # ---------------------------------------------------------------- helpers
    def is_datatype(self, e) -> bool:
        if type(e) is not Named:
            return False
        t = self.terms.term(e.id)
        if type(t) is IRI and (t.value.startswith(XSD) or t.value in _LITERAL_TOPS or
                               t.value in (RDF + "langString", RDF + "XMLLiteral", OWL + "rational")):
            return True
        return self.datatype_class is not None and (e.id, self.type_id, self.datatype_class) in self.store

    def disjoint_witness(self, a, b):
        """A pair (x, y), x ⊒ a, y ⊒ b, declared disjoint; None if there is none."""
        sb = set(self.tb.supers(b))
        for x in self.tb.supers(a):
            ys = self.disjoint.get(x)
            if ys:
                for y in ys:
                    if y in sb:
                        return x, y
        return None

    def stated(self) -> list[tuple[int, Restriction]]:
        """(named class, restriction) for every restriction a named class states directly
        (through rdfs:subClassOf / owl:equivalentClass, inside intersections/unions and nested fillers)."""
        if self._stated is not None:
            return self._stated
        tb, st = self.tb, self.store
        out: dict[tuple[int, Restriction], None] = {}

        def walk(c: int, e, seen: set) -> None:
            if e in seen:
                return
            seen.add(e)
            t = type(e)
            if t in (And, Or):
                for m in e.members:
                    walk(c, m, seen)
            elif t is Not:
                walk(c, e.arg, seen)
            elif t in (Some, Only, Card, Value):
                out[(c, e)] = None
                if t is not Value:
                    walk(c, e.filler, seen)

        for c in tb.named_classes:
            seen: set = set()
            for pred in (tb.SUBCLASS, tb.EQCLASS):
                for _, _, o in st.match(c, pred, None):
                    walk(c, tb.expr(o), seen)
            for s, _, _ in st.match(None, tb.EQCLASS, c):
                walk(c, tb.expr(s), seen)
        self._stated = list(out)
        return self._stated

    # ---------------------------------------------------------------- (1) disjoint super-classes
    def conflicts(self, c: int) -> set:
        sup = self.tb.supers(Named(c))
        ss = set(sup)
        out = set()
        for x in sup:
            for y in self.disjoint.get(x, ()):
                if y in ss:
                    out.add(frozenset((x, y)))
        return out

    def check_disjoint_superclasses(self) -> None:
        tb = self.tb
        cache: dict[int, set] = {}

        def conf(c: int) -> set:
            if c not in cache:
                cache[c] = self.conflicts(c)
            return cache[c]

        for c in tb.named_classes:
            mine = conf(c)
            if not mine:
                continue
            inherited: set = set()
            me = Named(c)
            for pred in (tb.SUBCLASS, tb.EQCLASS):
                for _, _, o in self.store.match(c, pred, None):
                    if self.terms.is_iri(o) and o != c and me not in tb.supers(Named(o)):
                        inherited |= conf(o)
            new = mine - inherited
            if not new:
                continue
            direct = [o for pred in (tb.SUBCLASS, tb.EQCLASS) for _, _, o in self.store.match(c, pred, None)]
            parts = []
            for pair in sorted(new, key=lambda p: sorted(self.show(x) for x in p)):
                xs = sorted(pair, key=self.show) if len(pair) == 2 else [next(iter(pair))] * 2
                sides = []
                for x in xs:
                    via = sorted(self.q(o) for o in direct
                                 if self.terms.is_iri(o) and o != c and x in tb.supers(Named(o)) and x != Named(o))
                    sides.append(self.show(x) + (f" (through {', '.join(via)})" if via else ""))
                parts.append(f"{sides[0]} vs {sides[1]}: {self.show(xs[0])} and {self.show(xs[1])} are declared disjoint")
            why = "; ".join(parts)
            self.add("disjoint-superclasses", "error", c,
                     f"class {self.q(c)} is a sub-class of disjoint classes ({why}), so it can have no instances",
                     "remove the wrong rdfs:subClassOf (or the disjointness axiom if the classes may overlap)")

    # ---------------------------------------------------------------- (1b) individuals
    def check_disjoint_types(self) -> None:
        tb, st, t = self.tb, self.store, self.terms
        if not self.disjoint:
            return
        classes = set(tb.named_classes)
        props = set(tb.properties)
        reasons: dict[int, dict[object, str]] = {}   # individual -> class expression -> why

        def note(x: int, e, why: str) -> None:
            if x in classes or x in props or not (t.is_iri(x) or type(t.term(x)) is BNode):
                return
            for sup in tb.supers(e):
                reasons.setdefault(x, {}).setdefault(sup, why)

        for s, _p, o in st.match(None, self.type_id, None):
            if o in classes:
                note(s, Named(o), f"rdf:type {self.q(o)}")
        for p in tb.object_properties | tb.datatype_properties:
            doms = tb.declared_domains(p)
            rngs = tb.declared_ranges(p) if p in tb.object_properties else ()
            if not doms and not rngs:
                continue
            for s, _p, o in st.match(None, p, None):
                for d in doms:
                    note(s, d, f"the domain of {self.q(p)}")
                for r in rngs:
                    note(o, r, f"the range of {self.q(p)}")
        for x in sorted(reasons, key=self.q):
            got = reasons[x]
            pairs = []
            for a in got:
                for b in self.disjoint.get(a, ()):
                    if b in got and self.show(a) < self.show(b):
                        pairs.append((a, b))
            if not pairs:
                continue
            pairs.sort(key=lambda ab: (self.show(ab[0]), self.show(ab[1])))
            why = "; ".join(f"{self.show(a)} (from {got[a]}) and {self.show(b)} (from {got[b]})"
                            for a, b in pairs[:_MAX_LISTED])
            more = f" and {len(pairs) - _MAX_LISTED} more pairs" if len(pairs) > _MAX_LISTED else ""
            self.findings.append(Finding(
                "disjoint-types", "error", self.iri(x) if t.is_iri(x) else self.q(x),
                f"individual {self.q(x)} is an instance of disjoint classes: {why}{more}; the knowledge base "
                "is inconsistent", "remove the wrong type assertion or property value (or the disjointness "
                "axiom if the classes may overlap)"))

    # ---------------------------------------------------------------- (2) filler kind
    def ranges(self, p: int) -> tuple:
        rs = self.tb.declared_ranges(p)
        if not rs and p < 0:
            rs = self.tb.declared_domains(inv(p))
        return rs

    def check_filler_kind(self) -> None:
        tb = self.tb
        for c, r in self.stated():
            if isinstance(r, Value):  # stated() holds Some, Only, Card and Value restrictions
                continue
            x = r.filler
            if x == tb.THING or self.is_datatype(x):
                continue
            for rng in self.ranges(r.prop):
                if self.is_datatype(rng) or tb.is_subclass(x, rng):
                    continue
                w = self.disjoint_witness(x, rng)
                if w is None:
                    continue
                a, b = w
                via = "" if (a == x and b == rng) else f" ({self.show(a)} is declared disjoint with {self.show(b)})"
                self.add("filler-kind", "error", c,
                         f"class {self.q(c)} has the restriction {self.show(r)}, but the filler {self.show(x)} "
                         f"is disjoint with {self.show(rng)}, the range of {self.pname(r.prop)}{via}",
                         f"use a filler that is a kind of {self.show(rng)} (for example an affordance rather "
                         "than a connection), or fix the property's rdfs:range"
                         if "ffordance" in self.show(rng) else
                         f"use a filler that is a kind of {self.show(rng)}, or fix the property's rdfs:range")
                break

    # ---------------------------------------------------------------- (3) property kind
    def check_property_kind(self) -> None:
        tb, st = self.tb, self.store
        obj, dat, ann = tb.object_properties, tb.datatype_properties, self.annotation_props
        lit_use: dict[int, list[str]] = {}
        res_use: dict[int, list[str]] = {}
        for c, r in self.stated():
            p = r.prop if r.prop >= 0 else inv(r.prop)
            if isinstance(r, Value):
                is_lit = self.terms.is_literal(r.value)
                (lit_use if is_lit else res_use).setdefault(p, []).append(self.q(c))
            elif r.filler != tb.THING:
                (lit_use if self.is_datatype(r.filler) else res_use).setdefault(p, []).append(self.q(c))
        # ABox (and any other) triples on declared object/datatype properties, and undeclared ones
        vocab = (RDF, RDFS, OWL, "http://www.w3.org/2003/11/swrl", "http://www.w3.org/2003/11/swrlb")
        preds = {p for _, p, _ in st.match(None, None, None)}
        for p in preds:
            if p in ann or self.kb.text(p).startswith(vocab):
                continue
            for s, _, o in st.match(None, p, None):
                if type(self.terms.term(o)) is Literal:
                    lit_use.setdefault(p, []).append(self.q(s))
                else:
                    res_use.setdefault(p, []).append(self.q(s))
        props = set(obj) | set(dat) | set(lit_use) | set(res_use)
        for p in sorted(props, key=self.iri):
            if not self.terms.is_iri(p):
                continue
            kinds = [k for k, s in (("an object property", obj), ("a datatype property", dat),
                                    ("an annotation property", ann)) if p in s]
            reasons = []
            severity = "error"
            if len(kinds) > 1:
                reasons.append(f"it is declared as {' and as '.join(kinds)}")
            if p in obj and p not in dat and lit_use.get(p):
                reasons.append(f"it is declared an object property but has literal values (on {self.listed(lit_use[p])})")
            if p in dat and p not in obj and res_use.get(p):
                reasons.append(f"it is declared a datatype property but has individuals or classes as values "
                               f"(on {self.listed(res_use[p])})")
            if not kinds and lit_use.get(p) and res_use.get(p):
                severity = "warning"
                reasons.append(f"it is not declared and is used with literal values (on {self.listed(lit_use[p])}) "
                               f"and with resources (on {self.listed(res_use[p])})")
            if len(kinds) > 1 and (lit_use.get(p) or res_use.get(p)):
                used = "literal values" if lit_use.get(p) and not res_use.get(p) else \
                    "resources" if res_use.get(p) and not lit_use.get(p) else "literals and resources"
                reasons.append(f"it is used with {used} (on {self.listed(lit_use.get(p, []) + res_use.get(p, []))})")
            if not reasons:
                continue
            self.add("property-kind", severity, p,
                     f"property {self.q(p)} is used both as an object and as a data property: " + "; ".join(reasons),
                     "declare it as exactly one kind (owl:DatatypeProperty for literal values, owl:ObjectProperty "
                     "for individuals) and make all its values that kind")

    # ---------------------------------------------------------------- (4) datatype range
    def check_datatype_range(self) -> None:
        tb, st = self.tb, self.store
        dt_ranges: dict[int, list[str]] = {}
        props = set(tb.datatype_properties) | set(tb.object_properties) | set(tb.properties)
        for p in props:
            if p < 0 or not self.terms.is_iri(p):
                continue
            rs = [self.kb.text(r.id) for r in tb.declared_ranges(p) if self.is_datatype(r)]
            if rs:
                dt_ranges[p] = rs
        if not dt_ranges:
            return
        bad: dict[tuple[int, str], list[str]] = {}

        def check(p: int, lit_id: int, where: str) -> None:
            lit = self.terms.term(lit_id)
            if type(lit) is not Literal:
                return
            for rdt in dt_ranges[p]:
                if not datatype_fits(lit.datatype, lit.language, rdt, lit.lexical):
                    shown = f"@{lit.language}" if lit.language else self._short(lit.datatype)
                    bad.setdefault((p, shown), []).append(where)
                    return

        for c, r in self.stated():
            if type(r) is Value and r.prop in dt_ranges:
                check(r.prop, r.value, self.q(c))
        for p in dt_ranges:
            for s, _, o in st.match(None, p, None):
                check(p, o, self.q(s))
        for (p, shown), where in bad.items():
            rng = " and ".join(self._short(x) for x in dt_ranges[p])
            self.add("datatype-range", "error", p,
                     f"property {self.q(p)} has the datatype range {rng}, but {len(where)} value(s) are typed "
                     f"{shown} (on {self.listed(where)})",
                     f"type the values as {rng}, or change the rdfs:range of {self.q(p)} to cover {shown}")

    def _short(self, dt: str) -> str:
        for ns, pfx in ((XSD, "xsd:"), (RDF, "rdf:"), (RDFS, "rdfs:"), (OWL, "owl:")):
            if dt.startswith(ns):
                return pfx + dt[len(ns):]
        return dt

    # ---------------------------------------------------------------- (5) non-simple cardinality
    def non_simple_reason(self, p: int) -> str | None:
        tb = self.tb
        base = inv(p) if p < 0 else p
        forms = [base] + [q for q in tb.named_inverses(base)]
        for f in forms:
            for q in tb.subprops(f):
                qq = inv(q) if q < 0 else q
                what = None
                if tb.chain(qq) is not None:
                    what = "has a property chain"
                elif qq in tb.transitive:
                    what = "is transitive"
                if what:
                    if qq == base:
                        return f"it {what}"
                    if qq == f:
                        return f"its inverse {self.q(qq)} {what}"
                    return f"its sub-property {self.q(qq)} {what}"
        return None

    def check_non_simple_cardinality(self) -> None:
        by_prop: dict[int, list[str]] = {}
        examples: dict[int, str] = {}
        reason_of: dict[int, str] = {}
        for c, r in self.stated():
            if type(r) is not Card:
                continue
            base = inv(r.prop) if r.prop < 0 else r.prop
            if base not in reason_of:
                own = self.iri(base).startswith(PROJECT_ONTOLOGIES)   # by design, see the module doc
                reason_of[base] = "" if own else (self.non_simple_reason(r.prop) or "")
            if not reason_of[base]:
                continue
            by_prop.setdefault(base, []).append(self.q(c))
            examples.setdefault(base, f"{self.q(c)} ⊑ {self.show(r)}")
        for p, where in by_prop.items():
            self.add("non-simple-cardinality", "warning", p,
                     f"property {self.q(p)} is not simple ({reason_of[p]}) but is used in {len(where)} cardinality "
                     f"restriction(s) (on {self.listed(where)}; e.g. {examples[p]}); OWL 2 DL does not allow this, "
                     "the planner's reasoner still evaluates them on the told values",
                     f"restrict a simple sub-property instead (one without a chain or transitivity), or drop the "
                     f"chain/transitivity of {self.q(p)} if the counts matter")

    # ---------------------------------------------------------------- run
    def run(self) -> list[Finding]:
        self.check_disjoint_superclasses()
        self.check_disjoint_types()
        self.check_filler_kind()
        self.check_property_kind()
        self.check_datatype_range()
        self.check_non_simple_cardinality()
        return sorted(set(self.findings), key=lambda f: (f.code, f.subject, f.message))


def lint(kb: KnowledgeBase) -> list[Finding]:
    """Lint the TBox (and the literal values of the ABox) of a loaded knowledge base.

    Findings are sorted by code, then subject IRI, then message.
    """
    return _Linter(kb).run()


def count_by_severity(findings: list[Finding]) -> dict[str, int]:
    out = {s: 0 for s in SEVERITIES}
    for f in findings:
        out[f.severity] = out.get(f.severity, 0) + 1
    return out
