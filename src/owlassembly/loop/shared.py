"""One executive among several on a shared cell (issue 15): the task works on a replica of the
shared beliefs (:mod:`owlassembly.sharedstore`), claims the assemblage and the parts of each
action it takes through the beliefs, and leaves what other agents claimed.

Claims are triples like any other belief, written in the same version-checked transaction as the
decision they guard::

    <Assemblage_3> oas:claimedBy "agent-2" .      # agent-2 is building it
    <Bolt_1>       oas:heldBy    "agent-2" .      # and handles this part (mobile or fixed)

so two agents can never take the same assemblage or the same part: the second writer loses the
version check, refreshes and sees the claim. A claim is released in the transaction that
reports the action's outcome.

The plan is shared too: the first agent plans and records the task's root in the cell
(``oas:taskRoot``); the others start from that root, and their scope is every assemblage the
root reaches through the sub-assemblage relation (paper §2.9), whoever planned it. A change
another agent made reaches the task as a perception (:meth:`SharedAssemblyTask.beliefs_changed`):
the scope is recomputed, and the task replans when the root is no longer fully specified.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..assembly.beliefs import AssemblyBeliefs
from ..vocab import OAS
from .executive import ActionRequest, AssemblyTask
from .failures import DetachAction

if TYPE_CHECKING:
    from ..kb import KnowledgeBase
    from ..terms import Term


class SharedAssemblyTask(AssemblyTask):
    """An :class:`~owlassembly.loop.executive.AssemblyTask` of agent ``agent`` on a shared cell.

    ``given`` are the individuals of the cell as loaded (what no plan created: a plan's
    assemblages and connections are taken back by erasing them, given ones by unlinking)."""

    def __init__(self, kb: KnowledgeBase, target: str, *, agent: str, given: set[int] | None = None,
                 gripper: str | None = None, **kwargs) -> None:
        self.agent = agent
        self.given = set(given or ())
        self._claimed_p = kb.terms.iri(OAS.claimedBy)
        self._held_p = kb.terms.iri(OAS.heldBy)
        self._me = kb.terms.literal(agent)
        super().__init__(kb, target, **kwargs)
        # each arm has its own gripper frame (the belief state's frames are per agent)
        self.beliefs = AssemblyBeliefs(self.plan.model, gripper=gripper or f"gripper_{agent}")
        self.pose_events = list(self.beliefs.events)

    # ------------------------------------------------------------------ scope
    def _refresh(self, initial: bool = False) -> None:
        super()._refresh(initial)
        self._rescope()

    def _rescope(self) -> None:
        """Every assemblage the root reaches through sub-assemblages, whoever planned it."""
        m = self.model
        seen: dict[int, None] = {}
        todo = [self.root]
        while todo:
            a = todo.pop(0)
            if a in seen or not m.is_assemblage(a):
                continue
            seen[a] = None
            todo.extend(m.subassemblages(a))
        scope = {a: None for a in self.scope if m.is_assemblage(a)}
        scope.update(seen)
        self.scope = scope
        for a in scope:
            if a not in self.given:
                self.created[a] = None
            c = m.connection(a)
            if c is not None and c not in self.given:
                self.created[c] = None

    # ------------------------------------------------------------------ claims
    def _claims(self, p: int) -> dict[int, int]:
        return {s: o for s, _p, o in self.kb.store.match(None, p, None)}

    def claimed_by_others(self) -> set[int]:
        return {a for a, who in self._claims(self._claimed_p).items() if who != self._me}

    def held_by_others(self) -> set[int]:
        return {x for x, who in self._claims(self._held_p).items() if who != self._me}

    def _available(self, a: int) -> bool:
        if a in self.claimed_by_others():
            return False
        c = self.model.connection(a)
        held = self.held_by_others()
        return not (held and c is not None and any(p in held for p in self.model.connection_parts(c)))

    def _action_parts(self, req: ActionRequest) -> list[int]:
        act = req.action
        if isinstance(act, DetachAction):
            return [act.part, *act.others]
        return [act.mobile, *act.fixed]

    def claim(self, req: ActionRequest) -> None:
        """Claim the action's assemblage and parts (inside the transaction that issues it)."""
        st = self.kb.store
        st.add(req.action.assemblage, self._claimed_p, self._me)
        for p in self._action_parts(req):
            st.add(p, self._held_p, self._me)
        self._log("claim", f"{self.agent} claims {self.kb.name(req.action.assemblage)} and "
                  + ", ".join(self.kb.name(p) for p in self._action_parts(req)), id=req.id)

    def release(self, req: ActionRequest) -> None:
        """Release every claim of this agent on the action's assemblage and parts."""
        st = self.kb.store
        st.remove(req.action.assemblage, self._claimed_p, self._me)
        for p in self._action_parts(req):
            st.remove(p, self._held_p, self._me)

    def _take_back_unexecuted(self, keep=()) -> list[int]:
        # what another agent is building stays: it is being executed
        return super()._take_back_unexecuted(keep=set(keep) | self.claimed_by_others())

    # ------------------------------------------------------------------ perception
    def beliefs_changed(self, added: list[tuple[Term, Term, Term]], removed: list[tuple[Term, Term, Term]],
                        old: int, new: int) -> bool:
        """Another agent changed the shared beliefs (the replica has applied the change): planning
        continues from the new beliefs. Returns True if the task replanned."""
        kb, m = self.kb, self.model
        quiet = {OAS.claimedBy, OAS.heldBy, kb.text(m.established_p)}
        structural = any(getattr(t[1], "value", None) not in quiet for t in (*added, *removed))
        self._log("perceive", f"{self.agent}: beliefs changed in the shared store (version {old} → {new}: "
                              f"+{len(added)} −{len(removed)} triples)", event="beliefs-changed")
        self._rescope()
        for a in self.scope:
            if m.established(a) and a not in self.established_order:
                self.established_order.append(a)
                if a not in self.built:
                    self.built.append(a)
        self.established_order = [a for a in self.established_order if m.is_assemblage(a) and m.established(a)]
        if structural:
            self.no_alternative.clear()
            if not m.specified(self.root) and not self.gave_up:
                self.replan(f"beliefs changed in the shared store (version {new})")
                return True
        return False


__all__ = ["SharedAssemblyTask"]
