"""A simulated assembly cell: executes action designators against a ground-truth world, with
seeded failure injection (grasp slips, missing parts, parts of the wrong variant, parts appearing,
vanishing, retyped, found defective, taken apart or moved by someone else mid-task), perceives
with a configurable delay, and reports back to the executive. Every executed action and every
perception is recorded (:attr:`SimulatedCell.records`) for ``simulate --format json`` and the
robustness benchmark (``owlassembly bench faults``)."""

from __future__ import annotations

import random
from collections import Counter
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..errors import OwlAssemblyError
from .executive import ActionRequest, AssemblyTask, NoAction
from .failures import DetachAction

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

FAULT_KEYS = ("slip", "missing", "variant", "appear", "vanish", "retype", "defective", "detach", "move", "spare",
              "delay")

FAULT_HELP = ("comma-separated faults: slip=P grasp-slip probability (0..1); missing=PART[+PART] parts that are "
              "not really there; variant=PART:CLASS a part that turns out to be another class when grasped; "
              "appear=PART:CLASS@N a part perceived after N actions; vanish=PART@N a part that disappears after N "
              "actions; retype=PART:CLASS@N a perception after N actions says the part is another class; "
              "defective=PART@N the part is found defective after N actions (taken out again if built in); "
              "detach=PART@N someone else takes apart the part's last established connection after N actions; "
              "move=PART@N someone moves the part after N actions; spare=CLASS[+CLASS] a spare part of each class "
              "from the start; delay=N perception delay in actions")


@dataclass
class FaultSpec:
    """The faults of a simulated run; see :data:`FAULT_HELP` (also ``owlassembly simulate --help``)."""

    slip: float = 0.0
    missing: list[str] = field(default_factory=list)
    variant: dict[str, str] = field(default_factory=dict)
    appear: list[tuple[str, str, int]] = field(default_factory=list)
    vanish: list[tuple[str, int]] = field(default_factory=list)
    retype: list[tuple[str, str, int]] = field(default_factory=list)
    defective: list[tuple[str, int]] = field(default_factory=list)
    detach: list[tuple[str, int]] = field(default_factory=list)
    move: list[tuple[str, int]] = field(default_factory=list)
    spare: list[str] = field(default_factory=list)
    delay: int = 0

    @staticmethod
    def _count(item: str, n: str) -> int:
        try:
            v = int(n)
        except ValueError:
            v = -1
        if v < 0:
            raise ValueError(f"fault {item!r}: the action count after '@' must be an integer >= 0, not {n!r}")
        return v

    @staticmethod
    def _pair(item: str, v: str, what: str) -> tuple[str, str]:
        if ":" not in v:
            raise ValueError(f"fault {item!r}: expected {what}")
        a, b = v.split(":", 1)
        if not a or not b:
            raise ValueError(f"fault {item!r}: expected {what}")
        return a, b

    @staticmethod
    def _at(item: str, v: str, what: str) -> tuple[str, str]:
        if "@" not in v:
            raise ValueError(f"fault {item!r}: expected {what}")
        a, n = v.rsplit("@", 1)
        if not a:
            raise ValueError(f"fault {item!r}: expected {what}")
        return a, n

    @classmethod
    def parse(cls, spec: str | None) -> FaultSpec:
        f = cls()
        if not spec:
            return f
        for item in spec.split(","):
            item = item.strip()
            if not item:
                continue
            if "=" not in item:
                raise ValueError(f"fault {item!r}: expected KEY=VALUE ({', '.join(FAULT_KEYS)})")
            k, v = item.split("=", 1)
            if k == "slip":
                try:
                    f.slip = float(v)
                except ValueError:
                    f.slip = float("nan")
                if not 0 <= f.slip <= 1:
                    raise ValueError(f"fault {item!r}: the slip probability must be a number from 0 to 1")
            elif k == "missing":
                f.missing += [x for x in v.split("+") if x]
            elif k == "variant":
                p, c = cls._pair(item, v, "variant=PART:CLASS")
                f.variant[p] = c
            elif k in ("appear", "retype"):
                pc, n = cls._at(item, v, f"{k}=PART:CLASS@N")
                p, c = cls._pair(item, pc, f"{k}=PART:CLASS@N")
                getattr(f, k).append((p, c, cls._count(item, n)))
            elif k in ("vanish", "defective", "detach", "move"):
                p, n = cls._at(item, v, f"{k}=PART@N")
                getattr(f, k).append((p, cls._count(item, n)))
            elif k == "spare":
                f.spare += [x for x in v.split("+") if x]
            elif k == "delay":
                f.delay = cls._count(item, v)
            else:
                raise ValueError(f"fault {item!r}: unknown fault {k!r}; one of {', '.join(FAULT_KEYS)}")
        return f

    def check(self, task: AssemblyTask) -> None:
        """Every part a fault names must be a part of the knowledge base (or one that a fault makes
        appear), every class a named class; raises ``ValueError`` naming the first that is not."""
        kb, m = task.kb, task.model
        parts: dict[str, None] = {}
        for s, _o in _pairs(kb, m.hasAffordance):
            parts[kb.name(s)] = None
            parts[kb.text(s)] = None
        appearing = {p for p, _c, _n in self.appear}

        def part(key: str, name: str) -> None:
            if name not in parts and name not in appearing:
                known = sorted({kb.name(x) for x, _o in _pairs(kb, m.hasAffordance)})
                raise ValueError(f"fault {key}={name}: unknown part {name!r}; parts: {', '.join(known)}")

        def klass(key: str, name: str) -> None:
            try:
                c = kb.iri(name)
            except OwlAssemblyError:
                c = None
            if c is None or c not in kb.tbox.named_classes:
                raise ValueError(f"fault {key}: unknown class {name!r} (use a prefixed name such as plane:Bolt)")

        for p in self.missing:
            part("missing", p)
        for p, c in self.variant.items():
            part("variant", p)
            klass(f"variant={p}:{c}", c)
        for p, c, n in self.appear:
            klass(f"appear={p}:{c}@{n}", c)
        for p, c, n in self.retype:
            part("retype", p)
            klass(f"retype={p}:{c}@{n}", c)
        for key in ("vanish", "defective", "detach", "move"):
            for p, _n in getattr(self, key):
                part(key, p)
        for c in self.spare:
            klass(f"spare={c}", c)


def _pairs(kb: KnowledgeBase, p: int):
    for s, _p, o in kb.store.match(None, p, None):
        yield s, o


class SimulatedCell:
    def __init__(self, task: AssemblyTask, faults: FaultSpec, seed: int = 0) -> None:
        self.task = task
        self.kb = task.kb
        self.faults = faults
        self.rng = random.Random(seed)
        self.move_rng = random.Random(seed + 1_000_003)
        self.executed = 0
        self.queue: list[tuple[int, dict]] = []   # (due at action count, perception)
        self.lines: list[str] = []
        #: one record per executed action and per perception (``simulate --format json``)
        self.records: list[dict] = []
        self.outcomes: Counter = Counter()
        for i, c in enumerate(faults.spare, 1):
            name = c.rsplit(":", 1)[-1].rsplit("#", 1)[-1]
            self.faults.appear.insert(0, (f"Spare{name}_{i}", c, 0))

    def _name(self, iri: int) -> str:
        return self.kb.name(iri)

    def _matches(self, part: int, name: str) -> bool:
        return self._name(part) == name or self.kb.text(part) == name

    def execute(self, req: ActionRequest) -> tuple[bool, dict]:
        act = req.action
        if isinstance(act, DetachAction):
            return True, {}   # taking a part out is not subject to grasp slips in this cell
        for p in (act.mobile, *act.fixed):
            if any(self._matches(p, x) for x in self.faults.missing):
                return False, {"reason": "part-missing", "part": self.kb.text(p)}
            for name, cls in self.faults.variant.items():
                if self._matches(p, name):
                    self.faults.variant.pop(name)
                    return False, {"reason": "wrong-variant", "part": self.kb.text(p), "actual_type": cls}
        if self.faults.slip and self.rng.random() < self.faults.slip:
            return False, {"reason": "grasp-slip", "part": self.kb.text(act.mobile)}
        return True, {}

    def _last_connection(self, name: str) -> str | None:
        """The connection a detach fault takes apart: the part's last established one in the task."""
        t = self.task
        m = t.model
        for a in reversed(t.established_order):
            c = m.connection(a)
            if c is not None and m.established(a) and any(self._matches(p, name) for p in m.connection_parts(c)):
                return self.kb.text(c)
        return None

    def _due(self, key: str) -> list[tuple]:
        items = getattr(self.faults, key)
        due = [x for x in items if self.executed >= x[-1]]
        for x in due:
            items.remove(x)
        return due

    def _scheduled(self) -> None:
        at = self.executed + self.faults.delay
        for p, c, _n in self._due("appear"):
            self.queue.append((at, {"kind": "part-appeared", "part": p, "type": c}))
        for p, _n in self._due("vanish"):
            self.faults.missing.append(p)
            self.queue.append((at, {"kind": "part-vanished", "part": self._text(p)}))
        for p, c, _n in self._due("retype"):
            self.queue.append((at, {"kind": "retyped", "part": self._text(p), "type": c}))
        for p, _n in self._due("defective"):
            self.queue.append((at, {"kind": "part-defective", "part": self._text(p),
                                    "reason": f"found defective after {self.executed} actions"}))
        for p, _n in self._due("detach"):
            c = self._last_connection(p)
            if c is None:
                self.lines.append(f"  detach {p}: no established connection of {p} to take apart")
                continue
            self.queue.append((at, {"kind": "detached", "connection": c}))
        for p, _n in self._due("move"):
            d = [round(self.move_rng.uniform(-0.05, 0.05), 4) for _ in range(2)] + [0.0]
            try:
                cur = self.task.world_pose(self._text(p)).translation
            except OwlAssemblyError:
                cur = (0.0, 0.0, 0.0)
            self.queue.append((at, {"kind": "pose-changed", "part": self._text(p),
                                    "pose": {"translation": [c + x for c, x in zip(cur, d, strict=True)],
                                             "quaternion": [0.0, 0.0, 0.0, 1.0]}}))
        due = [q for q in self.queue if q[0] <= self.executed]
        self.queue = [q for q in self.queue if q[0] > self.executed]
        for _, ev in due:
            rec = {"kind": "perception", "step": self.executed, "perception": ev["kind"],
                   "part": ev.get("part") or ev.get("connection")}
            try:
                res = self.task.perceive(ev)
                self.lines.append(f"  perceive {ev['kind']}: {res.message}")
                rec.update(accepted=True, message=res.message, replanned=res.replanned)
            except OwlAssemblyError as e:
                self.lines.append(f"  perceive {ev['kind']} rejected: {e}")
                rec.update(accepted=False, message=str(e), replanned=False)
            rec["replans"] = self.task.replans
            self.records.append(rec)

    def _text(self, name: str) -> str:
        """The IRI text of a part named by its local name (parts that appear keep the short name)."""
        for s, _o in _pairs(self.kb, self.task.model.hasAffordance):
            if self._matches(s, name):
                return self.kb.text(s)
        return name

    def _upcoming(self) -> list[int]:
        f = self.faults
        return [q[0] for q in self.queue] + [x[-1] for key in ("appear", "vanish", "retype", "defective", "detach",
                                                                "move") for x in getattr(f, key)]

    def run(self, max_actions: int = 200) -> bool:
        t = self.task
        while self.executed < max_actions:
            self._scheduled()
            nxt = t.next_action()
            if isinstance(nxt, NoAction):
                upcoming = self._upcoming()
                if not nxt.done and upcoming and not t.gave_up:
                    # nothing to do until the world changes: wait for the next perception
                    self.lines.append(f"      waiting for perception ({nxt.reason.splitlines()[0]})")
                    self.executed = max(self.executed, min(upcoming))
                    self._scheduled()
                    continue
                self.lines.append(("done: " if nxt.done else "stopped: ") + nxt.reason.splitlines()[0])
                for extra in nxt.reason.splitlines()[1:]:
                    self.lines.append("  " + extra.strip())
                return nxt.done
            ok, details = self.execute(nxt)
            self.executed += 1
            self.lines.append(f"{self.executed:3d} {nxt.id} {nxt.action.summary(self.kb)}")
            res = t.report(nxt.id, ok, details)
            outcome = "ok" if ok else details["reason"]
            self.outcomes[outcome] += 1
            self.lines.append(f"      {'ok' if ok else 'FAILED ' + details['reason']}: {res.message}")
            act = nxt.action
            self.records.append({
                "kind": "action", "step": self.executed, "id": nxt.id,
                "type": "Detach" if isinstance(act, DetachAction) else "AssembleTwoParts",
                "assemblage": self.kb.text(act.assemblage), "part": self.kb.text(act.mobile),
                "designator": act.designator(self.kb), "outcome": outcome, "attempt": nxt.attempt,
                "retries": nxt.attempt - 1, "replanned": res.replanned, "replans": t.replans,
                "message": res.message})
        self.lines.append(f"stopped: more than {max_actions} actions")
        return False

    def summary(self, finished: bool) -> dict:
        t = self.task
        acts = [r for r in self.records if r["kind"] == "action"]
        return {"finished": finished, "actions": len(acts),
                "assemble_actions": sum(1 for r in acts if r["type"] == "AssembleTwoParts"),
                "detach_actions": sum(1 for r in acts if r["type"] == "Detach"),
                "failures": {k: v for k, v in sorted(t.failure_kinds.items())},
                "failed_attempts": sum(t.failure_kinds.values()),
                "replans": t.replans, "perceptions": sum(1 for r in self.records if r["kind"] == "perception"),
                "gave_up": t.gave_up is not None, "account": t.account()}


def simulate(task: AssemblyTask, faults: str | FaultSpec | None = None, seed: int = 0,
             max_actions: int = 200, cell_out: list | None = None) -> tuple[bool, list[str]]:
    """Run the task in a simulated cell; ``cell_out``, if given, receives the cell (its records
    and :meth:`SimulatedCell.summary`)."""
    spec = faults if isinstance(faults, FaultSpec) else FaultSpec.parse(faults)
    cell = SimulatedCell(task, spec, seed)
    if cell_out is not None:
        cell_out.append(cell)
    ok = cell.run(max_actions)
    return ok, cell.lines
