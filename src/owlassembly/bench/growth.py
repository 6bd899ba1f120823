"""How planning cost grows with the product (issue: growth with product size).

Generated products (:mod:`owlassembly.models.generate`) of three shapes, planned from their scene:

- ``wide``  — a panel with N identical screws, one assemblage per screw, the target requiring the
  other N − 1 (many repeated fasteners on one level);
- ``deep``  — N identical blocks stacked on a base, each assemblage requiring the one below (a
  long chain of dependent steps);
- ``mixed`` — N parts in legs, chains, diamonds, covers and wheels (seeded);
- ``wide-knowrob`` — the ``wide`` product written in KnowRob's own modelling (one ``usesConnection
  exactly 1 (C_N ⊓ linksAssemblage some A_i)`` restriction per child) and loaded next to the
  KnowRob plane world (:mod:`owlassembly.models.knowrob_wide`; needs the KnowRob files, found as
  ``owlassembly bench distractors`` finds them: ``$OWLASSEMBLY_KNOWROB``, else ../shared/knowrob).
  Its load time and triple count include the plane world.

Each (shape, N, repetition) runs in a fresh process, so peak memory is that run's; a run that
exceeds ``--timeout`` is recorded as such. Records: load (generate + compile + load) time, plan
CPU and wall time, steps, time per step, planning attempts, completeness and peak RSS.
"""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
import time
from pathlib import Path

from ..assembly.actions import designators_json
from ..assembly.planning import plan
from ..models import generate as G
from ..models.generate import to_knowledge_base
from ..models.knowrob_wide import knowrob_wide, load_text
from ..validator import validate_final
from .harness import _median, peak_rss_mb

SHAPES = ("wide", "deep", "mixed", "wide-knowrob")
#: Shapes whose product is KnowRob OWL text rather than an authoring spec.
KNOWROB_SHAPES = ("wide-knowrob",)


def make_spec(shape: str, n: int, seed: int = 1) -> dict:
    """The product of one run: an authoring spec, or for a KnowRob shape ``{"knowrob": text,
    "name": ..., "target": IRI, "strategy": IRI}``."""
    if shape == "wide-knowrob":
        text, target, strategy = knowrob_wide(n)
        return {"knowrob": text, "name": f"knowrob_wide_{n}", "target": target, "strategy": strategy}
    if shape == "wide":
        return G.wide(n)
    if shape == "deep":
        return G.deep(n)
    if shape == "mixed":
        return G.mixed(n, random.Random(seed))
    raise ValueError(f"unknown shape {shape!r}; one of {', '.join(SHAPES)}")


def run_once(shape: str, n: int, seed: int = 1) -> dict:
    """Generate, load and plan one product in this process: one record."""

    t0 = time.perf_counter()
    spec = make_spec(shape, n, seed)
    if "knowrob" in spec:
        kb, target, strategy = load_text(spec["knowrob"], spec["name"]), spec["target"], spec["strategy"]
    else:
        kb, target, strategy = to_knowledge_base(spec)
    _ = kb.tbox
    t1 = time.perf_counter()
    c0 = time.process_time()
    p = plan(kb, target, strategy=strategy)
    cpu = time.process_time() - c0
    wall = time.perf_counter() - t1
    steps = len(p.steps)
    validated = None
    validate_s = None
    if p.complete:
        # "complete" counts only when the independent validator agrees (not timed as planning)
        v0 = time.perf_counter()
        data = p.to_json()
        data["actions"] = designators_json(p)
        validated = validate_final(p.kb, data).valid
        validate_s = time.perf_counter() - v0
    return {"bench": "growth", "shape": shape, "n": n, "seed": seed, "triples": len(kb.store),
            "load_s": t1 - t0, "plan_cpu_s": cpu, "plan_s": wall, "steps": steps,
            "ms_per_step": 1000 * wall / steps if steps else None, "attempts": p.timing.get("attempts", 1),
            "complete": bool(p.complete) and validated is True, "planner_complete": bool(p.complete),
            "validated": validated, "validate_s": validate_s, "peak_rss_mb": peak_rss_mb()}


def _spawn(shape: str, n: int, seed: int, timeout: float | None) -> dict:
    cmd = [sys.executable, "-m", "owlassembly.bench.growth", shape, str(n), str(seed)]
    env = dict(os.environ)
    src = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    try:
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return {"bench": "growth", "shape": shape, "n": n, "seed": seed, "timeout_s": timeout, "complete": None}
    if res.returncode != 0:
        tail = res.stderr.strip().splitlines()[-1:] or ["(no output)"]
        return {"bench": "growth", "shape": shape, "n": n, "seed": seed, "error": tail[0], "complete": None}
    return json.loads(res.stdout.strip().splitlines()[-1])


def growth_suite(shapes, sizes, repeat: int = 1, seed: int = 1, timeout: float | None = 600.0,
                 progress: bool = True) -> list[dict]:
    out = []
    for shape in shapes:
        for n in sizes:
            for r in range(repeat):
                rec = _spawn(shape, n, seed + r, timeout)
                rec["rep"] = r
                out.append(rec)
                if progress:
                    if "plan_s" in rec:
                        msg = (f"plan {rec['plan_s']:.3f}s (cpu {rec['plan_cpu_s']:.3f}s), {rec['steps']} steps, "
                               f"{'complete' if rec['complete'] else 'INCOMPLETE'}, {rec['peak_rss_mb']:.0f} MB")
                    else:
                        msg = rec.get("error") or f"timed out after {timeout:.0f}s"
                    print(f"growth {shape} n={n} rep {r}: {msg}", file=sys.stderr, flush=True)
    return out


def summarize(records: list[dict]) -> list[dict]:
    rows: dict[tuple, list[dict]] = {}
    for r in records:
        rows.setdefault((r["shape"], r["n"]), []).append(r)
    out = []
    for (shape, n), rs in rows.items():
        ok = [r for r in rs if "plan_s" in r]
        out.append({"shape": shape, "n": n, "runs": len(rs), "failed": len(rs) - len(ok),
                    "load_s": _median([r["load_s"] for r in ok]), "plan_s": _median([r["plan_s"] for r in ok]),
                    "plan_cpu_s": _median([r["plan_cpu_s"] for r in ok]),
                    "steps": _median([r["steps"] for r in ok]), "ms_per_step": _median([r["ms_per_step"] for r in ok]),
                    "peak_rss_mb": _median([r["peak_rss_mb"] for r in ok]),
                    "complete": all(r["complete"] for r in ok) if ok else None})
    return out


def table(rows: list[dict]) -> str:
    def f(x, nd=3):
        return "—" if x is None else f"{x:.{nd}f}" if isinstance(x, float) else str(x)
    lines = ["| shape | N | steps | load s | plan s (wall) | plan s (CPU) | ms/step | peak MB | complete |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        done = "yes" if r["complete"] else "no" if r["complete"] is False else f"{r['failed']} failed"
        lines.append(f"| {r['shape']} | {r['n']} | {f(r['steps'], 0)} | {f(r['load_s'])} | {f(r['plan_s'])} | "
                     f"{f(r['plan_cpu_s'])} | {f(r['ms_per_step'], 2)} | {f(r['peak_rss_mb'], 0)} | {done} |")
    return "\n".join(lines)


def plot(rows: list[dict], path: str) -> None:
    """Log-log plot of plan time against N, one line per shape (needs matplotlib)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for shape in SHAPES:
        pts = sorted((r["n"], r["plan_s"]) for r in rows if r["shape"] == shape and r["plan_s"])
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=shape)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("N (product size)")
    ax.set_ylabel("plan time, wall (s)")
    ax.set_title("owlassembly: planning cost against product size")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    shape_, n_, seed_ = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]) if len(sys.argv) > 3 else 1
    sys.stdout.write(json.dumps(run_once(shape_, n_, seed_)) + "\n")
