"""DL reasoning extensions of paper §4 over a knowledge base: instances and values (§2.0 of the
reference), property ranges (§4.1), specializability (§4.2), satisfied-up-to explanations (§4.3)."""

from .core import Options, Reasoner
from .explain import Classify, Detach, Explanation, Specify

__all__ = ["Classify", "Detach", "Explanation", "Options", "Reasoner", "Specify"]
