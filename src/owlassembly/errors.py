"""One root exception; subclasses also inherit the matching builtin and carry data."""

from __future__ import annotations


class OwlAssemblyError(Exception):
    """Root of every error this library raises on purpose."""


class LoadError(OwlAssemblyError, ValueError):
    """An ontology document could not be loaded. Names the file and, where known, line and column."""

    def __init__(self, message: str, *, file: str | None = None, line: int | None = None,
                 column: int | None = None, hint: str | None = None) -> None:
        self.file, self.line, self.column, self.hint = file, line, column, hint
        self.message = message
        where = file or "<input>"
        if line is not None:
            where += f":{line}"
            if column is not None:
                where += f":{column}"
        text = f"{where}: {message}"
        if hint:
            text += f" ({hint})"
        super().__init__(text)


class ImportResolutionError(LoadError):
    """An owl:imports IRI could not be resolved to a local file (raised only in strict mode)."""


class UnknownTermError(OwlAssemblyError, KeyError):
    """An IRI or prefixed name that the knowledge base does not know."""

    def __init__(self, name: str, what: str = "term", hint: str | None = None) -> None:
        self.name = name
        msg = f"unknown {what} {name!r}"
        if hint:
            msg += f"; {hint}"
        super().__init__(msg)

    def __str__(self) -> str:  # KeyError quotes its argument; keep the message readable
        return str(self.args[0])


class PlanningError(OwlAssemblyError, RuntimeError):
    """The planner was asked something it cannot do (unsatisfiable target, bad strategy...)."""


class BeliefConflictError(OwlAssemblyError, ValueError):
    """A reported or perceived fact conflicts with the belief state; nothing was changed."""
