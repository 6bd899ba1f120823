"""Where ontologies are found: the package roots searched for ``package://PKG/PATH`` imports, the
KnowRob location, and catalog files mapping import IRIs to local files.

Settings, in the order they win:

* ``--package-path DIR`` (command line) or ``package_paths=`` (library calls);
* ``$OWLASSEMBLY_PACKAGE_PATH`` (split on :data:`os.pathsep`): the package roots;
* ``$OWLASSEMBLY_KNOWROB``: the KnowRob location, a directory holding ``knowrob_assembly/``,
  ``knowrob_common/``, ... (one package root);
* development fallback only: ``../shared/knowrob`` beside a source checkout (a directory holding
  ``pyproject.toml`` two levels above this package). An installed wheel has no such fallback and
  uses the current directory.
"""

from __future__ import annotations

import os
from pathlib import Path

from .catalogs import read_catalog

PACKAGE_PATH_ENV = "OWLASSEMBLY_PACKAGE_PATH"
KNOWROB_ENV = "OWLASSEMBLY_KNOWROB"


def development_checkout() -> Path | None:
    """The source checkout this package runs from (``src/owlassembly`` inside it), else ``None``."""
    root = Path(__file__).resolve().parents[3]
    return root if (root / "pyproject.toml").is_file() and (root / "src" / "owlassembly").is_dir() else None


def knowrob_root() -> Path | None:
    """The KnowRob location: ``$OWLASSEMBLY_KNOWROB``, else ``../shared/knowrob`` beside a
    development checkout when it exists, else ``None``."""
    env = os.environ.get(KNOWROB_ENV)
    if env:
        return Path(env)
    checkout = development_checkout()
    if checkout is not None:
        shared = checkout.parent / "shared" / "knowrob"
        if shared.is_dir():
            return shared
    return None


def default_package_paths() -> list[str]:
    """``$OWLASSEMBLY_PACKAGE_PATH``, else the KnowRob location (:func:`knowrob_root`), else the
    current directory."""
    env = os.environ.get(PACKAGE_PATH_ENV)
    if env:
        return [p for p in env.split(os.pathsep) if p]
    root = knowrob_root()
    if root is not None:
        return [str(root)]
    return [os.getcwd()]


__all__ = ["KNOWROB_ENV", "PACKAGE_PATH_ENV", "default_package_paths", "development_checkout", "knowrob_root",
           "read_catalog"]
