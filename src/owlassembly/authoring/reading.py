"""Reading a product file: the YAML is composed into a :class:`~owlassembly.authoring.schema.Model`
(:func:`~owlassembly.authoring.schema.compose_model`), then checked across references
(:func:`~owlassembly.authoring.validate.validate`). Errors name file, line and field."""

from __future__ import annotations

import os

from .. import limits
from ..errors import LoadError
from ..ontology.loader import read_bounded
from .repeat import bind_connection_copies, expand_counts
from .schema import Model, compose_model
from .validate import validate


def read_model(path: str | os.PathLike) -> Model:
    """Read and validate a product file. Raises LoadError naming file, line and field."""
    path = os.fspath(path)
    data = read_bounded(path, what="product file", max_bytes=limits.MAX_PRODUCT_BYTES)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        raise LoadError(f"not UTF-8 text (byte {data[e.start]:#04x})", file=path, line=line,
                        hint="save the file as UTF-8") from None
    return parse_model(text, path)


def parse_model(text: str, file: str = "<input>") -> Model:
    """Compose and validate a product file's text."""
    model, target_where = compose_model(text, file)
    expand_counts(model)
    bind_connection_copies(model)
    validate(model, target_where)
    return model


__all__ = ["parse_model", "read_model"]
