"""Printing class expressions and explanations in the paper's (Manchester-like) notation."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from ..classexpr import And, Card, Named, Not, OneOf, Only, Or, Some, Value, inv
from .explain import Classify, Detach, Individual, Individuals, Specify

if TYPE_CHECKING:
    from ..kb import KnowledgeBase


def prop_str(kb: KnowledgeBase, p: int) -> str:
    return kb.name(p) if p >= 0 else kb.name(inv(p)) + "⁻"


def expr_str(kb: KnowledgeBase, e, top: bool = True, *, name: Callable[[int], str] | None = None,
             prop: Callable[[int], str] | None = None) -> str:
    """A class expression in the paper's (Manchester-like) notation. ``name`` prints a term
    (default ``kb.name``), ``prop`` a property, ``~p`` being the inverse of ``p`` (default
    :func:`prop_str`): ``lint`` passes qualified names and ``inverse(p)``."""
    nm = name or kb.name
    pr = prop or (lambda p: prop_str(kb, p) if name is None else (nm(p) if p >= 0 else nm(inv(p)) + "⁻"))

    def go(e, top: bool) -> str:
        t = type(e)
        if t is int:
            return nm(e)
        if t is Named or t is Individual:
            return nm(e.id)
        if t is Individuals:
            return "[" + ", ".join(nm(i) for i in e.ids) + "]"
        if t is And or t is Or:
            s = (" and " if t is And else " or ").join(go(m, False) for m in e.members)
            return s if top else f"({s})"
        if t is Not:
            return "not " + go(e.arg, False)
        if t is OneOf:
            return "{" + ", ".join(nm(i) for i in e.items) + "}"
        if t is Some:
            s = f"{pr(e.prop)} some {go(e.filler, False)}"
        elif t is Only:
            s = f"{pr(e.prop)} only {go(e.filler, False)}"
        elif t is Value:
            s = f"{pr(e.prop)} value {nm(e.value)}"
        elif t is Card:
            f = "" if e.filler == Named(kb.tbox.THING_ID) else " " + go(e.filler, False)
            if e.max is not None and e.min == e.max:
                s = f"{pr(e.prop)} exactly {e.min}{f}"
            elif e.max is None:
                s = f"{pr(e.prop)} min {e.min}{f}"
            elif e.min == 0:
                s = f"{pr(e.prop)} max {e.max}{f}"
            else:
                s = f"{pr(e.prop)} min {e.min}{f} and {pr(e.prop)} max {e.max}{f}"
        else:
            return str(e)
        return s if top else f"({s})"

    return go(e, top)


def explanation_str(kb: KnowledgeBase, x) -> str:
    t = type(x)
    if t is Classify:
        return f"classify({kb.name(x.subject)}, {expr_str(kb, x.cls)})"
    if t is Specify:
        return f"specify({kb.name(x.subject)}, {prop_str(kb, x.prop)}, {expr_str(kb, x.domain)}, {x.count})"
    if t is Detach:
        return f"detach({kb.name(x.subject)}, {prop_str(kb, x.prop)}, {expr_str(kb, x.value)}, {x.count})"
    return str(x)


def expr_json(kb: KnowledgeBase, e):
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
