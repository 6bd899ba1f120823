"""The assembly model's hooks into the reasoner, beyond tests/core/test_core_model.py: the
taken-affordance hook speaks only about new values of the inverse of needsAffordance (an
affordance a connection consumes), of hasAffordance and of the inverse of usesConnection.
Part of the fast test set of ``make mutate``."""

from __future__ import annotations

from owlassembly.assembly.model import AssemblyModel
from owlassembly.classexpr import inv
from owlassembly.models import ontology_catalog

from .test_core_model import OA_NS, STACK


def test_the_hook_has_no_opinion_on_forward_needs(small_kb):
    kb = small_kb(STACK, catalog=ontology_catalog())
    m = AssemblyModel(kb)
    needs = kb.iri(OA_NS + "needsAffordance")
    b0_top = kb.iri("ex:b0_top")
    assert m.affordance_taken(b0_top, inv(needs))      # consumed by C1
    assert not m.affordance_taken(b0_top, needs)       # forward needs: no opinion, whatever b0_top is
    assert not m.affordance_taken(b0_top, kb.iri(OA_NS + "consumesAffordance"))
