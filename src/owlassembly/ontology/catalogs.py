"""Catalog files mapping import IRIs to local files: Protégé / OASIS XML catalogs
(``catalog-v001.xml``) and text catalogs of ``IRI PATH`` lines."""

from __future__ import annotations

import os
from urllib.parse import unquote, urlparse
from xml.parsers import expat

from ..errors import LoadError
from ..limits import MAX_CATALOG_BYTES
from .files import CLI_POLICY, read_bounded


def _read_xml_catalog(data: bytes, path: str) -> dict[str, str]:
    """A Protégé / OASIS XML catalog (``catalog-v001.xml``): every ``<uri name="IRI" uri="PATH"/>``
    element, in any namespace; ``xml:base`` is not supported. Parsed with expat without a DTD: a
    document type declaration or an entity declaration is refused (no entity expansion at all)."""
    base = os.path.dirname(os.path.abspath(path))
    out: dict[str, str] = {}
    parser = expat.ParserCreate(namespace_separator=" ")

    def refuse(*_args) -> None:
        raise LoadError("an XML catalog may not declare a DTD or entities", file=path,
                        line=parser.CurrentLineNumber, hint="remove the <!DOCTYPE ...> declaration")

    def start(name: str, attrs: dict[str, str]) -> None:
        if name.rsplit(" ", 1)[-1] != "uri":
            return
        iri, target = attrs.get("name"), attrs.get("uri")
        if not iri or not target:
            raise LoadError("a <uri> element needs the attributes name (the IRI) and uri (the file)",
                            file=path, line=parser.CurrentLineNumber)
        if target.startswith("file:"):
            target = unquote(urlparse(target).path)
        out.setdefault(iri, target if os.path.isabs(target) else os.path.join(base, target))

    parser.StartDoctypeDeclHandler = refuse
    parser.EntityDeclHandler = refuse
    def refuse_external(*_args) -> int:
        refuse()
        return 0

    parser.ExternalEntityRefHandler = refuse_external
    parser.StartElementHandler = start
    try:
        parser.Parse(data, True)
    except expat.ExpatError as e:
        raise LoadError(f"malformed XML catalog: {expat.ErrorString(e.code)}", file=path, line=e.lineno,
                        column=e.offset + 1) from None
    return out


def read_catalog(path: str | os.PathLike, policy=None) -> dict[str, str]:
    """Parse a catalog file: a Protégé XML catalog (``catalog-v001.xml``, ``<uri name="IRI"
    uri="PATH"/>`` elements), or text with one ``IRI <whitespace> PATH`` per line (blank lines and #
    comments skipped). Relative paths are relative to the catalog file."""

    path = os.fspath(path)
    data = read_bounded(path, policy or CLI_POLICY, what="catalog file", max_bytes=MAX_CATALOG_BYTES)
    if data.lstrip(b"\xef\xbb\xbf \t\r\n").startswith(b"<"):
        return _read_xml_catalog(data, path)
    try:
        lines = data.decode("utf-8").splitlines()
    except UnicodeDecodeError as e:
        raise LoadError(f"not UTF-8 text (byte {data[e.start]:#04x})", file=path,
                        line=data[:e.start].count(b"\n") + 1, hint="save the catalog as UTF-8") from None
    base = os.path.dirname(os.path.abspath(path))
    out: dict[str, str] = {}
    for lineno, raw in enumerate(lines, 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split(None, 1)
        if len(parts) != 2:
            raise LoadError("expected 'IRI PATH'", file=path, line=lineno)
        iri, target = parts[0], parts[1].strip()
        out[iri] = target if os.path.isabs(target) else os.path.join(base, target)
    return out


__all__ = ["read_catalog"]
