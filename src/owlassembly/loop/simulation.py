"""A simulated assembly cell: executes action designators against a ground-truth world, with
seeded failure injection (grasp slips, missing parts, parts of the wrong variant, parts appearing
mid-task), perceives with a configurable delay, and reports back to the executive."""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from ..errors import OwlAssemblyError
from .executive import ActionRequest, AssemblyTask, NoAction


@dataclass
class FaultSpec:
    """``slip=P`` grasp-slip probability; ``missing=PART[+PART]`` parts that are not really there;
    ``variant=PART:CLASS`` a part that turns out to be another class; ``appear=PART:CLASS@N`` a part
    that is perceived after N actions; ``vanish=PART@N`` a part that disappears after N actions
    (e.g. someone takes it); ``delay=N`` perception delay in actions."""

    slip: float = 0.0
    missing: list[str] = field(default_factory=list)
    variant: dict[str, str] = field(default_factory=dict)
    appear: list[tuple[str, str, int]] = field(default_factory=list)
    vanish: list[tuple[str, int]] = field(default_factory=list)
    delay: int = 0

    @classmethod
    def parse(cls, spec: str | None) -> "FaultSpec":
        f = cls()
        if not spec:
            return f
        for item in spec.split(","):
            item = item.strip()
            if not item:
                continue
            if "=" not in item:
                raise ValueError(f"fault {item!r}: expected KEY=VALUE (slip, missing, variant, appear, vanish, delay)")
            k, v = item.split("=", 1)
            try:
                if k == "slip":
                    f.slip = float(v)
                    if not 0 <= f.slip <= 1:
                        raise ValueError
                elif k == "missing":
                    f.missing += [x for x in v.split("+") if x]
                elif k == "variant":
                    p, c = v.split(":", 1)
                    f.variant[p] = c
                elif k == "appear":
                    pc, n = v.rsplit("@", 1)
                    p, c = pc.split(":", 1)
                    f.appear.append((p, c, int(n)))
                elif k == "vanish":
                    p, n = v.rsplit("@", 1)
                    f.vanish.append((p, int(n)))
                elif k == "delay":
                    f.delay = int(v)
                else:
                    raise ValueError
            except ValueError:
                raise ValueError(f"fault {item!r} is malformed; see `owlassembly simulate --help`") from None
        return f


class SimulatedCell:
    def __init__(self, task: AssemblyTask, faults: FaultSpec, seed: int = 0) -> None:
        self.task = task
        self.kb = task.kb
        self.faults = faults
        self.rng = random.Random(seed)
        self.executed = 0
        self.queue: list[tuple[int, dict]] = []   # (due at action count, perception)
        self.lines: list[str] = []

    def _name(self, iri: int) -> str:
        return self.kb.name(iri)

    def _matches(self, part: int, name: str) -> bool:
        return self._name(part) == name or self.kb.text(part) == name

    def execute(self, req: ActionRequest) -> tuple[bool, dict]:
        act = req.action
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

    def _scheduled(self) -> None:
        for p, c, n in list(self.faults.appear):
            if self.executed >= n:
                self.faults.appear.remove((p, c, n))
                self.queue.append((self.executed + self.faults.delay,
                                   {"kind": "part-appeared", "part": p, "type": c}))
        for p, n in list(self.faults.vanish):
            if self.executed >= n:
                self.faults.vanish.remove((p, n))
                self.faults.missing.append(p)
                self.queue.append((self.executed + self.faults.delay, {"kind": "part-vanished", "part": p}))
        due = [q for q in self.queue if q[0] <= self.executed]
        self.queue = [q for q in self.queue if q[0] > self.executed]
        for _, ev in due:
            try:
                res = self.task.perceive(ev)
                self.lines.append(f"  perceive {ev['kind']}: {res.message}")
            except OwlAssemblyError as e:
                self.lines.append(f"  perceive {ev['kind']} rejected: {e}")

    def run(self, max_actions: int = 200) -> bool:
        t = self.task
        while self.executed < max_actions:
            self._scheduled()
            nxt = t.next_action()
            if isinstance(nxt, NoAction):
                upcoming = [q[0] for q in self.queue] + [n for _p, _c, n in self.faults.appear] + \
                    [n for _p, n in self.faults.vanish]
                if not nxt.done and upcoming:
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
            self.lines.append(f"      {'ok' if ok else 'FAILED ' + details['reason']}: {res.message}")
        self.lines.append(f"stopped: more than {max_actions} actions")
        return False


def simulate(task: AssemblyTask, faults: str | FaultSpec | None = None, seed: int = 0,
             max_actions: int = 200) -> tuple[bool, list[str]]:
    spec = faults if isinstance(faults, FaultSpec) else FaultSpec.parse(faults)
    cell = SimulatedCell(task, spec, seed)
    ok = cell.run(max_actions)
    return ok, cell.lines
