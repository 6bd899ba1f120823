"""``owlassembly load``: text and JSON output, exit codes 0 / 1 / 2, package paths and catalogs."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from owlassembly import cli
from owlassembly.cli import main
from owlassembly.cli.common import Command, add_common_load_args, load_kb_from_args
from owlassembly.ontology import locations

AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"

SMALL = """
<http://example.org/small> a owl:Ontology ; owl:imports <http://example.org/nowhere> .
ex:A a owl:Class .
ex:B rdfs:subClassOf ex:A , [ a owl:Restriction ; owl:onProperty ex:p ; owl:someValuesFrom ex:A ] .
ex:S rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:p ; owl:hasSelf true ] .
ex:p a owl:ObjectProperty .
ex:b1 a ex:B .
"""


@pytest.fixture
def small(tmp_path, write_ttl):
    return write_ttl(tmp_path / "small.ttl", SMALL)


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# ---------------------------------------------------------------------------------- output
def test_load_text(capsys, small):
    code, out, err = run(capsys, "load", str(small))
    assert code == 0, err
    assert err == ""
    assert f"files (1):\n  {small}\n" in out
    assert "triples:       " in out
    assert "named classes: 3" in out        # A, B, S
    assert "properties:    1" in out
    assert "individuals:   1" in out
    assert "someValuesFrom" in out
    assert "unsupported constructs (1):" in out and "hasSelf" in out
    assert "warnings (1):" in out and "http://example.org/nowhere" in out
    assert "notes: none" in out


def test_load_json(capsys, small):
    code, out, err = run(capsys, "load", "--format", "json", str(small))
    assert code == 0, err
    data = json.loads(out)
    assert data["files"] == [str(small)]
    assert data["counts"] == {"files": 1, "triples": data["counts"]["triples"], "classes": 3, "properties": 1,
                              "individuals": 1}
    assert data["counts"]["triples"] > 5
    assert data["profile"]["someValuesFrom"] == 1
    assert len(data["unsupported"]) == 1 and "hasSelf" in data["unsupported"][0]
    assert data["unresolved_imports"] == [{"iri": "http://example.org/nowhere", "importer": str(small)}]
    assert len(data["warnings"]) == 1
    assert data["notes"] == []


def test_load_strict_unresolved_import_is_bad_input(capsys, small):
    code, out, err = run(capsys, "load", "--strict", str(small))
    assert code == 1
    assert out == ""
    assert "http://example.org/nowhere" in err and str(small) in err
    assert "Traceback" not in err


def test_import_cycle_is_a_note(capsys, tmp_path, write_ttl):
    a = write_ttl(tmp_path / "a.ttl", "<http://example.org/a> a owl:Ontology ; owl:imports <http://example.org/a> .\n")
    cat = tmp_path / "catalog.txt"
    cat.write_text("http://example.org/a a.ttl\n")
    code, out, err = run(capsys, "load", "--format", "json", "--strict", "--catalog", str(cat), str(a))
    assert code == 0, err
    notes = json.loads(out)["notes"]
    assert len(notes) == 1 and "cycle" in notes[0]


# ---------------------------------------------------------------------------------- exit codes
def test_missing_file_is_exit_1(capsys, tmp_path):
    missing = tmp_path / "missing.owl"
    code, out, err = run(capsys, "load", str(missing))
    assert code == 1
    assert out == ""
    assert err.startswith("error: ") and str(missing) in err
    assert "Traceback" not in err


def test_malformed_turtle_is_exit_1_with_position(capsys, tmp_path, write_ttl):
    bad = write_ttl(tmp_path / "bad.ttl", "ex:a ex:b .\n")
    code, out, err = run(capsys, "load", "--format", "json", str(bad))
    assert code == 1
    assert out == ""
    assert f"{bad}:6:" in err


def test_malformed_xml_is_exit_1_with_position(capsys, tmp_path):
    bad = tmp_path / "bad.owl"
    bad.write_text('<?xml version="1.0"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">\n'
                   "<a>\n</rdf:RDF>\n")
    code, _, err = run(capsys, "load", str(bad))
    assert code == 1
    assert f"{bad}:4:" in err


@pytest.mark.parametrize("argv", [
    [], ["load"], ["nosuchcommand"], ["load", "--format", "yaml", "x.ttl"], ["load", "--bogus", "x.ttl"],
], ids=["no-command", "no-file", "unknown-command", "bad-format", "unknown-option"])
def test_usage_errors_are_exit_2(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert "usage:" in err


def test_help_is_exit_0(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0 and "load" in out
    code, out, _ = run(capsys, "load", "--help")
    assert code == 0 and "--package-path" in out and "--catalog" in out


# ---------------------------------------------------------------------------------- options
def test_package_paths_in_order(capsys, tmp_path, write_ttl):
    for root, name in (("r1", "First"), ("r2", "Second")):
        (tmp_path / root / "pkg").mkdir(parents=True)
        write_ttl(tmp_path / root / "pkg" / "x.ttl", f"ex:{name} a owl:Class .\n")
    main_ttl = write_ttl(tmp_path / "main.ttl",
                         "<http://example.org/m> a owl:Ontology ; owl:imports <package://pkg/x.ttl> .\n")
    code, out, err = run(capsys, "load", "--format", "json", "--package-path", str(tmp_path / "r2"),
                         "--package-path", str(tmp_path / "r1"), str(main_ttl))
    assert code == 0, err
    assert json.loads(out)["files"] == [str(main_ttl), str(tmp_path / "r2" / "pkg" / "x.ttl")]


def test_package_path_from_environment(capsys, tmp_path, monkeypatch, write_ttl):
    (tmp_path / "root" / "pkg").mkdir(parents=True)
    write_ttl(tmp_path / "root" / "pkg" / "x.ttl", "ex:X a owl:Class .\n")
    main_ttl = write_ttl(tmp_path / "main.ttl",
                         "<http://example.org/m> a owl:Ontology ; owl:imports <package://pkg/x.ttl> .\n")
    monkeypatch.setenv("OWLASSEMBLY_PACKAGE_PATH", os.pathsep.join([str(tmp_path / "nothing"), str(tmp_path / "root")]))
    assert locations.default_package_paths() == [str(tmp_path / "nothing"), str(tmp_path / "root")]
    code, out, err = run(capsys, "load", "--format", "json", str(main_ttl))
    assert code == 0, err
    assert json.loads(out)["unresolved_imports"] == []


def test_default_package_path_without_environment(monkeypatch, tmp_path):
    monkeypatch.delenv("OWLASSEMBLY_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("OWLASSEMBLY_KNOWROB", raising=False)
    checkout = locations.development_checkout()
    assert checkout is not None and (checkout / "pyproject.toml").is_file()  # the tests run from a checkout
    shared = checkout.parent / "shared" / "knowrob"
    expected = [str(shared)] if shared.is_dir() else [os.getcwd()]
    assert locations.default_package_paths() == expected


def test_knowrob_location_from_environment(monkeypatch, tmp_path):
    monkeypatch.delenv("OWLASSEMBLY_PACKAGE_PATH", raising=False)
    monkeypatch.setenv("OWLASSEMBLY_KNOWROB", str(tmp_path / "kr"))
    assert locations.knowrob_root() == tmp_path / "kr"
    assert locations.default_package_paths() == [str(tmp_path / "kr")]


def test_installed_package_has_no_checkout_fallback(monkeypatch, tmp_path):
    """An installed wheel does not look for ../shared relative to its own files."""
    monkeypatch.delenv("OWLASSEMBLY_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("OWLASSEMBLY_KNOWROB", raising=False)
    monkeypatch.setattr(locations, "development_checkout", lambda: None)
    monkeypatch.chdir(tmp_path)
    assert locations.knowrob_root() is None
    assert locations.default_package_paths() == [str(tmp_path)]


def test_catalog_file(tmp_path):
    (tmp_path / "sub").mkdir()
    cat = tmp_path / "sub" / "catalog.txt"
    cat.write_text("# comment\n\nhttp://example.org/a   a.ttl\nhttp://example.org/b\t/abs/b.owl\n")
    assert locations.read_catalog(cat) == {"http://example.org/a": str(tmp_path / "sub" / "a.ttl"),
                                     "http://example.org/b": "/abs/b.owl"}


def test_bad_catalog_is_exit_1(capsys, tmp_path, small):
    cat = tmp_path / "catalog.txt"
    cat.write_text("http://example.org/a a.ttl\njust-one-field\n")
    code, _, err = run(capsys, "load", "--catalog", str(cat), str(small))
    assert code == 1 and f"{cat}:2" in err
    code, _, err = run(capsys, "load", "--catalog", str(tmp_path / "none.txt"), str(small))
    assert code == 1 and "none.txt" in err


def test_registry_accepts_new_commands(capsys, monkeypatch, small):
    seen = {}

    def setup(parser):
        add_common_load_args(parser)
        parser.add_argument("--flag", action="store_true")

    def run_cmd(args):
        """A test command."""
        kb = load_kb_from_args(args)
        seen["triples"] = len(kb.store)
        seen["flag"] = args.flag
        return 0

    monkeypatch.setattr(cli, "COMMANDS", (*cli.COMMANDS, Command("testcmd", setup, run_cmd)))
    code, out, err = run(capsys, "testcmd", "--flag", str(small))
    assert code == 0, err
    assert seen["flag"] is True and seen["triples"] > 0
    assert "load" in [c.name for c in cli.COMMANDS]


# ---------------------------------------------------------------------------------- KnowRob
@pytest.mark.slow
def test_load_knowrob_airplane(capsys, knowrob_dir):
    code, out, err = run(capsys, "load", "--format", "json", "--package-path", str(knowrob_dir),
                         str(knowrob_dir / AIRPLANE))
    assert code == 0, err
    data = json.loads(out)
    assert data["counts"]["files"] == 28
    assert data["unresolved_imports"] == [] and data["warnings"] == []
    assert any("dimension.owl" in n for n in data["notes"])
    assert data["profile"]["propertyChainAxiom"] == 5


@pytest.mark.slow
def test_python_dash_m(small):
    res = subprocess.run([sys.executable, "-m", "owlassembly", "load", str(small)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "named classes: 3" in res.stdout
    res = subprocess.run([sys.executable, "-m", "owlassembly", "load", str(small) + ".missing"],
                         capture_output=True, text=True)
    assert res.returncode == 1 and "Traceback" not in res.stderr
    res = subprocess.run([sys.executable, "-m", "owlassembly"], capture_output=True, text=True)
    assert res.returncode == 2
