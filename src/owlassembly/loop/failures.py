"""The executive's failure model: transient failures are retried, persistent ones change the beliefs.

A failed action is reported with a reason. The reasons fall into two classes, as in CRAM's failure
handling or the retry/fallback nodes of behaviour trees:

* **transient** (``grasp-slip``, ``blocked``, ``other``): nothing in the world is known to have
  changed. The action is retried at once, with the grasp that has failed least often first; after
  ``BACK_OFF_AFTER`` failures it *backs off*: any other action that is ready goes first. Only when
  the evidence says the part itself is bad (``suspect_after`` failures of that part with every
  grasp it offers) *and* another part can take its place (a replanning without the part is
  complete) is the part avoided. Without an alternative the executive keeps trying within two budgets — ``max_retries`` retries of one action
  and ``retry_budget`` failed attempts over the whole task — and then stops with an account that
  says exactly that (:func:`gave_up_text`).
* **persistent** (``part-missing``, ``wrong-variant``, ``part-defective``): the world is not as
  believed. The report becomes a perception (the part vanished, is another class, is defective)
  and planning continues from the changed beliefs.

A part found defective after it was built in is taken out again: the executive issues
:class:`DetachAction` designators for the established connections that join that part (and only
those), last established first, and replans with a spare once the part is free.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

#: retries of one action (the same assemblage with the same part) before the executive gives up on it
MAX_RETRIES = 10
#: failed attempts over the whole task before the executive stops
RETRY_BUDGET = 100
#: failures of one part, with every grasp it offers, before the part counts as suspect
SUSPECT_AFTER = 3
#: failures of one action after which it backs off (other ready actions go first); before that it
#: is retried at once with the grasp that failed least often
BACK_OFF_AFTER = 2

TRANSIENT_REASONS = ("grasp-slip", "blocked", "other")
PERSISTENT_REASONS = ("part-missing", "wrong-variant", "part-defective")
FAILURE_REASONS = ("grasp-slip", "part-missing", "wrong-variant", "blocked", "other", "part-defective")


def is_transient(reason: str) -> bool:
    return reason in TRANSIENT_REASONS


def plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def reason_words(reason: str, n: int) -> str:
    """``3 grasp slips``, ``1 blocked attempt``, ``2 failures``."""
    if reason == "grasp-slip":
        return plural(n, "grasp slip")
    if reason == "blocked":
        return plural(n, "blocked attempt")
    return plural(n, "failure")


def gave_up_text(part: str, part_type: str, failures: dict[str, int], budget: str) -> str:
    """``Bolt_4: 11 grasp slips, no other Bolt; gave up after the retry budget (...)``."""
    what = ", ".join(reason_words(r, n) for r, n in failures.items() if n)
    return f"{part}: {what}, no other {part_type}; gave up after the retry budget ({budget})"


@dataclass(frozen=True)
class DetachAction:
    """``Detach``: take ``part`` out of the established ``connection`` of ``assemblage`` (the other
    parts it joins stay where they are). Issued when a part that is built in must be replaced."""

    index: int
    assemblage: int
    connection: int
    connection_type: int
    part: int
    part_type: int
    others: tuple[int, ...]
    why: str

    # the names an executive reads off any action designator
    @property
    def mobile(self) -> int:
        return self.part

    @property
    def fixed(self) -> tuple[int, ...]:
        return self.others

    def designator(self, kb: KnowledgeBase) -> str:
        def obj(x, t=None):
            return f"[an, object, [type: '{kb.name(t)}'], [name: '{kb.name(x)}']]" if t is not None else \
                f"[an, object, [name: '{kb.name(x)}']]"
        parts = ["[type: 'Detach']", f"[part: {obj(self.part, self.part_type)}]"]
        parts += [f"[from-part: {obj(x)}]" for x in self.others]
        parts.append(f"[connection: [a, thing, [type: '{kb.name(self.connection_type)}'], "
                     f"[name: '{kb.name(self.connection)}']]]")
        return "[an, action, " + ", ".join(parts) + "]"

    def summary(self, kb: KnowledgeBase) -> str:
        return (f"{self.index}. Detach {kb.name(self.part)} from {', '.join(kb.name(x) for x in self.others)}"
                f" ({kb.name(self.connection_type)} {kb.name(self.connection)} of {kb.name(self.assemblage)});"
                f" {self.why}")

    def to_json(self, kb: KnowledgeBase) -> dict:
        return {"index": self.index, "type": "Detach", "assemblage": kb.text(self.assemblage),
                "connection": kb.text(self.connection), "connection_type": kb.text(self.connection_type),
                "part": kb.text(self.part), "part_type": kb.text(self.part_type),
                "from_parts": [kb.text(x) for x in self.others], "why": self.why,
                "designator": self.designator(kb)}


__all__ = [
    "BACK_OFF_AFTER",
    "FAILURE_REASONS",
    "MAX_RETRIES",
    "PERSISTENT_REASONS",
    "RETRY_BUDGET",
    "SUSPECT_AFTER",
    "TRANSIENT_REASONS",
    "DetachAction",
    "gave_up_text",
    "is_transient",
]
