"""Reading input files within bounds: :class:`FilePolicy` (what a load may read) and
:func:`read_bounded` (the bytes of a file, refused beyond the policy's size, roots, kinds and time)."""

from __future__ import annotations

import os
import stat
import time
from dataclasses import dataclass

from .. import limits
from ..errors import LoadError


@dataclass(frozen=True)
class FilePolicy:
    """What a load may read. The command line reads what its user names (``roots=None``); the
    service only regular files inside its data roots, within a time limit, and never quotes a
    file's content in an error (``quote_content=False``)."""

    roots: tuple[str, ...] | None = None      # real paths; a file must be inside one of them
    max_bytes: int = limits.MAX_ONTOLOGY_BYTES
    regular_only: bool = False
    timeout: float | None = None
    quote_content: bool = True
    #: the package paths a load uses when it names none (the service: its data roots)
    default_package_paths: tuple[str, ...] = ()

    @classmethod
    def inside(cls, roots, *, also=(), **kw) -> FilePolicy:
        """Regular files inside ``roots`` (the default package paths) and ``also``."""
        real = tuple(os.path.realpath(os.fspath(r)) for r in roots)
        return cls(real + tuple(os.path.realpath(os.fspath(r)) for r in also), regular_only=True,
                   quote_content=False, default_package_paths=real, **kw)

    def allows(self, path: str) -> bool:
        """Is ``path`` (after resolving symbolic links and '..') inside a root?"""
        if self.roots is None:
            return True
        real = os.path.realpath(path)
        return any(real == r or real.startswith(r.rstrip(os.sep) + os.sep) for r in self.roots)

    def check(self, path: str, what: str = "ontology file") -> None:
        if "\x00" in path:
            raise LoadError(f"the {what} path contains a NUL character", file=repr(path)[1:-1])
        if not self.allows(path):
            raise LoadError(f"this {what} is outside the data roots the service reads", file=path,
                            hint="put it under a --data-root directory of `owlassembly serve`")


CLI_POLICY = FilePolicy()


def read_bounded(path: str, policy: FilePolicy = CLI_POLICY, *, what: str = "ontology file",
                 max_bytes: int | None = None) -> bytes:
    """The bytes of a file, refusing (LoadError) what the policy does not allow: a path outside the
    roots, a file that is not a regular file (service), more than ``max_bytes``, a read slower than
    the timeout. Devices and FIFOs never block a service thread (opened non-blocking, then refused)."""
    policy.check(path, what)
    limit = policy.max_bytes if max_bytes is None else max_bytes
    flags = os.O_RDONLY | getattr(os, "O_CLOEXEC", 0)
    if policy.regular_only:
        flags |= getattr(os, "O_NONBLOCK", 0)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise LoadError("no such file", file=path,
                        hint="check the path or the --package-path roots" if what == "ontology file" else None) from None
    except IsADirectoryError:
        raise LoadError(f"is a directory, not a file ({what} expected)", file=path) from None
    except OSError as e:
        raise LoadError(f"cannot read {what}: {e.strerror}", file=path) from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise LoadError(f"is a directory, not a file ({what} expected)", file=path)
        if policy.regular_only and not stat.S_ISREG(st.st_mode):
            raise LoadError(f"not a regular {what} (devices, pipes and sockets are not read)", file=path)
        if stat.S_ISREG(st.st_mode) and st.st_size > limit:
            raise _too_big(path, what, limit)
        deadline = time.monotonic() + policy.timeout if policy.timeout else None
        chunks, n = [], 0
        while True:
            try:
                b = os.read(fd, min(1 << 20, limit + 1 - n))
            except BlockingIOError:  # pragma: no cover - regular files do not block
                raise LoadError(f"not a regular {what}", file=path) from None
            except OSError as e:
                raise LoadError(f"cannot read {what}: {e.strerror}", file=path) from None
            if not b:
                break
            chunks.append(b)
            n += len(b)
            if n > limit:
                raise _too_big(path, what, limit)
            if deadline is not None and time.monotonic() > deadline:
                raise LoadError(f"reading the {what} took longer than {policy.timeout:g} s", file=path)
        return b"".join(chunks)
    finally:
        os.close(fd)


def _too_big(path: str, what: str, limit: int) -> LoadError:
    return LoadError(f"the {what} is larger than {limit // limits.MiB} MiB, the limit for one {what}",
                     file=path, hint="split it into several files" if what == "ontology file" else None)



__all__ = ["CLI_POLICY", "FilePolicy", "read_bounded"]
