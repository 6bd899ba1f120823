"""TermTable.iri_many: a batch of new IRIs kept as a segment answers like the dict."""

from __future__ import annotations

from owlassembly import terms as T
from owlassembly.terms import IRI, Literal, TermTable


def test_segment_lookups_interning_and_truncate(monkeypatch):
    monkeypatch.setattr(T, "_SEGMENT_MIN", 5)
    t = TermTable()
    a = t.iri("http://x/a")
    lit = t.literal("http://x/s3")  # a literal with an IRI's text is another term
    ids = t.iri_many([f"http://x/s{i}" for i in range(10)])
    assert type(ids) is range and list(ids) == list(range(2, 12))
    assert t.find_iri("http://x/s3") == 5 and t.iri("http://x/s3") == 5 and t.find(IRI("http://x/s9")) == 11
    assert t.find(Literal("http://x/s3")) == lit and t.text(5) == "http://x/s3" and t.term(5) == IRI("http://x/s3")
    assert t.is_iri(5) and t.find_iri("http://x/s10") is None
    # a batch with a known IRI or a repeat goes one by one, reusing ids
    assert t.iri_many(["http://x/a", "http://x/n1", "http://x/n2", "http://x/n3", "http://x/n4"]) == [a, 12, 13, 14, 15]
    assert t.iri_many([f"http://x/s{i}" for i in range(5)]) == [2, 3, 4, 5, 6]
    assert t.iri_many(["http://x/r"] * 6) == [16] * 6
    before = len(t)
    t.iri_many([f"http://x/u{i}" for i in range(7)])
    assert t.find_iri("http://x/u6") == before + 6
    t.truncate(before)
    assert len(t) == before and t.find_iri("http://x/u6") is None and t.find_iri("http://x/s9") == 11
    assert t.iri("http://x/u6") == before
    t.truncate(7)  # inside the first segment: its first ids stay
    assert t.find_iri("http://x/s4") == 6 and t.find_iri("http://x/s5") is None and len(t) == 7
    assert t.iri("http://x/s5") == 7
