"""Satisfied-up-to statements as data: classify(s, C), specify(s, P, D, n), detach(s, P, x, n)."""

from __future__ import annotations

from dataclasses import dataclass

from ..classexpr import ClassExpr


@dataclass(frozen=True, slots=True)
class Classify:
    subject: int
    cls: ClassExpr

    def __post_init__(self) -> None:
        if self.cls is None:
            raise ValueError("classify needs a class")


@dataclass(frozen=True, slots=True)
class Specify:
    """A value of ``prop`` that is an instance of ``domain`` (a class expression, or an individual
    id wrapped as ``Individual``) is missing ``count`` times."""

    subject: int
    prop: int
    domain: ClassExpr | Individual
    count: int

    def __post_init__(self) -> None:
        if self.count < 1:
            raise ValueError("specify needs a positive count")


@dataclass(frozen=True, slots=True)
class Detach:
    subject: int
    prop: int
    value: Individual | ClassExpr  # an individual id wrapped as Individual, or a class expression
    count: int

    def __post_init__(self) -> None:
        if self.count < 1:
            raise ValueError("detach needs a positive count")


@dataclass(frozen=True, slots=True)
class Individual:
    """An individual used where a class expression could stand (item domains, detach values)."""

    id: int


@dataclass(frozen=True, slots=True)
class Individuals:
    """A list of individuals as an item domain (decision sharing with cardinality > 1)."""

    ids: tuple[int, ...]


Explanation = Classify | Specify | Detach
