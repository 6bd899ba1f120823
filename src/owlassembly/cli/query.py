"""``owlassembly query``, ``owlassembly actions`` and ``owlassembly graph``.

All three read ontology files (``FILE... --package-path DIR``) or, when no file is given, a
bundled product (``--product plane|car``, default plane), like ``owlassembly plan``.

* ``query KIND ...`` answers one of the paper's belief-state queries (§3, §7) as text or
  ``--format json``. With ``--plan`` the target (``--target``, default: the bundled product's) is
  planned first and the query runs against the final belief state: every planned assemblage
  counts as established (for ``grasp``: those whose actions come before the connection's own).
  ``@root`` names the planned root assemblage.
* ``actions`` plans and prints the action designators (the paper's Figure 6 notation; JSON: the
  designators under ``actions``).
* ``graph -o OUT.svg|OUT.png`` plans and draws the sub-assemblage hierarchy and the action order.

Exit codes: 0 answered / written, 1 bad input (unknown IRI, not an assemblage, parts not
connected, ...), 2 usage error, 3 (``actions`` only) the plan is incomplete.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..assembly import AssemblyModel
from ..assembly import queries as Q
from ..assembly.actions import plan_actions
from ..assembly.beliefs import AssemblyBeliefs
from ..assembly.planning import plan
from ..assembly.queries import final_state_established
from ..errors import PlanningError, UnknownTermError
from ..models.sources import require_target
from .common import EXIT_OK, EXIT_USAGE, Command, add_source_args, load_from_args

if TYPE_CHECKING:
    from ..assembly.model import AssemblyModel
    from ..assembly.planning import Plan
    from ..kb import KnowledgeBase

EXIT_INCOMPLETE = 3
ROOT = "@root"


@dataclass
class State:
    kb: KnowledgeBase
    model: AssemblyModel
    plan: Plan | None = None
    actions: list = field(default_factory=list)

    @property
    def established(self) -> frozenset[int]:
        return final_state_established(self.actions)

    def info(self) -> dict:
        if self.plan is None:
            return {"planned": False}
        kb, p = self.kb, self.plan
        return {"planned": True, "target": kb.text(p.target), "root": kb.text(p.root), "complete": p.complete,
                "actions": len(self.actions)}


def _plan(args, kb, target, strategy):

    p = plan(kb, target, strategy=strategy, max_steps=args.max_steps)
    try:
        acts = plan_actions(p) if (p.complete or p.steps) else []
    except PlanningError:
        acts = []
    return p, acts


def prepare(args: argparse.Namespace, *, do_plan: bool) -> State:
    loaded = load_from_args(args)
    kb = loaded.kb
    if not do_plan:
        return State(kb, AssemblyModel(kb))
    target, strategy = require_target(loaded), loaded.strategy
    p, acts = _plan(args, kb, target, strategy)
    return State(kb, p.model, p, acts)


def resolve(state: State, name: str, planned: bool) -> int:
    if name == ROOT:
        if state.plan is None:
            raise UnknownTermError(name, "individual", hint="@root names the planned root: add --plan")
        return state.plan.root
    try:
        return state.kb.iri(name)
    except UnknownTermError as e:
        if planned:
            raise
        raise UnknownTermError(name, "IRI", hint="planned assemblages and connections exist only with --plan"
                               ) from e


def _emit(args, state: State, answer) -> int:
    kb = state.kb
    if args.format == "json":
        data = answer.to_json(kb)
        data["state"] = state.info()
        json.dump(data, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        for line in answer.lines(kb):
            print(line)
    return EXIT_OK


# ---------------------------------------------------------------------------------- query
_KINDS = {
    "parts": ("parts contained in an assemblage (directly, or --recursive through its sub-assemblages)",
              ["ASSEMBLAGE"]),
    "connected": ("parts (possibly indirectly) connected to a part through established connections", ["PART"]),
    "transform": ("the transform between two connected parts (pose of the second in the first's frame)",
                  ["PART", "OTHER"]),
    "affordances": ("the assembly affordances used in an assemblage, with their parts", ["ASSEMBLAGE"]),
    "incomplete": ("incomplete sub-assemblages of an assemblage (recursively)", ["ASSEMBLAGE"]),
    "why": ("why an assemblage is incomplete (unsatisfied restrictions, satisfied-up-to statements)",
            ["ASSEMBLAGE"]),
    "grasp": ("whether and how a part can be grasped for a connection (a connection, its assemblage or "
              "a connection class)", ["PART", "CONNECTION"]),
}


def _setup_query(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="kind", metavar="KIND", required=True)
    for kind, (help_, args) in _KINDS.items():
        p = sub.add_parser(kind, help=help_, description=help_)
        for a in args:
            p.add_argument(a.lower(), metavar=a, help=f"{a.lower()} (IRI, prefix:Name, unique local name"
                           + (", or @root with --plan)" if a == "ASSEMBLAGE" else ")"))
        add_source_args(p)
        p.add_argument("--plan", action="store_true",
                       help="plan the target first, then query the final belief state")
        if kind in ("parts", "affordances"):
            p.add_argument("--recursive", action="store_true", help="also through the sub-assemblages")
        if kind in ("connected", "transform"):
            p.add_argument("--through-fixtures", action="store_true",
                           help="also follow connections to fixtures (holders)")


def _run_query(args: argparse.Namespace) -> int:
    """Belief-state queries (paper §3): parts, connected, transform, affordances, incomplete, why, grasp."""

    st = prepare(args, do_plan=args.plan)
    m, kind = st.model, args.kind

    def ind(attr: str) -> int:
        return resolve(st, getattr(args, attr), args.plan)

    ans: object  # one of the query answers (each has to_json and text)
    if kind == "parts":
        ans = Q.parts(m, ind("assemblage"), recursive=args.recursive)
    elif kind == "connected":
        ans = Q.connected_parts(m, ind("part"), through_fixtures=args.through_fixtures, established=st.established)
    elif kind == "transform":
        beliefs = AssemblyBeliefs(m)
        beliefs.apply_actions(st.actions)
        ans = Q.part_transform(m, ind("part"), ind("other"), established=st.established, actions=st.actions,
                               through_fixtures=args.through_fixtures, beliefs=beliefs)
    elif kind == "affordances":
        ans = Q.used_affordances(m, ind("assemblage"), recursive=args.recursive)
    elif kind == "incomplete":
        ans = Q.incomplete_subassemblages(m, ind("assemblage"))
    elif kind == "why":
        ans = Q.why_incomplete(m, ind("assemblage"))
    else:  # grasp
        part = ind("part")
        conn = Q.resolve_connection(m, part, ind("connection"))
        est, _act = Q.state_before(st.actions, conn) if st.actions else (frozenset(), None)
        ans = Q.grasp_options(m, part, conn, established=est)
    return _emit(args, st, ans)




# ---------------------------------------------------------------------------------- actions
def _setup_actions(parser: argparse.ArgumentParser) -> None:
    add_source_args(parser)


def _run_actions(args: argparse.Namespace) -> int:
    """Plan a target and print the action designators in execution order (Figure 6 notation)."""
    st = prepare(args, do_plan=True)
    kb, p = st.kb, st.plan
    assert p is not None, "prepare(do_plan=True) plans"
    if args.format == "json":
        json.dump({**st.info(), "actions": [a.to_json(kb) for a in st.actions]}, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        for a in st.actions:
            print(f"{a.index}. {a.designator(kb)}")
        if not st.actions:
            print("no actions")
    if not p.complete:
        print(p.verdict(), file=sys.stderr)
        return EXIT_INCOMPLETE
    return EXIT_OK




# ---------------------------------------------------------------------------------- graph
def _setup_graph(parser: argparse.ArgumentParser) -> None:
    add_source_args(parser)
    parser.add_argument("-o", "--output", required=True, metavar="OUT",
                        help="the picture to write: OUT.svg, OUT.png or OUT.pdf")
    parser.add_argument("--title", help="the picture's title (default: target, root, verdict)")


def _run_graph(args: argparse.Namespace) -> int:
    """Draw the planned sub-assemblage hierarchy and action order to an SVG/PNG file."""
    import os

    from ..assembly.graph import FORMATS, check_output_dir, draw_plan

    ext = os.path.splitext(args.output)[1].lstrip(".").lower()
    if ext not in FORMATS:
        print(f"error: the output file must end in one of: {', '.join('.' + f for f in FORMATS)}", file=sys.stderr)
        return EXIT_USAGE
    check_output_dir(args.output)  # before planning: the directory is not created
    st = prepare(args, do_plan=True)
    assert st.plan is not None, "prepare(do_plan=True) plans"
    path = draw_plan(st.plan, args.output, st.actions, title=args.title)
    if args.format == "json":
        json.dump({**st.info(), "output": path}, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        print(f"wrote {path} ({len(st.actions)} action(s); {st.plan.verdict().splitlines()[0]})")
    return EXIT_OK

COMMANDS = [Command("query", _setup_query, _run_query), Command("actions", _setup_actions, _run_actions), Command("graph", _setup_graph, _run_graph)]
