import json

import pytest

from owlassembly.cli import main


def test_explain_text(knowrob_dir, capsys):
    rc = main(["explain", str(knowrob_dir / "knowrob_assembly/owl/assembly_test.owl"), "--package-path",
               str(knowrob_dir), "--individual", "assembly_test:BodyOnChassis_a"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "specify(BodyOnChassis_a, usesConnection, ChassisSnapInConnection and (linksAssemblage some ChassisWithAxles), 1)" in out


@pytest.mark.slow
def test_explain_class_json(knowrob_dir, capsys):
    rc = main(["explain", str(knowrob_dir / "knowrob_planning/owl/planning_test.owl"), "--package-path",
               str(knowrob_dir), "--individual", "planning_test:TestContainer_1", "--class", "knowrob:Sink",
               "--format", "json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    st = d["explanations"][0]["statements"]
    assert st == [{"kind": "classify", "subject": "http://knowrob.org/kb/planning_test.owl#TestContainer_1",
                   "class": "http://knowrob.org/kb/knowrob.owl#Sink"}]


def test_explain_unknown_individual(knowrob_dir, capsys):
    rc = main(["explain", str(knowrob_dir / "knowrob_planning/owl/planning_test.owl"), "--package-path",
               str(knowrob_dir), "--individual", "planning_test:Nobody"])
    assert rc == 1
    assert "unknown IRI" in capsys.readouterr().err
