"""Figure 7, both panels, ours beside the paper's and the original implementation's figures.

Needs matplotlib (optional extra ``bench``: ``pip install 'owlassembly[bench]'``).
"""

from __future__ import annotations

import statistics

# The original implementation (knowrob_addons d84fc4d5 + KnowRob 883b1553, SWI-Prolog 9.0.4) measured
# on a 2-core machine of our kind, and the closed-world baseline measured there; copied from
# shared/reference/original-figures.md ("What the original implementation measured on this kind
# of machine"). Medians of wall seconds.
ORIGINAL_DISTRACTORS = [  # (extra parts, median wall s, runs, assemblage specified)
    (0, 1.311, 10, 10), (100, 1.257, 10, 10), (1000, 1.555, 10, 10), (10000, 2.359, 10, 2), (38000, 3.273, 10, 0),
]
ORIGINAL_GOALS = [  # (target, transactions, median wall s, assemblage specified of 5)
    ("RearWingWithFixedWheels", 2, 0.089, 0), ("RearWingWithLooseWheels", 2, 0.095, 0),
    ("RearWingWithRightWheel", 2, 0.057, 0), ("BottomWingOnChassis", 4, 0.047, 5),
    ("FrontWheelFixedOnChassis", 4, 0.040, 5), ("FrontWheelLooseOnChassis", 4, 0.044, 5),
    ("PlaneBodyOnVerticalHolder", 4, 0.108, 0), ("PlaneChassisOnHorizontalHolder", 4, 0.064, 0),
    ("RearWingOnHorizontalHolder", 4, 0.062, 0), ("FrontWheelLeftLooseOnChassis", 5, 0.180, 0),
    ("FrontWheelRightLooseOnChassis", 5, 0.155, 0), ("FrontWheelLeftFixedOnChassis", 9, 0.169, 0),
    ("FrontWheelRightFixedOnChassis", 9, 0.185, 0), ("PlaneUnderBodyOnChassis", 11, 0.157, 5),
    ("MotorGrillOnUnderBody", 16, 0.254, 5), ("PlaneUpperBodyOnUnderBody", 25, 0.431, 5),
    ("TopWingLooseOnBody", 30, 0.702, 5), ("RearWingFixedOnBody", 31, 0.677, 5),
    ("FrontWingsFixedOnBody", 36, 1.253, 5), ("BattatPlaneBodyWithoutWindow", 42, 1.128, 5),
    ("PlaneWindowLooseOnBody", 43, 1.134, 5), ("PlaneWindowFixedOnBody", 49, 1.931, 5),
    ("BattatPlaneBody", 55, 1.780, 5), ("PropellerLooseOnMotorGrill", 60, 1.276, 5),
    ("PropellerFixedOnMotorGrill", 66, 1.451, 5),
]
ORIGINAL_PDDL = [(0, 0.4), (1000, 2.4), (2000, 5.6), (5000, 25.6), (10000, 74.0)]  # unified-planning 1.3 + FD
# The paper (§7, 2018 hardware): the numbers its text states.
PAPER_DISTRACTORS = [(0, 1.1), (36000, 2.103), (500000, 1.75)]
PAPER_GOALS = [(5, 0.101), (62, 1.629)]


def _require_matplotlib():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        raise ImportError("plotting needs matplotlib, in the optional extra 'bench': "
                          "pip install 'owlassembly[bench]'") from e
    return plt


def _by(records, *keys):
    out: dict = {}
    for r in records:
        out.setdefault(tuple(r[k] for k in keys), []).append(r)
    return out


def plot_figure7(records: list[dict], path: str, title: str | None = None) -> str:
    """Draw both panels into path (PNG) from harness records (any mix of distractor, goal and pddl runs)."""
    plt = _require_matplotlib()
    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 5.2))
    colours = {"knowrob": "tab:blue", "plane": "tab:green"}

    # -- left: distractors
    dist = [r for r in records if r.get("bench") == "distractors"]
    for (model,), rs in sorted(_by(dist, "model").items()):
        pts = sorted(_by(rs, "n").items())
        xs = [n for (n,), _ in pts]
        med = [statistics.median(r["plan_s"] for r in g) for _, g in pts]
        lo = [m - min(r["plan_s"] for r in g) for m, (_, g) in zip(med, pts, strict=True)]
        hi = [max(r["plan_s"] for r in g) - m for m, (_, g) in zip(med, pts, strict=True)]
        label = "ours, KnowRob airplane files" if model == "knowrob" else f"ours, bundled {model}"
        left.errorbar(xs, med, yerr=[lo, hi], marker="o", color=colours.get(model), capsize=3, label=label)
        for (n,), g in pts:
            if not all(r["complete"] and r.get("identical", True) for r in g):
                left.annotate("incomplete", (n, statistics.median(r["plan_s"] for r in g)), fontsize=7)
    xs = [n for n, *_ in ORIGINAL_DISTRACTORS]
    left.plot(xs, [s for _n, s, *_ in ORIGINAL_DISTRACTORS], "s--", color="tab:red",
              label="original (KnowRob, SWI-Prolog 9), same machine kind")
    for n, s, runs, ok in ORIGINAL_DISTRACTORS:
        if ok < runs:
            left.annotate(f"{ok}/{runs} specified", (n, s), textcoords="offset points", xytext=(4, 6),
                          fontsize=7, color="tab:red")
    left.plot([n for n, _ in PAPER_DISTRACTORS], [s for _, s in PAPER_DISTRACTORS], "^", color="black",
              markersize=8, label="paper (2018 hardware)")
    pddl = [r for r in records if r.get("bench") == "pddl" and r.get("solved")]
    for (model,), rs in sorted(_by(pddl, "model").items()):
        pts = sorted(_by(rs, "n").items())
        left.plot([n for (n,), _ in pts], [statistics.median(r["total_s"] for r in g) for _, g in pts], "D:",
                  color="tab:purple", label=f"PDDL + Fast Downward, ours ({model})")
    left.plot([n for n, _ in ORIGINAL_PDDL], [s for _, s in ORIGINAL_PDDL], "x:", color="tab:gray",
              label="PDDL + Fast Downward, reference measurement")
    left.set_xscale("symlog", linthresh=100)
    left.set_yscale("log")
    left.set_xlabel("extra random parts n")
    left.set_ylabel("plan time [s]")
    left.set_title("Figure 7 left: plan the whole plane with n distractor parts")
    left.grid(True, which="both", alpha=0.3)
    left.legend(fontsize=7, loc="upper left")

    # -- right: goals
    goals = [r for r in records if r.get("bench") == "goals"]
    for (model,), rs in sorted(_by(goals, "model").items()):
        pts = []
        for (_g,), g in _by(rs, "goal").items():
            tx = g[0]["transactions"]
            if tx:
                pts.append((tx, statistics.median(r["plan_s"] for r in g), all(r["complete"] for r in g)))
        pts.sort()
        label = "ours, KnowRob airplane files" if model == "knowrob" else f"ours, bundled {model}"
        right.plot([p[0] for p in pts if p[2]], [p[1] for p in pts if p[2]], "o", color=colours.get(model),
                   label=label + " (complete)")
        inc = [p for p in pts if not p[2]]
        if inc:
            right.plot([p[0] for p in inc], [p[1] for p in inc], "o", mfc="none", color=colours.get(model),
                       label=label + " (incomplete)")
    right.plot([t for _g, t, _s, _ok in ORIGINAL_GOALS], [s for _g, _t, s, _ok in ORIGINAL_GOALS], "s",
               color="tab:red", alpha=0.7, label="original (KnowRob, SWI-Prolog 9), same machine kind")
    right.plot([t for t, _ in PAPER_GOALS], [s for _, s in PAPER_GOALS], "^", color="black", markersize=8,
               label="paper (2018 hardware)")
    for ms, style in ((25.0, "--"), (1.0, ":")):
        xs = [1, 70]
        right.plot(xs, [x * ms / 1000 for x in xs], style, color="gray", linewidth=0.8)
        right.annotate(f"{ms:g} ms / transaction", (70, 70 * ms / 1000), fontsize=7, color="gray",
                       ha="right", va="bottom")
    right.set_yscale("log")
    right.set_xlabel("KB transactions (assertions + retractions)")
    right.set_ylabel("plan time [s]")
    right.set_title("Figure 7 right: every goal class, initial state")
    right.grid(True, which="both", alpha=0.3)
    right.legend(fontsize=7, loc="lower right")
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


__all__ = ["ORIGINAL_DISTRACTORS", "ORIGINAL_GOALS", "ORIGINAL_PDDL", "PAPER_DISTRACTORS", "PAPER_GOALS",
           "plot_figure7"]
