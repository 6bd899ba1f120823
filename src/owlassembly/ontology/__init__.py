"""Loading ontologies: RDF/XML and Turtle parsing, owl:imports over package roots and catalogs."""

from .loader import Document, Loader, LoadReport, Resolver, parse_document

__all__ = ["Document", "LoadReport", "Loader", "Resolver", "parse_document"]
