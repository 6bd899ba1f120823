"""Checking what is left of a task's plan with the independent validator (issue 17: repairing a
plan after a perception instead of replanning it from scratch).

A task's plan is, at any moment, what its beliefs hold: the assemblages established so far and
the decisions not yet executed (planned assemblages, their connections and what those need).
:func:`remaining_plan_json` writes that as the JSON of ``owlassembly plan --format json`` — the
changes a repair made as its one step, and the action designators of every assemblage still to
be built, in an order the executive can run them (each after its sub-assemblages) — so that
:func:`owlassembly.validator.validate_final` can replay it on the beliefs without the planner's
code: the beliefs before the repair are the initial state, the required assemblages that are not
established need exactly one action each, every action must be executable when its turn comes
(bodies, fixtures, grasps), and the root must reach the target.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

from ..assembly.actions import ActionPlanner, AssembleAction
from ..store import Change, Op
from ..validator import Mirror, Report, validate_final

if TYPE_CHECKING:
    from .executive import AssemblyTask


def mirror_of(task: AssemblyTask) -> Mirror:
    """The task's :class:`~owlassembly.validator.Mirror` (made on first use; it builds its graph
    from the store when a check first needs it)."""
    if task.mirror is None:
        task.mirror = Mirror()
    return task.mirror


def follow(task: AssemblyTask, changes: Iterable[Change], before: int) -> None:
    """Bring the task's mirror up to date after an operation: ``changes``, the log of the
    operation's store transaction, which began at version ``before``. The mirror may already
    hold a first part of them (a repair's check within the operation advanced it to a version in
    between): only the changes after its version are applied. A mirror at any other version is
    left stale (it rebuilds when next used)."""
    mirror = task.mirror
    if mirror is None or mirror.version is None:
        return
    now, at = task.kb.store.version, mirror.version
    if not before <= at <= now:
        mirror.invalidate()
        return
    mirror.advance(task.kb, [(c.op is Op.ASSERT, c.triple) for c in changes if c.version > at], at, now)


def remaining_actions(task: AssemblyTask) -> list[AssembleAction]:
    """The designators of the task's assemblages not yet established, in the order the
    executive takes them (its order of execution, each assemblage after the sub-assemblages it
    waits for), each computed against the beliefs as they will be when the earlier ones have
    been executed. An assemblage that is not specified, or has no connection, gets none (the
    validator then reports its missing action)."""
    m = task.model
    order = [a for a in task.order if a in task.scope] + [a for a in task.scope if a not in task.order]
    todo = [a for a in order if m.is_assemblage(a) and not m.established(a) and m.specified(a)
            and m.connection(a) is not None]
    ap = ActionPlanner(m)
    out: list[AssembleAction] = []
    while todo:
        # the first whose sub-assemblages are built (on a cycle among the rest: the first; the
        # validator then says what is wrong)
        i = next((k for k, x in enumerate(todo)
                  if all(m.established(b) or b in ap.established for b in m.subassemblages(x) if b != x)), 0)
        a = todo.pop(i)
        out.append(ap.action_for(a, len(out) + 1))
        ap.established.add(a)
    return out


def remaining_plan_json(task: AssemblyTask, asserted: Iterable[tuple[int, int, int]] = (),
                        retracted: Iterable[tuple[int, int, int]] = ()) -> dict:
    """The task's remaining plan as plan JSON: one step with the triples a repair ``asserted``
    and ``retracted`` (already applied to the beliefs), the actions still to execute, and the
    claim that it is complete."""
    kb = task.kb
    text = kb.text
    step = {"index": 1, "kind": "repair", "asserted": [[text(x) for x in t] for t in asserted],
            "retracted": [[text(x) for x in t] for t in retracted]}
    return {"target": text(task.plan.target), "root": text(task.root), "strategy": task.plan.strategy,
            "steps": [step], "complete": True,
            "actions": [a.to_json(kb) for a in remaining_actions(task)]}


def check_remaining(task: AssemblyTask, asserted: Iterable[tuple[int, int, int]] = (),
                    retracted: Iterable[tuple[int, int, int]] = ()) -> Report:
    """The independent validator's verdict on the task's remaining plan (see the module text), on
    the task's mirror of the beliefs (:func:`mirror_of`: the validator's own graph, not built
    again for each check)."""
    return validate_final(task.kb, remaining_plan_json(task, asserted, retracted), mirror=mirror_of(task))
