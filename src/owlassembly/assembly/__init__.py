"""Assembly domain: vocabulary, structure queries, sub-assemblages, actions (paper §2, §3, §6)."""

from .model import AssemblyModel
from .vocabulary import KNOWROB, OWLASSEMBLY, AssemblyVocabulary

__all__ = ["KNOWROB", "OWLASSEMBLY", "AssemblyModel", "AssemblyVocabulary"]
