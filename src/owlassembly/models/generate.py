"""Generate product specifications for tests and benchmarks, deterministically.

Every generator returns a product in the authoring format's shape (:mod:`owlassembly.authoring.schema`):
a plain ``dict`` that :func:`to_yaml` writes as a product file and :func:`compile_spec` /
:func:`to_knowledge_base` send through the same reader, validator and compiler as a hand-written
file. Nothing here depends on the planner.

* :func:`wide` -- a panel with ``n`` identical screws, one assemblage per screw; the target requires
  all of them (a flat, wide requires-graph).
* :func:`deep` -- ``n`` identical blocks stacked on a base, each assemblage requiring the one below
  (a chain of ``n`` dependent steps).
* :func:`mixed` -- a random sequence of the modules below, about ``n`` parts.
* :func:`random_product` -- a small random product with repeated identical parts (legs, wheels,
  screws, bolts), screw connections over three parts, chains and diamonds of sub-assemblages,
  fixtures (a holder for the base, a tray for the fasteners) and a scene with optional spare,
  missing and decoy parts. It returns a :class:`GeneratedProduct`: the spec plus the expectation
  (whether the scene has every part the finished product needs, or which part was left out).

How a product is put together: a ``Base`` part and a sequence of *modules*. Each module attaches to
a *host* part (a part type with a single instance in the product, ``Base`` for the first module)
and its first assemblage requires the previous module's last one, through the host (a requires-link
must share a part, reference §6.2 #3). The target is the last module's last assemblage, and every
assemblage is reachable from it by requires-links, so every part of every module is needed:

* ``legs`` (size k, variant = bolted): k identical legs, each slid into its own socket of the host;
  bolted, each leg is then fixed by its own bolt over three parts ``[BoltThread, <Leg>BoltHoleF,
  <host>Thread<i>]``.
* ``chain`` (size d, variant = identical blocks): d blocks stacked on the host, each on the previous.
* ``diamond`` (variant = identical arms): a post in the host (D); a left and a right arm on the post
  (B, C, both requiring D); a crossbar over both arm ends (A, requiring B and C).
* ``cover`` (size s, variant = three-part screws): a cover slid onto the host and fixed by s
  identical screws, each ``[ScrewThread, <Cover>Thread<i>]`` (or one threaded-hole type offered s
  times), or with the variant ``[ScrewThread, <Cover>Hole<i>, <host>Thread<i>]``.
* ``wheels`` (size a): a axles, each carrying two identical wheels (the sub-assemblage type
  AxleWithWheels is built a times, like the toy car), each axle snapped into the host.

Needed parts are counted per type (:attr:`GeneratedProduct.needed`); the scene holds exactly that
many instances ``<Type>_1 ... <Type>_n`` unless a part is left out (``missing=True``) or spares are
added. Decoys are instances of unrelated part types (their affordance types are consumed by no
connection), so they can never stand in for a needed part.
"""

from __future__ import annotations

import os
import random
import tempfile
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import yaml

from ..authoring import reading, schema
from ..authoring.compiler import compile_turtle
from ..authoring.validate import validate
from ..kb import KnowledgeBase
from . import DEFAULT_STRATEGY, ontology_catalog, ontology_path

__all__ = [
    "MODULE_KINDS",
    "GeneratedProduct",
    "Module",
    "compile_spec",
    "deep",
    "mixed",
    "model_of",
    "part_count",
    "random_product",
    "to_knowledge_base",
    "to_yaml",
    "wide",
]

GRASP = {"kind": "PinchGrasp", "force": 5, "opening": 0.03}

#: Module kinds of :func:`random_product` and the size range each draws from.
MODULE_KINDS: dict[str, tuple[int, int]] = {
    "legs": (1, 4), "chain": (1, 4), "diamond": (1, 1), "cover": (1, 3), "wheels": (1, 2),
}

#: Names of the decoy part types (unrelated to anything a module builds).
DECOY_NAMES = ("Knob", "Spring", "Washer", "Hinge", "Clip", "Magnet", "Handle", "Caster")
_AFF_KINDS = ("SlideInAffordanceM", "SlideInAffordanceF", "ScrewAffordanceM", "ScrewAffordanceF",
              "SnapInAffordanceM", "SnapInAffordanceF")


class Module(NamedTuple):
    """One building block of a random product: kind (see :data:`MODULE_KINDS`), size, variant flag."""

    kind: str
    size: int = 1
    variant: bool = False


def part_count(module: Module) -> int:
    """How many mobile parts a module adds to the finished product."""
    k, n, v = module
    if k == "legs":
        return n * (2 if v else 1)
    if k == "chain":
        return n
    if k == "diamond":
        return 4
    if k == "cover":
        return 1 + n
    if k == "wheels":
        return 3 * n
    raise ValueError(f"unknown module kind {k!r}; known: {', '.join(MODULE_KINDS)}")


# ---------------------------------------------------------------------------------- the builder
class _Builder:
    """Collects part, connection and assemblage types, and what the finished product needs."""

    def __init__(self, name: str, *, tray: bool = False) -> None:
        self.name = name
        self.parts: dict[str, dict] = {}
        self.connections: dict[str, dict] = {}
        self.assemblages: dict[str, dict] = {}
        self.needed: Counter[str] = Counter()   # mobile part type -> instances in the finished product
        self.tray = tray                        # fasteners' threads also slide into a tray slot
        self._offsets = 0

    def part(self, name: str, *, fixed: bool = False, comment: str | None = None) -> str:
        if name not in self.parts:
            d: dict = {}
            if fixed:
                d["parent"] = "FixedPart"
            if comment:
                d["comment"] = comment
            d["affordances"] = [] if fixed else [{"name": f"{name}Grasp", "grasp": dict(GRASP)}]
            self.parts[name] = d
        return name

    def offer(self, part: str, aff: str, kind, count: int = 1) -> str:
        entry: dict = {"name": aff, "type": kind}
        if count > 1:
            entry["count"] = count
        self.parts[part]["affordances"].append(entry)
        return aff

    def fastener(self, name: str) -> str:
        """The shared fastener types: Bolt (BoltThread) and Screw (ScrewThread)."""
        if name not in self.parts:
            self.part(name)
            self.offer(name, f"{name}Thread",
                       ["ScrewAffordanceM", "SlideInAffordanceM"] if self.tray else "ScrewAffordanceM")
        return f"{name}Thread"

    def connect(self, name: str, kind: str, consumes: list, reference: str, *, holder: bool = False) -> str:
        self._offsets += 1
        i = self._offsets
        self.connections[name] = {
            "kind": kind, **({"holder": True} if holder else {}), "consumes": list(consumes),
            "transform": {"reference": reference,
                          "translation": f"{0.01 * (i % 10):.2f} {0.01 * (i // 10 % 10):.2f} 0.02"}}
        return name

    def assemble(self, name: str, connection: str, requires=(), parts=None, comment: str | None = None) -> str:
        d: dict = {"connection": connection}
        if parts:
            d["parts"] = parts
        reqs = [r for r in dict.fromkeys(requires) if r]
        if reqs:
            d["requires"] = reqs
        if comment:
            d["comment"] = comment
        self.assemblages[name] = d
        return name

    def need(self, part: str, n: int = 1) -> None:
        self.needed[part] += n


# ---------------------------------------------------------------------------------- modules
# Each module: (builder, module index m, host part type, previous assemblage or None, size, variant)
# -> (its last assemblage, the single-instance part types of that assemblage's connection).

def _legs(b: _Builder, m: int, host: str, prev: str | None, k: int, bolted: bool, *,
          leg: str | None = None, kind: str = "slide") -> tuple[str, list[str]]:
    leg = b.part(leg or f"M{m}Leg")
    aff_kind = "ScrewAffordanceM" if kind == "screw" else "SlideInAffordanceM"
    top = b.offer(leg, f"{leg}TopM", aff_kind)
    hole = b.offer(leg, f"{leg}BoltHoleF", "ScrewAffordanceF") if bolted else None
    bolt = b.fastener("Bolt") if bolted else None
    units: list[tuple[str, str | None]] = []
    slides: list[str] = []
    for i in range(1, k + 1):
        sock = b.offer(host, f"{host}{leg}Socket{i}F", "ScrewAffordanceF" if kind == "screw" else "SlideInAffordanceF")
        c = b.connect(f"{leg}{i}In{host}", kind, [top, sock], host)
        slides.append(f"{host}With{leg}{i}")
        if bolted:
            th = b.offer(host, f"{host}{leg}Thread{i}", "ScrewAffordanceF")
            cb = b.connect(f"{leg}{i}BoltedTo{host}", "screw", [bolt, hole, th], host)
            units.append((c, cb))
        else:
            units.append((c, None))
    last = None
    for i, (c, bolt_conn) in enumerate(units, 1):
        final = i == k
        reqs = [prev] if i == 1 else []
        if final and not bolted:
            reqs += slides[:-1]
        b.assemble(slides[i - 1], c, reqs)
        if bolted:
            name = f"{host}With{leg}{i}Fixed"
            reqs = [slides[i - 1], *([f"{host}With{leg}{j}Fixed" for j in range(1, k)] if final else [])]
            assert bolt_conn is not None  # a bolted unit has its bolt connection
            b.assemble(name, bolt_conn, reqs)
            last = name
        else:
            last = slides[i - 1]
    b.need(leg, k)
    if bolted:
        b.need("Bolt", k)
    assert last is not None  # k >= 1 units
    return last, [host]


def _chain(b: _Builder, m: int, host: str, prev: str | None, d: int, identical: bool, *,
           block: str | None = None) -> tuple[str, list[str]]:
    sock = b.offer(host, f"{host}M{m}ChainSocketF", "SlideInAffordanceF")
    if identical:
        blk = b.part(block or f"M{m}Block")
        bottom = b.offer(blk, f"{blk}BottomM", "SlideInAffordanceM")
        top = b.offer(blk, f"{blk}TopF", "SlideInAffordanceF")
        first = b.connect(f"{blk}On{host}", "slide", [bottom, sock], host)
        onblock = b.connect(f"{blk}On{blk}", "slide", [bottom, top], blk) if d > 1 else None
        prev_a = b.assemble(f"M{m}Stack1", first, [prev])
        for j in range(2, d + 1):
            assert onblock is not None  # made when d > 1
            prev_a = b.assemble(f"M{m}Stack{j}", onblock, [prev_a], parts=[{"type": blk, "count": 2}])
        b.need(blk, d)
        return prev_a, ([host] if d == 1 else [])
    below, below_aff, stack = host, sock, prev
    for j in range(1, d + 1):
        blk = b.part(f"M{m}Block{j}")
        bottom = b.offer(blk, f"{blk}BottomM", "SlideInAffordanceM")
        c = b.connect(f"{blk}On{below}", "slide", [bottom, below_aff], below)
        stack = b.assemble(f"M{m}Stack{j}", c, [stack])
        if j < d:
            below_aff = b.offer(blk, f"{blk}TopF", "SlideInAffordanceF")
        b.need(blk)
        last_pair = [blk, below]
        below = blk
    assert stack is not None  # d >= 1 blocks
    return stack, last_pair


def _diamond(b: _Builder, m: int, host: str, prev: str | None, _size: int, identical: bool) -> tuple[str, list[str]]:
    post = b.part(f"M{m}Post")
    foot = b.offer(post, f"{post}FootM", "SlideInAffordanceM")
    left = b.offer(post, f"{post}LeftM", "SlideInAffordanceM")
    right = b.offer(post, f"{post}RightM", "SlideInAffordanceM")
    sock = b.offer(host, f"{host}M{m}PostSocketF", "SlideInAffordanceF")
    xbar = b.part(f"M{m}Crossbar")
    xl = b.offer(xbar, f"{xbar}LeftF", "SlideInAffordanceF")
    xr = b.offer(xbar, f"{xbar}RightF", "SlideInAffordanceF")
    dd = b.assemble(f"{host}With{post}", b.connect(f"{post}In{host}", "slide", [foot, sock], host), [prev],
                    comment="D: the shared sub-assemblage")
    if identical:
        arm = b.part(f"M{m}Arm")
        apost = b.offer(arm, f"{arm}PostF", "SlideInAffordanceF")
        aend = b.offer(arm, f"{arm}EndM", "SlideInAffordanceM")
        cb = b.connect(f"{arm}LeftOn{post}", "slide", [left, apost], post)
        cc = b.connect(f"{arm}RightOn{post}", "slide", [right, apost], post)
        ca = b.connect(f"{xbar}On{arm}s", "slide", [{"type": aend, "count": 2}, xl, xr], xbar)
        b.need(arm, 2)
        hosts = [xbar]
    else:
        larm, rarm = b.part(f"M{m}LeftArm"), b.part(f"M{m}RightArm")
        lp = b.offer(larm, f"{larm}PostF", "SlideInAffordanceF")
        le = b.offer(larm, f"{larm}EndM", "SlideInAffordanceM")
        rp = b.offer(rarm, f"{rarm}PostF", "SlideInAffordanceF")
        re_ = b.offer(rarm, f"{rarm}EndM", "SlideInAffordanceM")
        cb = b.connect(f"{larm}On{post}", "slide", [left, lp], post)
        cc = b.connect(f"{rarm}On{post}", "slide", [right, rp], post)
        ca = b.connect(f"{xbar}OnArms", "slide", [le, xl, re_, xr], xbar)
        b.need(larm)
        b.need(rarm)
        hosts = [xbar, larm, rarm]
    bb = b.assemble(f"M{m}LeftArmOnPost", cb, [dd], comment="B")
    cc_ = b.assemble(f"M{m}RightArmOnPost", cc, [dd], comment="C")
    a = b.assemble(f"M{m}Frame", ca, [bb, cc_], comment="A: requires B and C")
    b.need(post)
    b.need(xbar)
    return a, hosts


def _cover(b: _Builder, m: int, host: str, prev: str | None, s: int, three_part: bool, *,
           shared_holes: bool = False) -> tuple[str, list[str]]:
    cover = b.part(f"M{m}Cover")
    rim_f = b.offer(cover, f"{cover}RimF", "SlideInAffordanceF")
    rim_m = b.offer(host, f"{host}{cover}RimM", "SlideInAffordanceM")
    on = b.assemble(f"{cover}On{host}", b.connect(f"{cover}SlideOn{host}", "slide", [rim_m, rim_f], host), [prev])
    screw = b.fastener("Screw")
    shared = None
    if shared_holes and not three_part:
        shared = b.offer(cover, f"{cover}ThreadF", "ScrewAffordanceF", count=s)
    names: list[str] = []
    for i in range(1, s + 1):
        if three_part:
            hole = b.offer(cover, f"{cover}Hole{i}F", "ScrewAffordanceF")
            th = b.offer(host, f"{host}{cover}Thread{i}", "ScrewAffordanceF")
            c = b.connect(f"Screw{i}Through{cover}", "screw", [screw, hole, th], host)
        else:
            hole = shared or b.offer(cover, f"{cover}Thread{i}", "ScrewAffordanceF")
            c = b.connect(f"Screw{i}In{cover}", "screw", [screw, hole], cover)
        name = f"{cover}WithScrew{i}"
        b.assemble(name, c, [on] + (names if i == s else []))
        names.append(name)
    b.need(cover)
    b.need("Screw", s)
    return names[-1], [cover, host] if three_part else [cover]


def _wheels(b: _Builder, m: int, host: str, prev: str | None, a: int, _variant: bool) -> tuple[str, list[str]]:
    axle, wheel = b.part(f"M{m}Axle"), b.part(f"M{m}Wheel")
    mount = b.offer(axle, f"{axle}MountM", "SnapInAffordanceM")
    al = b.offer(axle, f"{axle}LeftM", "SnapInAffordanceM")
    ar = b.offer(axle, f"{axle}RightM", "SnapInAffordanceM")
    bore = b.offer(wheel, f"{wheel}BoreF", "SnapInAffordanceF")
    left = b.assemble(f"{axle}WithLeftWheel", b.connect(f"{wheel}OnLeftOf{axle}", "snap", [al, bore], axle))
    both = b.assemble(f"{axle}WithWheels", b.connect(f"{wheel}OnRightOf{axle}", "snap", [ar, bore], axle), [left])
    names: list[str] = []
    for i in range(1, a + 1):
        sock = b.offer(host, f"{host}{axle}Socket{i}F", "SnapInAffordanceF")
        c = b.connect(f"{axle}{i}In{host}", "snap", [mount, sock], host)
        name = f"{host}With{axle}{i}"
        b.assemble(name, c, [both] + ([prev] if i == 1 else []) + (names if i == a else []))
        names.append(name)
    b.need(axle, a)
    b.need(wheel, 2 * a)
    return names[-1], [host]


_MODULES: dict[str, Callable[..., tuple[str, list[str]]]] = {"legs": _legs, "chain": _chain, "diamond": _diamond, "cover": _cover, "wheels": _wheels}


# ---------------------------------------------------------------------------------- assembling a spec
def _spec(b: _Builder, target: str, scene: dict, *, comment: str | None = None) -> dict:
    product = {"name": b.name, "namespace": f"http://example.org/generated/{b.name}#", "prefix": "gen"}
    if comment:
        product["comment"] = comment
    return {"product": product, "parts": b.parts, "connections": b.connections, "assemblages": b.assemblages,
            "target": target, "scene": scene}


def _pose(i: int) -> str:
    return f"{0.05 * (i % 20):.2f} {0.05 * (i // 20) + 0.2:.2f} 0.01"


def _plain_scene(b: _Builder) -> dict:
    parts, i = {}, 0
    for t, n in b.needed.items():
        for k in range(1, n + 1):
            parts[f"{t}_{k}"] = {"type": t, "pose": _pose(i)}
            i += 1
    return {"parts": parts}


def wide(n: int, *, distinct_holes: bool = False) -> dict:
    """A panel with n identical screws, one assemblage per screw, the target (the n-th screw)
    requiring the other n-1. Scene: the panel and n screws.

    By default the panel offers one threaded-hole type n times and every screw connection type
    consumes one of them (like the plane's bolt-holder slots); with ``distinct_holes`` each
    connection has a hole type of its own, written the way a user would. The authoring validator
    takes time cubic in the number of affordances a part type lists (``Index.offers`` deduplicates
    them pairwise, uncached), so distinct holes are only practical up to about a hundred screws.
    """
    if n < 1:
        raise ValueError("wide(n) needs n >= 1")
    b = _Builder(f"Wide{n}")
    b.part("Panel")
    b.need("Panel")
    if distinct_holes:
        last, _ = _legs(b, 0, "Panel", None, n, False, leg="Screw", kind="screw")
        return _spec(b, last, _plain_scene(b), comment=f"A panel with {n} identical screws.")
    b.part("Screw")
    thread = b.offer("Screw", "ScrewThread", "ScrewAffordanceM")
    hole = b.offer("Panel", "PanelHoleF", "ScrewAffordanceF", count=n)
    names = [f"PanelWithScrew{i}" for i in range(1, n + 1)]
    for i, name in enumerate(names, 1):
        c = b.connect(f"Screw{i}InPanel", "screw", [thread, hole], "Panel")
        b.assemble(name, c, names[:-1] if i == n else ())
    b.need("Screw", n)
    return _spec(b, names[-1], _plain_scene(b), comment=f"A panel with {n} identical screws.")


def deep(n: int) -> dict:
    """n identical blocks stacked on a base, each assemblage requiring the one below: a chain of n
    dependent steps. Scene: the base and n blocks."""
    if n < 1:
        raise ValueError("deep(n) needs n >= 1")
    b = _Builder(f"Deep{n}")
    b.part("Base")
    b.need("Base")
    last, _ = _chain(b, 0, "Base", None, n, True, block="Block")
    return _spec(b, last, _plain_scene(b), comment=f"A stack of {n} identical blocks on a base.")


def mixed(n: int, rng: random.Random) -> dict:
    """A random sequence of modules (legs, chains, diamonds, covers, wheels) with about n parts,
    without fixtures, spares or decoys."""
    return random_product(rng, max_parts=max(2, n), min_parts=max(2, n), base_holder=False,
                          fastener_tray=False, name=f"Mixed{n}").spec


# ---------------------------------------------------------------------------------- random products
@dataclass
class GeneratedProduct:
    """A generated product and what planning it from its scene should give."""

    spec: dict
    modules: list[Module]
    needed: dict[str, int]                  # mobile part type -> instances the finished product needs
    complete: bool                          # the scene has every needed part
    missing: str | None = None              # the scene part left out (the name it would have had)
    missing_type: str | None = None
    spares: list[str] = field(default_factory=list)
    decoys: list[str] = field(default_factory=list)
    fixtures: list[str] = field(default_factory=list)

    @property
    def target(self) -> str:
        return self.spec["target"]

    @property
    def namespace(self) -> str:
        return self.spec["product"]["namespace"]

    @property
    def target_iri(self) -> str:
        return self.namespace + self.target

    @property
    def size(self) -> int:
        """Parts in the finished product."""
        return sum(self.needed.values())

    def describe(self) -> str:
        mods = ", ".join(f"{m.kind}({m.size}{', variant' if m.variant else ''})" for m in self.modules)
        out = f"{self.spec['product']['name']}: base + {mods}; {self.size} parts, target {self.target}"
        if self.fixtures:
            out += f"; fixtures {', '.join(self.fixtures)}"
        if self.missing:
            out += f"; missing {self.missing}"
        if self.spares:
            out += f"; spares {', '.join(self.spares)}"
        if self.decoys:
            out += f"; decoys {', '.join(self.decoys)}"
        return out


def random_product(rng: random.Random, *, max_parts: int = 12, min_parts: int = 2,
                   modules: list[Module] | list[tuple] | None = None, base_holder: bool | None = None,
                   fastener_tray: bool | None = None, established_holder: bool | None = None,
                   spares: int = 0, decoys: int = 0, missing: bool = False,
                   name: str = "Random") -> GeneratedProduct:
    """A random product and its scene.

    modules: the modules to build (:class:`Module` or ``(kind, size, variant)``); by default drawn at
    random until the finished product has between min_parts and max_parts parts (the base counts).
    base_holder / fastener_tray / established_holder: fixtures (None: random). spares: extra instances
    of needed part types; decoys: instances of unrelated part types; missing: leave one needed part
    out of the scene (chosen at random). The structure depends only on rng's state and the structural
    knobs, so the same rng seed with different spares / decoys / missing gives the same product;
    spares, decoys and the missing part are drawn from separate streams.
    """
    structure = random.Random(rng.getrandbits(64))
    scene_rng = random.Random(rng.getrandbits(64))
    missing_rng = random.Random(rng.getrandbits(64))
    if base_holder is None:
        base_holder = structure.random() < 0.4
    if fastener_tray is None:
        fastener_tray = structure.random() < 0.4
    if established_holder is None:
        established_holder = structure.random() < 0.5
    if modules is None:
        modules = _draw_modules(structure, max_parts - 1, max(1, min_parts - 1))
    else:
        modules = [m if isinstance(m, Module) else Module(*m) for m in modules]
        if not modules:
            raise ValueError("a product needs at least one module")
    b = _Builder(name, tray=fastener_tray)
    b.part("Base")
    b.need("Base")
    host, prev, hosts = "Base", None, ["Base"]
    for m, mod in enumerate(modules, 1):
        if mod.kind not in _MODULES:
            raise ValueError(f"unknown module kind {mod.kind!r}; known: {', '.join(MODULE_KINDS)}")
        if not hosts:
            raise ValueError(f"module {m} ({mod.kind}) has nothing to attach to: the module before it "
                             "ends on repeated parts only (a chain of identical blocks)")
        host = structure.choice(hosts)
        kw = {"shared_holes": structure.random() < 0.5} if mod.kind == "cover" else {}
        prev, hosts = _MODULES[mod.kind](b, m, host, prev, mod.size, mod.variant, **kw)
    target = prev
    fixtures: list[str] = []
    scene_parts: dict[str, dict] = {}
    scene_conns: dict[str, dict] = {}
    scene_assems: dict[str, dict] = {}
    pos = 0

    def place(pname: str, ptype: str, pose=None) -> None:
        nonlocal pos
        scene_parts[pname] = {"type": ptype, "pose": pose or _pose(pos)}
        pos += 1

    if base_holder:
        b.part("BaseHolder", fixed=True, comment="A fixture that holds the base.")
        b.offer("BaseHolder", "BaseHolderSlotF", "SlideInAffordanceF")
        b.offer("Base", "BaseHolderM", "SlideInAffordanceM")
        b.connect("BaseInHolder", "slide", ["BaseHolderM", "BaseHolderSlotF"], "BaseHolder", holder=True)
        b.assemble("BaseOnHolder", "BaseInHolder", comment="The base held by its fixture (not part of the product).")
        place("BaseHolder_1", "BaseHolder", "0.5 0.0 0.0")
        fixtures.append("BaseHolder_1")
    fasteners = [t for t in ("Bolt", "Screw") if b.needed.get(t)]
    if fastener_tray and fasteners:
        slots = sum(b.needed[t] for t in fasteners)
        b.part("FastenerTray", fixed=True, comment="A tray with a slot per fastener.")
        b.offer("FastenerTray", "FastenerTraySlotF", "SlideInAffordanceF", count=slots)
        for t in fasteners:
            b.connect(f"{t}InTray", "slide", [f"{t}Thread", "FastenerTraySlotF"], "FastenerTray", holder=True)
        place("FastenerTray_1", "FastenerTray", "0.5 0.4 0.0")
        fixtures.append("FastenerTray_1")
    # the missing part: one needed instance, left out of the scene
    instances = [(t, k) for t, n in b.needed.items() for k in range(1, n + 1)]
    miss = missing_rng.choice(instances) if missing else None
    for t, n in b.needed.items():
        for k in range(1, n + 1):
            pname = f"{t}_{k}"
            if (t, k) == miss:
                continue
            if t == "Base" and base_holder:
                place(pname, t, {"translation": "0.0 0.0 0.02", "relative_to": "BaseHolder_1"})
                scene_conns["Base_1_InHolder"] = {"type": "BaseInHolder", "parts": [pname, "BaseHolder_1"]}
                if established_holder:
                    scene_assems["BaseOnHolder_1"] = {"type": "BaseOnHolder", "connection": "Base_1_InHolder",
                                                      "established": True}
            elif t in fasteners and fastener_tray:
                place(pname, t, {"translation": f"{0.02 * len(scene_conns):.2f} 0.0 0.01",
                                 "relative_to": "FastenerTray_1"})
                scene_conns[f"{pname}_InTray"] = {"type": f"{t}InTray", "parts": [pname, "FastenerTray_1"]}
            else:
                place(pname, t)
    # spares: more instances of needed types (never of the missing one), lying loose
    spare_names: list[str] = []
    kinds = [t for t in b.needed if miss is None or t != miss[0]]
    extra: Counter[str] = Counter()
    for _ in range(spares if kinds else 0):
        t = scene_rng.choice(kinds)
        extra[t] += 1
        pname = f"{t}_{b.needed[t] + extra[t]}"
        place(pname, t)
        spare_names.append(pname)
    # decoys: unrelated part types (their affordance types are consumed by nothing)
    decoy_names: list[str] = []
    for j in range(decoys):
        dname = DECOY_NAMES[j % len(DECOY_NAMES)] + ("" if j < len(DECOY_NAMES) else str(j // len(DECOY_NAMES)))
        if dname not in b.parts:
            b.part(dname, comment="A decoy: it belongs to another product.")
            for kind in scene_rng.sample(_AFF_KINDS, scene_rng.randint(1, 2)):
                b.offer(dname, f"{dname}{kind.replace('Affordance', '')}", kind)
        pname = f"{dname}_{sum(1 for p in scene_parts.values() if p['type'] == dname) + 1}"
        place(pname, dname)
        decoy_names.append(pname)
    scene: dict = {"parts": scene_parts}
    if scene_conns:
        scene["connections"] = scene_conns
    if scene_assems:
        scene["assemblages"] = scene_assems
    assert target is not None  # at least one module
    spec = _spec(b, target, scene)
    return GeneratedProduct(spec, list(modules), dict(b.needed), miss is None,
                            f"{miss[0]}_{miss[1]}" if miss else None, miss[0] if miss else None,
                            spare_names, decoy_names, fixtures)


def _draw_modules(rng: random.Random, budget: int, at_least: int) -> list[Module]:
    """Random modules whose parts add up to between at_least and budget (never less than one module)."""
    out: list[Module] = []
    used = 0
    while True:
        room = budget - used
        choices = []
        for kind, (lo, hi) in MODULE_KINDS.items():
            for size in range(lo, hi + 1):
                for variant in (False, True):
                    m = Module(kind, size, variant)
                    if part_count(m) <= room:
                        choices.append(m)
        if not choices:
            break
        m = rng.choice(choices)
        ends = m.kind == "chain" and m.variant and m.size > 1   # identical blocks: nothing single to build on
        if ends and used + part_count(m) < at_least:
            m, ends = Module("chain", m.size, False), False
        out.append(m)
        used += part_count(m)
        if ends or (used >= at_least and rng.random() < 0.35):
            break
    if not out:
        # the budget is too small for any module: the smallest one (a single leg)
        out.append(Module("legs", 1, False))
    return out


# ---------------------------------------------------------------------------------- compiling
class _Dumper(getattr(yaml, "CSafeDumper", yaml.SafeDumper)):  # type: ignore[misc]
    pass


def to_yaml(spec: dict) -> str:
    """The product file text of a spec (the authoring format)."""
    return yaml.dump(spec, Dumper=_Dumper, sort_keys=False, default_flow_style=None, width=120,
                     allow_unicode=True)


def model_of(spec: dict):
    """Read and validate a spec exactly as a product file (raises LoadError naming the line of
    :func:`to_yaml`'s text and the field).

    The text is composed with libyaml when PyYAML has it (the reader's own ``parse_model`` uses the
    pure-Python composer, which takes most of the time for large products); the nodes then go
    through the same reader and validator as a file.
    """

    text = to_yaml(spec)
    file = f"<generated {spec.get('product', {}).get('name', 'product')}>"
    loader = getattr(yaml, "CSafeLoader", None)
    if loader is None:
        return reading.parse_model(text, file)
    model, target_where = schema.model_from_node(yaml.compose(text, Loader=loader), file)
    validate(model, target_where)
    return model


def compile_spec(spec: dict, *, include_scene: bool = True) -> str:
    """The Turtle of a spec, through the authoring reader, validator and compiler."""
    return compile_turtle(model_of(spec), include_scene=include_scene)


def to_knowledge_base(spec: dict):
    """Compile a spec and load it with the project's ontologies: ``(kb, target IRI, strategy IRI)``."""

    ttl = compile_spec(spec)
    with tempfile.TemporaryDirectory(prefix="owlassembly-gen-") as d:
        path = os.path.join(d, f"{spec['product']['name']}.ttl")
        with open(path, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(ttl)
        kb = KnowledgeBase.from_files([path, ontology_path("agenda")], catalog=ontology_catalog())
    return kb, spec["product"]["namespace"] + spec["target"], DEFAULT_STRATEGY
