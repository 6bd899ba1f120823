"""A joint whose part already in the connection takes part through an affordance of no named type
(beyond tests/core/test_core_model_hooks.py, where the new part's is unnamed). Part of the fast
test set of ``make mutate``."""

from __future__ import annotations

from owlassembly.assembly.model import AssemblyModel
from owlassembly.models import ontology_catalog

from .test_core_model import CYCLE, OA_NS


def test_the_part_in_the_connection_may_take_part_through_an_unnamed_affordance(small_kb):
    kb = small_kb(CYCLE + "ex:b2 oa:hasAffordance ex:bare .\nex:bare a owl:NamedIndividual .\n"
                  "ex:C9 a ex:OnBlock ; oa:consumesAffordance ex:bare .\n", catalog=ontology_catalog())
    m = AssemblyModel(kb)
    needs = kb.iri(OA_NS + "needsAffordance")
    # b2's unnamed role sorts first: b2 is the upper part, b2 → b0 beside b2 → b1 → b0: no cycle
    assert m.distinct_part_filter(kb.iri("ex:C9"), needs, kb.iri("ex:b0_bottom"))
