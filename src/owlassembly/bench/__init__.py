"""Benchmarks of the paper's experiments (§7, Figure 7): distractor parts, goal classes, a
closed-world PDDL baseline and the two-panel plot. Run through ``owlassembly bench``; none of
this is part of the unit test run (``tests/test_bench.py`` only smoke-tests it)."""

from .distractors import DISTRACTOR_NS, DistractorReport, PartType, add_distractors, part_types

__all__ = ["DISTRACTOR_NS", "DistractorReport", "PartType", "add_distractors", "part_types"]
