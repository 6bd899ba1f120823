"""owlassembly: OWL-enabled assembly planning for robotic agents (Beßler, Pomarlan, Beetz,
AAMAS 2018), in Python.

One import for a newcomer::

    import owlassembly as oa

    loaded = oa.load_source(product="plane")          # or oa.load_source(["my_product.ttl"])
    p = oa.plan(loaded.kb, loaded.target, strategy=loaded.strategy)
    print(p.status, p.verdict())
    report = oa.validate(p)                          # the independent plan validator
    assert report.valid

The layers, bottom up (see ARCHITECTURE.md): ``terms``/``vocab``/``store``/``classexpr``/``tbox``/
``kb`` (the belief state and the compiled TBox), ``reasoning`` (paper §4), ``agenda`` (§5),
``assembly`` (§2, §3, §6: the domain, the planning pipeline, action designators), ``loop`` (the
perception–action loop), and the front ends ``cli``, ``service`` and ``bench``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

__version__ = "0.2.0"

if TYPE_CHECKING:
    from .assembly.planning import Plan, PlanStatus, plan
    from .errors import OwlAssemblyError
    from .kb import KnowledgeBase
    from .models.sources import Loaded, load_source

#: the public API, resolved on first use (PEP 562): importing a submodule such as
#: ``owlassembly.validator`` — the independent plan validator — must not load the planner
_API = {
    "KnowledgeBase": "kb", "Loaded": "models.sources", "OwlAssemblyError": "errors", "Plan": "assembly.planning",
    "PlanStatus": "assembly.planning", "load_source": "models.sources", "plan": "assembly.planning",
}


def __getattr__(name: str):
    module = _API.get(name)
    if module is None:
        raise AttributeError(f"module 'owlassembly' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_API])


def validate(result: Plan):
    """Check a plan with the independent validator (:mod:`owlassembly.validator`): the plan's JSON
    (steps and action designators) is replayed against the knowledge base it was planned on,
    without the planner's code. Returns a report with ``valid`` and ``violations``."""
    from .assembly.actions import designators_json
    from .validator import validate_final

    data = result.to_json()
    data["actions"] = designators_json(result)
    return validate_final(result.kb, data)


__all__ = ["KnowledgeBase", "Loaded", "OwlAssemblyError", "Plan", "PlanStatus", "__version__", "load_source",
           "plan", "validate"]
