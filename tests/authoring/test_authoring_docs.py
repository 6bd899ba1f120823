"""docs/authoring.md: every key of the format is documented, and the tutorial's commands run (each
exits 0; `plan` says complete and validated)."""

from __future__ import annotations

import ast
import re
import shlex
from pathlib import Path

import pytest

from owlassembly.authoring.__main__ import main as compile_main
from owlassembly.cli import main

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "authoring.md"


def tutorial_commands() -> list[str]:
    text = DOC.read_text(encoding="utf-8")
    block = re.search(r"```console\n(.*?)```", text, re.S)
    assert block, "the tutorial has a console block"
    return [line[2:] for line in block.group(1).splitlines() if line.startswith("$ ")]


def test_tutorial_has_commands():
    cmds = tutorial_commands()
    assert any(c.startswith("owlassembly plan docs/examples/table.yaml") for c in cmds)
    assert any(c.startswith("python -m owlassembly.authoring") for c in cmds)


@pytest.mark.parametrize("command", tutorial_commands())
def test_tutorial_command_runs(command, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "docs").symlink_to(ROOT / "docs")
    argv = shlex.split(command)
    if argv[:3] == ["python", "-m", "owlassembly.authoring"]:
        code = compile_main(argv[3:])
    else:
        assert argv[0] == "owlassembly"
        if argv[1] == "plan" and argv[2] == "table.ttl" and not (tmp_path / "table.ttl").exists():
            assert compile_main(["docs/examples/table.yaml", "-o", "table.ttl"]) == 0
        code = main(argv[1:])
    out, err = capsys.readouterr()
    assert code == 0, out + err
    if argv[1:2] == ["plan"] and "--format" not in argv:
        assert "complete:" in out and "validated: the independent plan validator agrees" in out


def schema_keys() -> set[str]:
    """Every key the reader accepts: the key tuples of its check_keys calls."""
    tree = ast.parse((ROOT / "src" / "owlassembly" / "authoring" / "schema.py").read_text(encoding="utf-8"))
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "check_keys" and len(node.args) >= 3:
            allowed = node.args[2]
            assert isinstance(allowed, ast.Tuple)
            out |= {e.value for e in allowed.elts if isinstance(e, ast.Constant)}
    return out


def test_every_key_the_reader_accepts_is_documented():
    text = DOC.read_text(encoding="utf-8")
    keys = schema_keys()
    assert {"poses", "transforms", "repeat", "count"} <= keys
    missing = sorted(k for k in keys if not re.search(rf"[`{{ ,]{k}\??[:`]", text))
    assert not missing, missing


def test_every_key_is_documented():
    text = DOC.read_text(encoding="utf-8")
    keys = ["name", "namespace", "prefix", "ontology", "label", "comment", "version", "affordance_types", "parts",
            "parent", "abstract", "graspable", "colour", "cad", "affordances", "type", "count", "grasp", "kind",
            "force", "opening", "contact", "pregrasp", "pose", "connections", "holder", "consumes", "blocks",
            "transform", "reference", "translation", "quaternion", "assemblages", "connection", "requires",
            "parents", "extends", "repeat", "target", "scene", "relative_to", "established"]
    missing = [k for k in keys if not re.search(rf"[`{{ ,]{k}\??[:`]", text)]
    assert not missing, missing
    for vocab in ("SlideInAffordanceM", "ScrewAffordanceF", "SnapInAffordanceM", "PinchGrasp", "CylindricalGrasp",
                  "TopGrasp", "SideGrasp", "PowerGrasp", "TripodGrasp", "SphericalGrasp", "PrecisionGrasp"):
        assert vocab in text, vocab
