"""A closed-world baseline: the same plane assembly as a classical planning problem, solved by Fast
Downward through unified-planning (optional extra ``bench``), with the same distractor parts.

This is what a user might try instead of the OWL planner: enumerate the product's structure by
hand (here: taken from our own plan at n = 0, so both solve the same task) and let a classical
planner pick the parts. The model, at part level:

* objects: every part individual of a concrete part type (the initial state's and the
  distractors, the very individuals :func:`~owlassembly.bench.distractors.add_distractors`
  asserts), one object per part type, one *slot* per part the product uses, one *connection*
  per assemblage the plan created;
* ``bind(?s ?p ?t)``: a free part ``?p`` of type ``?t`` fills the open slot ``?s`` of type ``?t``;
* ``connect(?c)``: every slot of connection ``?c`` is filled and every sub-assemblage's
  connection is made (a universally quantified precondition);
* goal: every connection made.

Affordances, grasps and the open-world reasoning are not modelled (that is the point of the
comparison); the planner still has to ground one ``bind`` per (slot, part of its type), which is
what grows with the distractors. Nothing is downloaded at run time: the planner binary ships in
the ``up-fast-downward`` wheel.
"""

from __future__ import annotations

import sys
import time

from ..assembly.planning import plan
from .distractors import add_distractors, part_types
from .harness import Progress, _type_name, load_model


def _require():
    try:
        import unified_planning.shortcuts as S
        import up_fast_downward  # noqa: F401  (registers the "fast-downward" engine)
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("the PDDL baseline needs unified-planning and up-fast-downward, in the optional "
                          "extra 'bench': pip install 'owlassembly[bench]'") from e
    return S


def product_structure(model: str, knowrob=None) -> dict:
    """Slots (part type per used part), connections (their slots) and precedences, from our plan
    of the model's target with no distractors."""
    kb, target, strategy, _ns = load_model(model, knowrob)
    p = plan(kb, target, strategy=strategy)
    m = p.model
    conns = [a for a in dict.fromkeys([*p.created, p.root]) if m.is_assemblage(a)]
    slots: dict[int, str] = {}
    needs: dict[str, list[str]] = {}
    before: list[tuple[str, str]] = []
    name = {a: f"c{i}_{kb.name(a)}" for i, a in enumerate(conns)}
    for a in conns:
        needs[name[a]] = []
        for part in m.parts(a):
            slots.setdefault(part, _type_name(p, part))
            needs[name[a]].append(f"s_{kb.name(part)}")
        for b in m.subassemblages(a):
            if b in name:
                before.append((name[b], name[a]))
    return {"slots": {f"s_{kb.name(x)}": t for x, t in slots.items()}, "needs": needs, "before": before,
            "complete": bool(p.complete)}


def part_objects(model: str, n: int, seed: int, knowrob=None) -> list[tuple[str, str]]:
    """(part name, part type) of every part of a concrete type: the initial state's and n distractors."""
    kb, _t, _s, ns = load_model(model, knowrob)
    types = part_types(kb, ns)
    add_distractors(kb, n, seed, types)
    out = []
    for pt in types:
        for x in kb.store.subjects(kb.RDF_TYPE, pt.cls):
            out.append((kb.name(x), pt.name))
    return out


def build_problem(structure: dict, parts: list[tuple[str, str]]):
    S = _require()
    Part, PType, Slot, Conn = (S.UserType(x) for x in ("Part", "PType", "Slot", "Conn"))
    is_a = S.Fluent("is_a", S.BoolType(), p=Part, t=PType)
    slot_type = S.Fluent("slot_type", S.BoolType(), s=Slot, t=PType)
    free = S.Fluent("free", S.BoolType(), p=Part)
    bound = S.Fluent("bound", S.BoolType(), s=Slot)
    needs = S.Fluent("needs", S.BoolType(), c=Conn, s=Slot)
    before = S.Fluent("before", S.BoolType(), a=Conn, b=Conn)
    done = S.Fluent("done", S.BoolType(), c=Conn)

    bind = S.InstantaneousAction("bind", s=Slot, p=Part, t=PType)
    s, p, t = bind.parameters
    bind.add_precondition(slot_type(s, t))
    bind.add_precondition(is_a(p, t))
    bind.add_precondition(free(p))
    bind.add_precondition(S.Not(bound(s)))
    bind.add_effect(bound(s), True)
    bind.add_effect(free(p), False)

    connect = S.InstantaneousAction("connect", c=Conn)
    (c,) = connect.parameters
    vs, vc = S.Variable("vs", Slot), S.Variable("vc", Conn)
    connect.add_precondition(S.Forall(S.Implies(needs(c, vs), bound(vs)), vs))
    connect.add_precondition(S.Forall(S.Implies(before(vc, c), done(vc)), vc))
    connect.add_precondition(S.Not(done(c)))
    connect.add_effect(done(c), True)

    pb = S.Problem("plane_assembly")
    for f in (is_a, slot_type, free, bound, needs, before, done):
        pb.add_fluent(f, default_initial_value=False)
    pb.add_action(bind)
    pb.add_action(connect)
    types: dict[str, object] = {}
    for _n, ty in parts:
        types.setdefault(ty, S.Object(f"t_{ty}", PType))
    for ty in structure["slots"].values():
        types.setdefault(ty, S.Object(f"t_{ty}", PType))
    pb.add_objects(types.values())
    slot_objs = {k: S.Object(k, Slot) for k in structure["slots"]}
    conn_objs = {k: S.Object(k, Conn) for k in structure["needs"]}
    part_objs = [(S.Object(f"p_{nm}", Part), ty) for nm, ty in parts]
    pb.add_objects(slot_objs.values())
    pb.add_objects(conn_objs.values())
    pb.add_objects(o for o, _ty in part_objs)
    for o, ty in part_objs:
        pb.set_initial_value(is_a(o, types[ty]), True)
        pb.set_initial_value(free(o), True)
    for k, ty in structure["slots"].items():
        pb.set_initial_value(slot_type(slot_objs[k], types[ty]), True)
    for ck, ss in structure["needs"].items():
        for sk in ss:
            pb.set_initial_value(needs(conn_objs[ck], slot_objs[sk]), True)
    for a, b in structure["before"]:
        pb.set_initial_value(before(conn_objs[a], conn_objs[b]), True)
    for co in conn_objs.values():
        pb.add_goal(done(co))
    return pb


def solve(problem, timeout: float | None = None) -> dict:
    S = _require()
    from unified_planning.engines import PlanGenerationResultStatus as St
    S.get_environment().credits_stream = None
    t0 = time.perf_counter()
    with S.OneshotPlanner(name="fast-downward") as planner:
        res = planner.solve(problem, timeout=timeout)
    dt = time.perf_counter() - t0
    ok = res.status in (St.SOLVED_SATISFICING, St.SOLVED_OPTIMALLY)
    return {"solve_s": dt, "status": res.status.name, "solved": ok,
            "plan_length": len(res.plan.actions) if ok and res.plan is not None else None}


def run_pddl_once(model: str, n: int, seed: int, knowrob=None, structure: dict | None = None,
                  timeout: float | None = None) -> dict:
    t0 = time.perf_counter()
    structure = structure or product_structure(model, knowrob)
    parts = part_objects(model, n, seed, knowrob)
    t1 = time.perf_counter()
    pb = build_problem(structure, parts)
    t2 = time.perf_counter()
    rec: dict = {"bench": "pddl", "model": model, "n": n, "seed": seed, "parts": len(parts),
           "slots": len(structure["slots"]), "connections": len(structure["needs"]),
           "prepare_s": t1 - t0, "build_s": t2 - t1}
    rec.update(solve(pb, timeout))
    rec["total_s"] = rec["build_s"] + rec["solve_s"]
    return rec


def pddl_suite(models, sizes, repeat: int, seed: int, knowrob=None, timeout: float | None = 300.0,
               progress: bool = True) -> list[dict]:
    _require()
    jobs = [(m, n, r) for m in models for n in sizes for r in range(repeat)]
    bar = Progress(len(jobs), "pddl") if progress else None
    out: list[dict] = []
    structures: dict[str, dict] = {}
    skip: set[str] = set()
    for m, n, r in jobs:
        if m in skip:
            continue
        st = structures.setdefault(m, product_structure(m, knowrob))
        rec = run_pddl_once(m, n, seed + r, knowrob, st, timeout)
        rec["rep"] = r
        out.append(rec)
        if bar:
            bar.update(f"{m} n={n} rep {r}: build {rec['build_s']:.2f}s solve {rec['solve_s']:.2f}s {rec['status']}")
        if not rec["solved"]:
            print(f"pddl: {m} n={n} not solved ({rec['status']}); larger sizes skipped", file=sys.stderr)
            skip.add(m)
    return out


def pddl_table(records: list[dict]) -> str:
    import statistics
    rows: dict[tuple, list[dict]] = {}
    for r in records:
        rows.setdefault((r["model"], r["n"]), []).append(r)
    lines = ["| model | n | runs | parts | median build s | median solve s | median total s | plan length | solved |",
             "|---|---|---|---|---|---|---|---|---|"]
    for (m, n), rs in rows.items():
        def med(k: str, rs: list[dict] = rs) -> float:
            return statistics.median(x[k] for x in rs)
        lines.append(f"| {m} | {n} | {len(rs)} | {rs[0]['parts']} | {med('build_s'):.2f} | {med('solve_s'):.2f} | "
                     f"{med('total_s'):.2f} | {rs[0]['plan_length']} | {sum(x['solved'] for x in rs)}/{len(rs)} |")
    return "\n".join(lines)


__all__ = ["build_problem", "part_objects", "pddl_suite", "pddl_table", "product_structure", "run_pddl_once",
           "solve"]
