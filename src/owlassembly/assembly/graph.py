"""A picture of a plan: the product's sub-assemblage hierarchy and the planned action order.

:func:`hierarchy` builds a :mod:`networkx` DAG of the planned result: one node per assemblage
(its connection type, the parts that go into the connection, and the index of the action that
makes it), with an edge from every sub-assemblage to the assemblage it belongs to (child →
parent). :func:`layered_layout` places the nodes bottom-up by DAG level (leaves at the bottom,
each assemblage above all its sub-assemblages; within a level sorted by IRI), so the same plan
always gives the same picture. :func:`draw` renders it with matplotlib's Agg/SVG backends,
without pyplot's global state, to ``.png``, ``.svg`` or ``.pdf``.
"""

from __future__ import annotations

import os
import textwrap
from collections.abc import Iterable
from typing import TYPE_CHECKING

import networkx as nx

from ..classexpr import Named
from ..errors import OwlAssemblyError
from .actions import plan_actions

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

FORMATS = ("png", "svg", "pdf")


class GraphError(OwlAssemblyError, ValueError):
    """The picture cannot be drawn (e.g. an unknown output format)."""


def hierarchy(plan, actions: Iterable | None = None) -> nx.DiGraph:
    """The sub-assemblage DAG of a plan's result.

    Nodes are assemblage IRIs with the attributes ``name``, ``type``, ``connection``,
    ``connection_type``, ``parts`` (short names), ``mobile``, ``fixed``, ``action`` (the 1-based
    action index, ``None`` for an assemblage no action makes), ``established``, ``specified`` and
    ``root``. Edges go from a sub-assemblage to its parent.
    """

    kb, m = plan.kb, plan.model
    acts = list(plan_actions(plan) if actions is None else actions)
    by_assemblage = {a.assemblage: a for a in acts}
    todo = list(dict.fromkeys([*(a.assemblage for a in acts), plan.root]))
    todo = [x for x in todo if m.is_assemblage(x)]
    seen: dict[int, None] = {}
    while todo:
        x = todo.pop(0)
        if x in seen:
            continue
        seen[x] = None
        todo.extend(m.subassemblages(x))
    g = nx.DiGraph(target=kb.text(plan.target), root=kb.text(plan.root), complete=plan.complete,
                   actions=len(acts))

    def short_type(x: int) -> str | None:
        ts = [t for t in m.r.most_specific_types(x) if type(t) is Named]
        return kb.name(ts[0].id) if ts else None

    for x in seen:
        c = m.connection(x)
        act = by_assemblage.get(x)
        parts = [kb.name(p) for p in m.parts(x)]
        g.add_node(kb.text(x), name=kb.name(x), type=short_type(x),
                   connection=kb.name(c) if c is not None else None,
                   connection_type=(kb.name(act.connection_type) if act is not None else
                                    short_type(c) if c is not None else None),
                   parts=parts, mobile=kb.name(act.mobile) if act is not None else None,
                   fixed=[kb.name(p) for p in act.fixed] if act is not None else [],
                   action=act.index if act is not None else None,
                   established=m.established(x), specified=m.specified(x), root=(x == plan.root))
    for x in seen:
        for b in m.subassemblages(x):
            if b in seen and b != x:
                g.add_edge(kb.text(b), kb.text(x))
    return g


def _acyclic(g: nx.DiGraph) -> tuple[nx.DiGraph, list[tuple[str, str]]]:
    """A copy without cycles (deterministically dropping the largest edge of each cycle found)."""
    h = nx.DiGraph()
    h.add_nodes_from(sorted(g.nodes))
    h.add_edges_from(sorted(g.edges))
    dropped: list[tuple[str, str]] = []
    while True:
        try:
            cyc = nx.find_cycle(h)
        except nx.NetworkXNoCycle:
            return h, dropped
        e = max((u, v) for u, v in cyc)
        h.remove_edge(*e)
        dropped.append(e)


def levels(g: nx.DiGraph) -> dict[str, int]:
    """Level 0 for assemblages without sub-assemblages, else one above the highest child."""
    h, _ = _acyclic(g)
    out: dict[str, int] = {}
    for n in nx.lexicographical_topological_sort(h):
        preds = list(h.predecessors(n))
        out[n] = 1 + max(out[p] for p in preds) if preds else 0
    return out


def layered_layout(g: nx.DiGraph, dx: float = 1.0, dy: float = 1.0) -> dict[str, tuple[float, float]]:
    """Fixed positions: y from the DAG level (bottom-up), x from the IRI order within the level,
    each level centred on x = 0."""
    lv = levels(g)
    rows: dict[int, list[str]] = {}
    for n, k in lv.items():
        rows.setdefault(k, []).append(n)
    pos: dict[str, tuple[float, float]] = {}
    for k, ns in rows.items():
        ns.sort()
        for i, n in enumerate(ns):
            pos[n] = ((i - (len(ns) - 1) / 2) * dx, k * dy)
    return pos


def _label(d: dict, width: int = 30) -> str:
    head = (f"#{d['action']}  " if d.get("action") is not None else "") + d["name"]
    lines = [head]
    if d.get("connection_type"):
        lines.append(d["connection_type"])
    if d.get("mobile"):
        lines += textwrap.wrap(f"move {d['mobile']} into {', '.join(d['fixed'])}", width)
    elif d.get("parts"):
        lines += textwrap.wrap("parts: " + ", ".join(d["parts"]), width)
    else:
        lines.append("(no connection)")
    if d.get("action") is None:
        lines.append("established before the plan" if d.get("established") else "no action")
    return "\n".join(lines)


def _colour(d: dict) -> str:
    if not d.get("specified"):
        return "#f4c7c3"          # incomplete
    if d.get("action") is None:
        return "#e0e0e0"          # there already
    return "#cfe2f3"              # made by an action


def check_output_dir(path: str | os.PathLike) -> None:
    """The directory a picture is written to must exist (it is not created)."""
    d = os.path.dirname(os.path.abspath(os.fspath(path)))
    if not os.path.isdir(d):
        raise GraphError(f"cannot write {os.fspath(path)}: the directory {d} does not exist (create it first)")


def draw(g: nx.DiGraph, path: str | os.PathLike, *, title: str | None = None, fmt: str | None = None,
         actions_text: list[str] | None = None) -> str:
    """Render the hierarchy to ``path`` (format from ``fmt`` or the file suffix)."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    path = os.fspath(path)
    fmt = (fmt or os.path.splitext(path)[1].lstrip(".")).lower()
    if fmt not in FORMATS:
        raise GraphError(f"cannot draw {path!r}: the output format must be one of {', '.join(FORMATS)} "
                         "(from the file name's suffix)")
    pos = layered_layout(g)
    nrows = 1 + max((y for _x, y in pos.values()), default=0)
    ncols = max((sum(1 for _x, y in pos.values() if y == k) for k in range(int(nrows))), default=1)
    box_w, box_h = 2.7, 1.25          # inches per node cell
    actions_text = list(actions_text or [])
    panel = 3.6
    width = max(ncols * box_w, 4.0) + panel
    height = nrows * box_h + 1.2
    fig = Figure(figsize=(width, height), dpi=100)
    left = 0.02
    right = 1.0 - panel / width - 0.01
    ax = fig.add_axes((left, 0.02, right - left, 1.0 - 0.9 / height))
    ax.set_axis_off()
    xs = [x for x, _y in pos.values()] or [0.0]
    ax.set_xlim(min(xs) - 0.55, max(xs) + 0.55)
    ax.set_ylim(-0.55, nrows - 0.45)
    boxes = {}
    for n in sorted(g.nodes):
        d = g.nodes[n]
        x, y = pos[n]
        t = ax.text(x, y, _label(d), ha="center", va="center", fontsize=7.5, family="DejaVu Sans",
                    bbox=dict(boxstyle="round,pad=0.4", fc=_colour(d),
                              ec="#b8860b" if d.get("root") else "#555555", lw=2.2 if d.get("root") else 0.8),
                    zorder=3)
        boxes[n] = t
    _h, dropped = _acyclic(g)
    for u, v in sorted(g.edges):
        # drawn after the boxes, so they are clipped at the boxes' current outlines
        ax.annotate("", xy=pos[v], xytext=pos[u], zorder=4,
                    arrowprops=dict(arrowstyle="-|>", color="#444444", lw=1.0, mutation_scale=12,
                                    linestyle="--" if (u, v) in dropped else "-",
                                    patchA=boxes[u].get_bbox_patch(), patchB=boxes[v].get_bbox_patch(),
                                    shrinkA=1, shrinkB=1,
                                    # an edge over several levels bends, to pass beside the boxes between
                                    connectionstyle=f"arc3,rad={0.3 if pos[v][1] - pos[u][1] > 1.5 else 0.0}"))
    if title:
        fig.suptitle(title, fontsize=10, y=1.0 - 0.25 / height, va="top")
    handles = [Patch(fc="#cfe2f3", ec="#555555", label="made by action #n"),
               Patch(fc="#e0e0e0", ec="#555555", label="already there"),
               Patch(fc="#f4c7c3", ec="#555555", label="not fully specified"),
               Patch(fc="white", ec="#b8860b", lw=2.2, label="planned root")]
    px = 1.0 - panel / width + 0.005
    fig.legend(handles=handles, loc="lower left", bbox_to_anchor=(px, 0.02), fontsize=7, frameon=False,
               title="arrows: sub-assemblage → assemblage", title_fontsize=7, alignment="left")
    wrapped = []
    for line in actions_text or ["(no actions)"]:
        wrapped.extend(textwrap.wrap(line, 52, subsequent_indent="     ") or [""])
    fig.text(px, 1.0 - 0.9 / height, "Action order\n\n" + "\n".join(wrapped),
             ha="left", va="top", fontsize=7, family="DejaVu Sans Mono")
    check_output_dir(path)
    meta = {"Date": None} if fmt == "svg" else ({"CreationDate": None} if fmt == "pdf" else None)
    import matplotlib

    # SVG text stays text (searchable, small); PNG/PDF are unaffected
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "owlassembly"}):
        try:
            fig.savefig(path, format=fmt, metadata=meta)
        except OSError as e:
            raise GraphError(f"cannot write {path}: {e.strerror or e}") from None
    return path


def action_lines(kb: KnowledgeBase, actions) -> list[str]:
    """One line per action: index, moved part, the parts it goes into, the connection type."""
    return [f"{a.index:2d}. {kb.name(a.mobile)} -> {', '.join(kb.name(x) for x in a.fixed)} "
            f"({kb.name(a.connection_type)})" for a in actions]


def draw_plan(plan, path: str | os.PathLike, actions: Iterable | None = None, *, title: str | None = None,
              fmt: str | None = None) -> str:
    """Draw a plan's hierarchy and action order to ``path``."""

    acts = list(plan_actions(plan) if actions is None else actions)
    g = hierarchy(plan, acts)
    kb = plan.kb
    if title is None:
        state = "complete" if plan.complete else "INCOMPLETE"
        title = (f"{kb.name(plan.target)}: {kb.name(plan.root)} ({state}), {len(acts)} action(s)")
    return draw(g, path, title=title, fmt=fmt, actions_text=action_lines(kb, acts))


__all__ = ["FORMATS", "GraphError", "action_lines", "check_output_dir", "draw", "draw_plan", "hierarchy", "layered_layout", "levels"]
