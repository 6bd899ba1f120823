"""The one home of namespaces: the project's closed namespaces list exactly the terms its
ontologies declare, and a misspelt term fails where it is written."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from owlassembly import vocab
from owlassembly.models import ontology_path


def _declared(path: str, prefix: str) -> set[str]:
    text = Path(path).read_text(encoding="utf-8")
    return set(re.findall(rf"^{prefix}:(\w+)", text, re.M))


@pytest.mark.parametrize(("ns", "name", "prefix"), [(vocab.OA, "assembly", "oa"), (vocab.OAG, "agenda", "oag")])
def test_closed_namespace_matches_the_ontology(ns, name, prefix):
    assert ns.names == _declared(ontology_path(name), prefix)


def test_closed_namespace_rejects_unknown_terms():
    assert vocab.OA.usesConnection == vocab.ASSEMBLY_NS + "usesConnection"
    assert vocab.OA["hasAtomicPart"] in vocab.OA
    with pytest.raises(AttributeError, match="usesConection"):
        _ = vocab.OA.usesConection
    assert (vocab.ASSEMBLY_NS + "nothing") not in vocab.OA
