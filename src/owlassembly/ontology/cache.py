"""A cache of loaded import closures: the interned terms and triples of a closure, keyed by what
was asked (files, package paths, catalog, strictness, file policy, parser versions, limits) and
checked against the SHA-256 of every file read and the result of every import resolution.

Only a load into a fresh knowledge base uses it (the ids then only depend on the closure). On a
hit every file is still read under the load's :class:`~owlassembly.ontology.loader.FilePolicy`
and hashed, and every import is resolved again; any difference (a file edited, a new file that
now shadows an import, a symbolic link moved) is a miss, and the closure is loaded and cached
anew. Parsing is what is saved (pyoxigraph, rdflib for the RDF/XML pyoxigraph rejects, and
py-horned-owl for functional syntax, OWL/XML and Manchester syntax). Import resolutions are
checked with their importer, so a Protégé catalog beside an importing file that changed is a miss.

Where and how: ``$OWLASSEMBLY_CACHE_DIR``, else ``$XDG_CACHE_HOME/owlassembly``, else
``~/.cache/owlassembly``; ``OWLASSEMBLY_CACHE=0`` switches it off. The directory is created
private (0700); a cache file is plain JSON (no pickle: nothing in it is executed), written
atomically (a temporary file renamed into place, 0600), and read only if it is a regular file
owned by this user and writable by no one else. A file that cannot be read, does not parse, or
does not have exactly the expected shape is ignored (and overwritten by the next load): a bad
cache costs a normal load, never an error. Closures under :data:`MIN_BYTES` are not cached
(parsing them is cheap).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import stat
import tempfile

from .. import limits, terms
from ..terms import BNode, Literal
from . import loader, order, owl2, syntax
from .files import read_bounded

FORMAT = 3  # 3: the triples in the defined order of ontology/order.py (issue 18)
#: closures whose files add up to fewer bytes are not cached
MIN_BYTES = 64 * 1024
#: the cache keeps at most this many closures and this many bytes: writing a new one removes the
#: least recently used (a hit counts as a use), so the directory never grows without bound
MAX_ENTRIES = 64
MAX_BYTES = 256 * 1024 * 1024


def cache_dir() -> str | None:
    if os.environ.get("OWLASSEMBLY_CACHE", "1").strip().lower() in ("0", "no", "off", "false"):
        return None
    d = os.environ.get("OWLASSEMBLY_CACHE_DIR")
    if d:
        return d
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "owlassembly")


_VERSIONS: list | None = None


def _versions() -> list:
    """What the cached content depends on besides the files: the parsers and this package's
    loading code (pyoxigraph's version; rdflib's, py-horned-owl's and our modules' size and mtime,
    which any upgrade or edit changes; importlib.metadata costs a quarter of a second to import)."""
    global _VERSIONS
    if _VERSIONS is None:
        import importlib.util

        import pyoxigraph

        out: list = [getattr(pyoxigraph, "__version__", None)]
        paths: list[str | None] = []
        for module in ("rdflib", "pyhornedowl"):
            try:
                spec = importlib.util.find_spec(module)
            except (ImportError, ValueError):
                spec = None
            paths.append(spec.origin if spec else None)
            if module == "pyhornedowl" and spec and spec.origin:   # the native parser beside __init__
                d = os.path.dirname(spec.origin)
                paths += sorted(os.path.join(d, n) for n in os.listdir(d) if n.endswith((".so", ".pyd")))
        paths += [loader.__file__, order.__file__, owl2.__file__, syntax.__file__, terms.__file__, __file__]
        for path in paths:
            try:
                st = os.stat(path) if path else None
                out.append([st.st_size, st.st_mtime_ns] if st else None)
            except OSError:
                out.append(None)
        _VERSIONS = out
    return _VERSIONS


def closure_key(files, package_paths, catalog, strict: bool, policy) -> dict:
    return {
        "format": FORMAT, "versions": _versions(),
        "limits": [limits.MAX_ONTOLOGY_BYTES, limits.MAX_IRI_CHARS, limits.MAX_LITERAL_CHARS,
                   limits.MAX_NESTING, limits.MAX_ENTITY_EXPANSION, limits.MAX_ENTITY_CHARS],
        "files": [[os.fspath(f), os.path.realpath(os.fspath(f))] for f in files],
        "package_paths": [os.fspath(p) for p in package_paths],
        "catalog": sorted([str(k), str(v)] for k, v in (catalog or {}).items()),
        "strict": bool(strict), "policy": repr(policy),
    }


def _path_for(key: dict) -> str | None:
    d = cache_dir()
    if not d:
        return None
    h = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:32]
    return os.path.join(d, f"closure-{h}.json")


# ---------------------------------------------------------------------------------- reading
def _is_str_list(x, n: int | None = None) -> bool:
    return isinstance(x, list) and (n is None or len(x) == n) and all(isinstance(v, str) for v in x)


def _valid(entry, key: dict) -> bool:
    """Exactly the shape :func:`save` writes (anything else: ignored)."""
    try:
        if not isinstance(entry, dict) or entry.get("key") != key:
            return False
        files, res, rep, terms, triples = (entry["files"], entry["resolutions"], entry["report"],
                                           entry["terms"], entry["triples"])
        if not isinstance(entry["initial_terms"], int) or entry["initial_terms"] < 0:
            return False
        if not (isinstance(files, list) and all(_is_str_list(f, 3) for f in files)):
            return False
        if not (isinstance(res, list) and all(isinstance(r, list) and len(r) == 3 and isinstance(r[0], str)
                                              and isinstance(r[1], str) and (r[2] is None or isinstance(r[2], str))
                                              for r in res)):
            return False
        if not (isinstance(rep, dict) and _is_str_list(rep["files"]) and _is_str_list(rep["warnings"])
                and _is_str_list(rep["notes"]) and isinstance(rep["ontologies"], dict)
                and all(isinstance(k, str) and isinstance(v, str) for k, v in rep["ontologies"].items())
                and isinstance(rep["unresolved_imports"], list)
                and all(_is_str_list(u, 2) for u in rep["unresolved_imports"])
                and isinstance(rep["triples_added"], int)
                and isinstance(rep["syntaxes"], dict)
                and all(isinstance(k, str) and isinstance(v, str) for k, v in rep["syntaxes"].items())):
            return False
        if not isinstance(terms, list):
            return False
        for t in terms:
            if not (isinstance(t, list) and t and t[0] in ("i", "b", "l")):
                return False
            if t[0] == "l":
                if not (len(t) == 4 and isinstance(t[1], str) and isinstance(t[2], str)
                        and (t[3] is None or isinstance(t[3], str))):
                    return False
            elif not _is_str_list(t, 2):
                return False
        n = entry["initial_terms"] + len(terms)
        return (isinstance(triples, list) and len(triples) % 3 == 0 and len(triples) // 3 == rep["triples_added"]
                and (not triples or (set(map(type, triples)) == {int} and min(triples) >= 0 and max(triples) < n)))
    except (KeyError, TypeError, AttributeError):
        return False


def _read_private(path: str) -> bytes | None:
    """The file's bytes if it is a regular file of ours that no one else may write."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode) or st.st_mode & 0o022:
            return None
        if hasattr(os, "geteuid") and st.st_uid != os.geteuid():
            return None
        if st.st_size > 8 * limits.MAX_ONTOLOGY_BYTES:
            return None
        with os.fdopen(fd, "rb", closefd=False) as f:
            return f.read()
    except OSError:
        return None
    finally:
        os.close(fd)


def lookup(key: dict, resolver, policy):
    """The cached closure if it is still what a load would give: ``(entry, [file bytes])``, else
    None. Files are read under ``policy`` (a file it refuses is a miss; the load then fails
    normally)."""
    path = _path_for(key)
    if path is None:
        return None
    raw = _read_private(path)
    if raw is None:
        return None
    try:
        entry = json.loads(raw)
    except (ValueError, RecursionError):
        return None
    if not _valid(entry, key):
        return None
    try:
        for given, real, sha in entry["files"]:
            if os.path.realpath(given) != real:
                return None
            data = read_bounded(given, policy)
            if hashlib.sha256(data).hexdigest() != sha:
                return None
        for imp, importer, target in entry["resolutions"]:
            if resolver.resolve(imp, importer) != target:
                return None
    except Exception:  # unreadable now, refused, ...: a miss (the normal load reports it)
        return None
    with contextlib.suppress(OSError):
        os.utime(path)  # used now: the last to be evicted (_evict)
    return entry


# ---------------------------------------------------------------------------------- writing
def save(key: dict, docs, resolutions, report, terms, initial_terms: int, triples: list[int]) -> None:
    """Write the closure just loaded (best effort: any error leaves no cache file)."""
    path = _path_for(key)
    if path is None or any(not d.sha256 for d in docs):
        return
    try:
        if sum(os.path.getsize(d.path) for d in docs) < MIN_BYTES:
            return
    except OSError:
        return
    out_terms: list[list[str | None]] = []
    for t in terms:
        if type(t) is str:
            out_terms.append(["i", t])
        elif type(t) is BNode:
            out_terms.append(["b", t.label])
        elif type(t) is Literal:
            out_terms.append(["l", t.lexical, t.datatype, t.language])
        else:
            return
    entry = {
        "key": key, "initial_terms": initial_terms,
        "files": [[d.path, os.path.realpath(d.path), d.sha256] for d in docs],
        "resolutions": [list(r) for r in resolutions],
        "report": {"files": list(report.files), "ontologies": dict(report.ontologies),
                   "warnings": list(report.warnings), "notes": list(report.notes),
                   "unresolved_imports": [list(u) for u in report.unresolved_imports],
                   "triples_added": report.triples_added, "syntaxes": dict(report.syntaxes)},
        "terms": out_terms, "triples": triples,
    }
    d = os.path.dirname(path)
    tmp = None
    try:
        os.makedirs(d, mode=0o700, exist_ok=True)
        st = os.stat(d)
        if hasattr(os, "geteuid") and st.st_uid != os.geteuid():
            return
        fd, tmp = tempfile.mkstemp(prefix=".closure-", suffix=".tmp", dir=d)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(entry, f, separators=(",", ":"))
        os.chmod(tmp, 0o600)
        os.replace(tmp, path)
        tmp = None
        _evict(d, keep=path)
    except (OSError, TypeError, ValueError):
        pass
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def _evict(d: str, keep: str) -> None:
    """Remove the least recently used closures of directory d beyond :data:`MAX_ENTRIES` or
    :data:`MAX_BYTES` (never ``keep``, the one just written)."""
    entries = []
    with os.scandir(d) as it:
        for e in it:
            if e.name.startswith("closure-") and e.name.endswith(".json") and e.is_file(follow_symlinks=False):
                try:
                    st = e.stat(follow_symlinks=False)
                except OSError:
                    continue
                entries.append((st.st_mtime_ns, e.name, st.st_size, e.path))
    entries.sort(reverse=True)  # newest first; ties by name, so the order is defined
    total = 0
    for i, (_m, _n, size, path) in enumerate(entries):
        total += size
        if path != keep and (i >= MAX_ENTRIES or total > MAX_BYTES):
            with contextlib.suppress(OSError):
                os.unlink(path)
