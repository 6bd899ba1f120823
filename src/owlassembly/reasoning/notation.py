"""Printing class expressions and explanations in the paper's (Manchester-like) notation."""

from __future__ import annotations

from ..classexpr import And, Card, Named, Not, OneOf, Only, Or, Some, Value, inv
from .explain import Classify, Detach, Individual, Individuals, Specify


def prop_str(kb, p: int) -> str:
    return kb.name(p) if p >= 0 else kb.name(inv(p)) + "⁻"


def expr_str(kb, e, top: bool = True) -> str:
    t = type(e)
    if t is int:
        return kb.name(e)
    if t is Named:
        return kb.name(e.id)
    if t is Individual:
        return kb.name(e.id)
    if t is Individuals:
        return "[" + ", ".join(kb.name(i) for i in e.ids) + "]"
    if t is And or t is Or:
        s = (" and " if t is And else " or ").join(expr_str(kb, m, False) for m in e.members)
        return s if top else f"({s})"
    if t is Not:
        return "not " + expr_str(kb, e.arg, False)
    if t is OneOf:
        return "{" + ", ".join(kb.name(i) for i in e.items) + "}"
    if t is Some:
        s = f"{prop_str(kb, e.prop)} some {expr_str(kb, e.filler, False)}"
    elif t is Only:
        s = f"{prop_str(kb, e.prop)} only {expr_str(kb, e.filler, False)}"
    elif t is Value:
        s = f"{prop_str(kb, e.prop)} value {kb.name(e.value)}"
    elif t is Card:
        f = "" if e.filler == Named(kb.tbox.THING_ID) else " " + expr_str(kb, e.filler, False)
        if e.max is not None and e.min == e.max:
            s = f"{prop_str(kb, e.prop)} exactly {e.min}{f}"
        elif e.max is None:
            s = f"{prop_str(kb, e.prop)} min {e.min}{f}"
        elif e.min == 0:
            s = f"{prop_str(kb, e.prop)} max {e.max}{f}"
        else:
            s = f"{prop_str(kb, e.prop)} min {e.min}{f} and {prop_str(kb, e.prop)} max {e.max}{f}"
    else:
        return str(e)
    return s if top else f"({s})"


def explanation_str(kb, x) -> str:
    t = type(x)
    if t is Classify:
        return f"classify({kb.name(x.subject)}, {expr_str(kb, x.cls)})"
    if t is Specify:
        return f"specify({kb.name(x.subject)}, {prop_str(kb, x.prop)}, {expr_str(kb, x.domain)}, {x.count})"
    if t is Detach:
        return f"detach({kb.name(x.subject)}, {prop_str(kb, x.prop)}, {expr_str(kb, x.value)}, {x.count})"
    return str(x)


def expr_json(kb, e):
    """A JSON-able structure for a class expression (IRIs as full strings)."""
    t = type(e)
    if t is Named:
        return kb.text(e.id)
    if t in (Individual,):
        return {"individual": kb.text(e.id)}
    if t is Individuals:
        return {"individuals": [kb.text(i) for i in e.ids]}
    if t is And:
        return {"and": [expr_json(kb, m) for m in e.members]}
    if t is Or:
        return {"or": [expr_json(kb, m) for m in e.members]}
    if t is Not:
        return {"not": expr_json(kb, e.arg)}
    if t is OneOf:
        return {"oneOf": [kb.text(i) for i in e.items]}

    def pj(p):
        return kb.text(p) if p >= 0 else {"inverse": kb.text(inv(p))}
    if t is Some:
        return {"some": pj(e.prop), "filler": expr_json(kb, e.filler)}
    if t is Only:
        return {"only": pj(e.prop), "filler": expr_json(kb, e.filler)}
    if t is Value:
        return {"value": pj(e.prop), "individual": kb.text(e.value)}
    if t is Card:
        return {"card": pj(e.prop), "min": e.min, "max": e.max, "filler": expr_json(kb, e.filler)}
    return str(e)
