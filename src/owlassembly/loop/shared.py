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

from ..assembly.actions import ActionPlanner
from ..assembly.beliefs import AssemblyBeliefs
from ..classexpr import inv
from ..errors import OwlAssemblyError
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
        self._fixed_p = kb.terms.iri(OAS.fixedBy)
        self._me = kb.terms.literal(agent)
        #: per action id: the parts its claim took and built on
        self.claimed_parts: dict[str, tuple[list[int], list[int]]] = {}
        super().__init__(kb, target, **kwargs)
        # each arm has its own gripper frame (the belief state's frames are per agent)
        self.beliefs = AssemblyBeliefs(self.plan.model, gripper=gripper or f"gripper_{agent}")
        self.pose_events = list(self.beliefs.events)

    # ------------------------------------------------------------------ scope
    def _refresh(self, initial: bool = False) -> None:
        super()._refresh(initial)
        self._rescope()

    def _rescope(self) -> None:
        """Every assemblage of the task, whoever planned it."""
        m = self.model
        seen: dict[int, None] = {}
        # the root's sub-assemblages, and every assemblage a plan created in this cell (also those
        # linked to the root as partners, ``linkedByAssemblage``, rather than below it)
        todo = [self.root, *(a for a in m.assemblages() if a not in self.given)]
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

    def fixed_by_others(self) -> set[int]:
        return {x for x, who in self._claims(self._fixed_p).items() if who != self._me}

    def moving_group(self, part: int) -> list[int]:
        """The part and every part joined to it by an established connection of the task: what
        moves when the part is taken (a fixture's connection is released first, so it does not count)."""
        m = self.model
        seen: dict[int, None] = {}
        todo = [part]
        while todo:
            p = todo.pop()
            if p in seen:
                continue
            seen[p] = None
            for aff in m.r.values(p, m.hasAffordance):
                for c in m.r.values(aff, inv(m.consumes)):
                    if any(m.established(a) for a in m.assemblages_using(c) if a in self.scope):
                        todo.extend(x for x in m.connection_parts(c) if x not in seen)
        return list(seen)

    def _parts_of(self, a: int) -> tuple[list[int], list[int]]:
        """``(taken, fixed)`` parts of building assemblage ``a``: the mobile part the action would
        move, with what moves with it, and the other parts of its connection."""
        m = self.model
        c = m.connection(a)
        if c is None:
            return [], []
        parts = m.connection_parts(c)
        if self.to_detach and self.to_detach[0][0] == a:
            mobile: int | None = self.to_detach[0][1]
        else:
            try:
                mobile = ActionPlanner(m).action_for(a, 0).mobile
            except OwlAssemblyError:   # not executable yet: next_action says why
                return [], []
        if mobile is None:
            return [], parts
        taken = self.moving_group(mobile)
        return taken, [p for p in parts if p not in taken]

    def _available(self, a: int) -> bool:
        if a in self.claimed_by_others():
            return False
        held, fixed = self.held_by_others(), self.fixed_by_others()
        if not held and not fixed:
            return True
        taken, steady = self._parts_of(a)
        # a part another arm moves is neither taken nor built on; a part another arm builds on stays put
        return not (any(p in held or p in fixed for p in taken) or any(p in held for p in steady))

    def _action_parts(self, req: ActionRequest) -> list[int]:
        act = req.action
        if isinstance(act, DetachAction):
            return [act.part, *act.others]
        return [act.mobile, *act.fixed]

    def _claim_sets(self, req: ActionRequest) -> tuple[list[int], list[int]]:
        act = req.action
        mobile = act.part if isinstance(act, DetachAction) else act.mobile
        taken = self.moving_group(mobile)
        return taken, [p for p in self._action_parts(req) if p not in taken]

    def claim(self, req: ActionRequest) -> None:
        """Claim the action's assemblage, the parts it moves (``heldBy``) and those it builds on
        (``fixedBy``), inside the transaction that issues it."""
        st = self.kb.store
        taken, steady = self._claim_sets(req)
        self.claimed_parts[req.id] = (taken, steady)
        st.add(req.action.assemblage, self._claimed_p, self._me)
        for p in taken:
            st.add(p, self._held_p, self._me)
        for p in steady:
            st.add(p, self._fixed_p, self._me)
        self._log("claim", f"{self.agent} claims {self.kb.name(req.action.assemblage)}: takes "
                  + ", ".join(self.kb.name(p) for p in taken)
                  + (f"; builds on {', '.join(self.kb.name(p) for p in steady)}" if steady else ""), id=req.id)

    def release(self, req: ActionRequest | None = None) -> None:
        """Release every claim of this agent (on the action's assemblage and on any part)."""
        st = self.kb.store
        for p in (self._claimed_p, self._held_p, self._fixed_p):
            for s, _p, o in list(st.match(None, p, self._me)):
                st.remove(s, p, o)

    def _take_back_unexecuted(self, keep=()) -> list[int]:
        # what another agent is building stays: it is being executed
        return super()._take_back_unexecuted(keep=set(keep) | set(self._claims(self._claimed_p)))

    # ------------------------------------------------------------------ perception
    def beliefs_changed(self, added: list[tuple[Term, Term, Term]], removed: list[tuple[Term, Term, Term]],
                        old: int, new: int) -> bool:
        """Another agent changed the shared beliefs (the replica has applied the change): planning
        continues from the new beliefs. Returns True if the task replanned."""
        kb, m = self.kb, self.model
        quiet = {OAS.claimedBy, OAS.heldBy, OAS.fixedBy, kb.text(m.established_p)}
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
