"""The Figure 7 harness (paper §7): distractor runs (left panel) and goal runs (right panel).

Every distractor run is a fresh process (``python -m owlassembly.bench.harness one ...``), so its
load time, plan time and peak resident memory are its own; goal runs share a process but each
plans on a freshly loaded knowledge base. Records are plain dicts (one per run), written as JSON by
the ``bench`` command; :mod:`owlassembly.bench.plot` draws them.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from ..assembly.planning import plan
from ..assembly.vocabulary import detect
from ..classexpr import Named
from ..models import KNOWROB_PLANE_FILE, KNOWROB_PLANE_NS, KNOWROB_PLANE_TARGET, PRODUCTS
from ..models.sources import load_source
from ..ontology import locations
from .distractors import add_distractors, part_types

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

KNOWROB_FILE, KNOWROB_TARGET, KNOWROB_NS = KNOWROB_PLANE_FILE, KNOWROB_PLANE_TARGET, KNOWROB_PLANE_NS
BUNDLED = ("plane",)
MODELS = ("knowrob", *BUNDLED)


# ---------------------------------------------------------------------------------- loading
def knowrob_root() -> Path:
    """The KnowRob location (:func:`owlassembly.ontology.locations.knowrob_root`), else the first
    default package path."""
    root = locations.knowrob_root()
    return root if root is not None else Path(locations.default_package_paths()[0])


def load_model(model: str, knowrob: str | os.PathLike | None = None):
    """``(kb, target IRI, strategy IRI or None, namespace of the product's classes)``; the TBox is
    compiled here (it is part of loading, not of planning)."""
    if model == "knowrob":
        root = Path(knowrob) if knowrob else knowrob_root()
        loaded = load_source([root / KNOWROB_FILE], package_paths=[str(root)], target=KNOWROB_TARGET)
        ns = KNOWROB_NS
    elif model in BUNDLED:
        loaded = load_source(product=model)
        ns = PRODUCTS[model]
    else:
        raise ValueError(f"unknown model {model!r}; known: {', '.join(MODELS)}")
    return loaded.kb, loaded.target, loaded.strategy, ns


# ---------------------------------------------------------------------------------- results
def _type_name(plan, x: int) -> str:
    ts = plan.model.r.most_specific_types(x)
    named = [t for t in ts if type(t) is Named]
    return plan.kb.name(named[0].id) if named else "?"


def structure_signature(plan) -> list:
    """Sorted ``[assemblage type, connection type, sorted part types]`` of the assemblages the plan
    created (and its root): equal signatures mean structurally identical products."""
    m = plan.model
    created = set(plan.created) | {plan.root}
    out = []
    for a in created:
        if not m.is_assemblage(a):
            continue
        c = m.connection(a)
        out.append([_type_name(plan, a), _type_name(plan, c) if c is not None else None,
                     sorted(_type_name(plan, p) for p in m.parts(a))])
    return sorted(out, key=json.dumps)


def signature_hash(sig: list) -> str:
    return hashlib.sha1(json.dumps(sig, sort_keys=True).encode()).hexdigest()[:12]


def peak_rss_mb() -> float:
    """Peak resident set size of this process so far (Linux reports KiB)."""
    r = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return r / 1024 if sys.platform != "darwin" else r / 2 ** 20


def machine() -> dict:
    return {"nproc": os.cpu_count(), "python": platform.python_version(), "platform": platform.platform(),
            "processor": platform.processor() or platform.machine()}


def _plan_fields(p) -> dict:
    asserted = sum(len(s.asserted) for s in p.steps)
    retracted = sum(len(s.retracted) for s in p.steps)
    return {"plan_s": p.timing["plan_s"], "steps": len(p.steps), "transactions": asserted + retracted,
            "asserted": asserted, "retracted": retracted, "complete": bool(p.complete), "reused": bool(p.reused)}


# ---------------------------------------------------------------------------------- one run
def run_distractors_once(model: str, n: int, seed: int, knowrob=None, freeze_gc: bool = True) -> dict:
    """Load the model, add n distractors, plan its target: one record."""

    t0 = time.perf_counter()
    kb, target, strategy, ns = load_model(model, knowrob)
    t1 = time.perf_counter()
    types = part_types(kb, ns)
    rep = add_distractors(kb, n, seed, types, freeze_gc=freeze_gc)  # freeze_gc: see add_distractors
    t2 = time.perf_counter()
    p = plan(kb, target, strategy=strategy)
    sig = structure_signature(p)
    rec = {"bench": "distractors", "model": model, "n": n, "seed": seed, "triples": len(kb.store),
           "distractor_triples": rep.triples, "part_types": len(types),
           "ontology_s": t1 - t0, "distractor_s": t2 - t1, "load_s": t2 - t0}
    rec.update(_plan_fields(p))
    rec.update({"signature": sig, "signature_hash": signature_hash(sig), "peak_rss_mb": peak_rss_mb()})
    return rec


def goal_classes(kb: KnowledgeBase, namespace: str) -> list[str]:
    """The goal classes of a product: named assemblage classes in its namespace whose
    ``usesConnection`` restrictions name a connection more specific than the generic one
    (the grouping classes only say ``usesConnection exactly 1 AssemblyConnection``)."""
    tb = kb.tbox
    v = detect(kb)
    asm, uses, conn = (kb.terms.find_iri(x) for x in (v.Assemblage, v.usesConnection, v.AssemblyConnection))
    out: list[str] = []
    if asm is None:
        return out  # no assemblage class: no goal
    not_goals = (None, tb.THING) if conn is None else (None, tb.THING, Named(conn))
    for c in tb.named_subclasses(asm):
        if c == asm or not kb.text(c).startswith(namespace):
            continue
        for res in tb.restrictions(Named(c)):
            if res.prop == uses and getattr(res, "filler", None) not in not_goals:
                out.append(kb.text(c))
                break
    return out


def run_goal_once(model: str, goal: str, knowrob=None) -> dict:
    kb, _target, strategy, _ns = load_model(model, knowrob)
    p = plan(kb, goal, strategy=strategy)
    rec = {"bench": "goals", "model": model, "goal": kb.name(kb.iri(goal)), "n": 0}
    rec.update(_plan_fields(p))
    rec["s_per_transaction"] = rec["plan_s"] / rec["transactions"] if rec["transactions"] else None
    rec["ms_per_step"] = 1000 * rec["plan_s"] / rec["steps"] if rec["steps"] else None
    return rec


# ---------------------------------------------------------------------------------- progress
class Progress:
    """A one-line progress bar on stderr (a plain line per update when stderr is no terminal)."""

    def __init__(self, total: int, label: str, out=None) -> None:
        self.total, self.label, self.done = total, label, 0
        self.out = out or sys.stderr
        self.tty = hasattr(self.out, "isatty") and self.out.isatty()
        self.t0 = time.perf_counter()

    def update(self, note: str) -> None:
        self.done += 1
        width = 24
        fill = int(width * self.done / max(self.total, 1))
        el = time.perf_counter() - self.t0
        line = f"{self.label} [{'#' * fill}{'.' * (width - fill)}] {self.done}/{self.total} {el:6.1f}s  {note}"
        if self.tty:
            self.out.write("\r\033[K" + line + ("\n" if self.done >= self.total else ""))
        else:
            self.out.write(line + "\n")
        self.out.flush()


# ---------------------------------------------------------------------------------- suites
def _spawn_one(model: str, n: int, seed: int, knowrob=None, timeout: float | None = None,
               freeze_gc: bool = True) -> dict:
    cmd = [sys.executable, "-m", "owlassembly.bench.harness", "one", "--model", model, "--n", str(n),
           "--seed", str(seed)]
    if not freeze_gc:
        cmd.append("--no-gc-freeze")
    if knowrob:
        cmd += ["--knowrob", str(knowrob)]
    env = dict(os.environ)
    src = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    if res.returncode != 0:
        raise RuntimeError(f"distractor run {model} n={n} seed={seed} failed:\n{res.stderr[-2000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def distractor_suite(models, sizes, repeat: int, seed: int, knowrob=None, in_process: bool = False,
                     progress: bool = True, freeze_gc: bool = True) -> list[dict]:
    """``repeat`` runs per (model, n); run r uses seed ``seed + r`` (the random part selection
    varies between repetitions, as in the paper, and is reproducible)."""
    jobs = [(m, n, r) for m in models for n in sizes for r in range(repeat)]
    bar = Progress(len(jobs), "distractors") if progress else None
    out = []
    for m, n, r in jobs:
        rec = (run_distractors_once(m, n, seed + r, knowrob, freeze_gc) if in_process
               else _spawn_one(m, n, seed + r, knowrob, freeze_gc=freeze_gc))
        rec["rep"] = r
        rec["gc_frozen"] = freeze_gc
        out.append(rec)
        if bar:
            bar.update(f"{m} n={n} rep {r}: load {rec['load_s']:.2f}s plan {1000 * rec['plan_s']:.1f}ms "
                       f"{rec['steps']} steps {'complete' if rec['complete'] else 'INCOMPLETE'} "
                       f"{rec['peak_rss_mb']:.0f} MB")
    _mark_identical(out)
    return out


def _mark_identical(records: list[dict]) -> None:
    """``identical``: the structure signature equals the model's n = 0 signature (first seen)."""
    ref: dict[str, str] = {}
    for r in sorted(records, key=lambda r: r["n"]):
        ref.setdefault(r["model"], r["signature_hash"])
    for r in records:
        r["identical"] = r["signature_hash"] == ref[r["model"]]


def goal_suite(models, repeat: int, knowrob=None, goals: list[str] | None = None,
               progress: bool = True) -> list[dict]:
    jobs = []
    for m in models:
        if goals:
            names = goals
        else:
            kb, _t, _s, ns = load_model(m, knowrob)
            names = goal_classes(kb, ns)
        jobs += [(m, g, r) for g in names for r in range(repeat)]
    bar = Progress(len(jobs), "goals") if progress else None
    out = []
    for m, g, r in jobs:
        rec = run_goal_once(m, g, knowrob)
        rec["rep"] = r
        out.append(rec)
        if bar:
            bar.update(f"{m} {rec['goal']} rep {r}: {1000 * rec['plan_s']:.1f}ms {rec['transactions']} tx")
    return out


# ---------------------------------------------------------------------------------- summaries
def _median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def summarize_distractors(records: list[dict]) -> list[dict]:
    rows: dict[tuple, list[dict]] = {}
    for r in records:
        rows.setdefault((r["model"], r["n"]), []).append(r)
    out = []
    for (m, n), rs in rows.items():
        out.append({
            "model": m, "n": n, "runs": len(rs), "triples": _median([r["triples"] for r in rs]),
            "load_s": _median([r["load_s"] for r in rs]), "distractor_s": _median([r["distractor_s"] for r in rs]),
            "plan_s": _median([r["plan_s"] for r in rs]), "plan_min_s": min(r["plan_s"] for r in rs),
            "plan_max_s": max(r["plan_s"] for r in rs),
            "steps": sorted({r["steps"] for r in rs}), "transactions": sorted({r["transactions"] for r in rs}),
            "complete": sum(r["complete"] for r in rs), "identical": sum(r.get("identical", False) for r in rs),
            "peak_rss_mb": max(r["peak_rss_mb"] for r in rs),
        })
    return out


def summarize_goals(records: list[dict]) -> list[dict]:
    rows: dict[tuple, list[dict]] = {}
    for r in records:
        rows.setdefault((r["model"], r["goal"]), []).append(r)
    out = []
    for (m, g), rs in rows.items():
        plan_s = _median([r["plan_s"] for r in rs])
        tx = rs[0]["transactions"]
        out.append({"model": m, "goal": g, "runs": len(rs), "plan_s": plan_s, "steps": rs[0]["steps"],
                    "transactions": tx, "s_per_transaction": plan_s / tx if tx else None,
                    "complete": sum(r["complete"] for r in rs), "reused": sum(r["reused"] for r in rs)})
    return sorted(out, key=lambda r: (r["model"], r["transactions"], r["goal"]))


def _fmt(x, nd=3):
    if x is None:
        return "–"
    if isinstance(x, list):
        return "/".join(str(v) for v in x)
    if isinstance(x, float):
        return f"{x:.{nd}f}"
    return str(x)


def distractor_table(rows: list[dict]) -> str:
    head = ("| model | n | runs | triples | median load s | median plan ms | min–max plan ms | steps | "
            "transactions | complete | identical | peak RSS MB |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        lines.append(f"| {r['model']} | {r['n']} | {r['runs']} | {int(r['triples'])} | {_fmt(r['load_s'], 2)} | "
                     f"{1000 * r['plan_s']:.1f} | {1000 * r['plan_min_s']:.1f}–{1000 * r['plan_max_s']:.1f} | "
                     f"{_fmt(r['steps'])} | {_fmt(r['transactions'])} | {r['complete']}/{r['runs']} | "
                     f"{r['identical']}/{r['runs']} | {r['peak_rss_mb']:.0f} |")
    return "\n".join(lines)


def goal_table(rows: list[dict]) -> str:
    lines = ["| model | goal | runs | median plan ms | steps | transactions | ms / transaction | complete | reused |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        spt = r["s_per_transaction"]
        lines.append(f"| {r['model']} | {r['goal']} | {r['runs']} | {1000 * r['plan_s']:.2f} | {r['steps']} | "
                     f"{r['transactions']} | {'–' if spt is None else f'{1000 * spt:.2f}'} | "
                     f"{r['complete']}/{r['runs']} | {r['reused']}/{r['runs']} |")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------- worker entry
def _main(argv=None) -> int:
    import argparse
    ap = argparse.ArgumentParser(prog="python -m owlassembly.bench.harness",
                                 description="one distractor run in this process; prints one JSON record")
    sub = ap.add_subparsers(dest="cmd", required=True)
    one = sub.add_parser("one")
    one.add_argument("--model", default="knowrob", choices=MODELS)
    one.add_argument("--n", type=int, default=0)
    one.add_argument("--seed", type=int, default=1)
    one.add_argument("--knowrob", default=None)
    one.add_argument("--no-gc-freeze", action="store_true")
    a = ap.parse_args(argv)
    rec = run_distractors_once(a.model, a.n, a.seed, a.knowrob, freeze_gc=not a.no_gc_freeze)
    sys.stdout.write(json.dumps(rec) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
