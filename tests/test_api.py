"""The public API: one import for a newcomer, and the shape of the library around it."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import owlassembly as oa

SRC = Path(oa.__file__).resolve().parent


def test_version_and_one_import_plan():
    assert oa.__version__.count(".") == 2
    loaded = oa.load_source(product="car")
    p = oa.plan(loaded.kb, loaded.target, strategy=loaded.strategy)
    assert p.status is oa.PlanStatus.COMPLETE and p.complete and not p.reused
    report = oa.validate(p)
    assert report.valid and report.violations == []
    assert oa.validate(p).valid  # the function is not shadowed by a submodule once imported


def test_every_public_name_resolves():
    for name in oa.__all__:
        assert getattr(oa, name) is not None
    assert issubclass(oa.OwlAssemblyError, Exception)
    assert isinstance(oa.KnowledgeBase(), oa.KnowledgeBase)


def test_files_record_their_target(tmp_path):
    """A compiled product names its target (oa:targetAssemblage): no --target needed."""
    from owlassembly.models import ontology_path, product_path

    loaded = oa.load_source([product_path("plane"), ontology_path("agenda")],
                            catalog={"http://owlassembly.org/ontology/assembly": ontology_path("assembly")})
    assert loaded.target == "http://owlassembly.org/products/plane#ToyPlane" and loaded.strategy is None
    p = oa.plan(loaded.kb, loaded.target)
    assert p.complete


def test_the_library_never_imports_the_command_line():
    """`cli/` is a front end: nothing outside it imports it (and the import is a fresh process)."""
    offenders = []
    for path in SRC.rglob("*.py"):
        if path.relative_to(SRC).parts[0] in ("cli", "__main__.py"):  # `python -m owlassembly` is the CLI
            continue
        text = path.read_text(encoding="utf-8")
        if "from owlassembly.cli" in text or "from .cli" in text or "from ..cli" in text:
            offenders.append(str(path.relative_to(SRC)))
    assert offenders == []
    code = "import sys, owlassembly.assembly.planning, owlassembly.service.tasks, owlassembly.bench.harness; " \
           "print(any(m.startswith('owlassembly.cli') for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
