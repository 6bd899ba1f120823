"""Issue 14: a user's own product end to end — YAML planned directly, repeated identical parts,
compile-time checks, the XML catalog, one exit code for bad input, did-you-mean, load --list."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from owlassembly import limits
from owlassembly.assembly.actions import designators_json, plan_actions
from owlassembly.assembly.planning import plan
from owlassembly.authoring import compile_model_file, load_model, parse_model
from owlassembly.authoring.__main__ import main as compile_main
from owlassembly.cli import main
from owlassembly.errors import LoadError, UnknownTermError
from owlassembly.models.sources import load_files, load_source
from owlassembly.ontology.locations import read_catalog
from owlassembly.validator import validate_final

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "docs" / "examples"
TABLE = EXAMPLES / "table.yaml"
NS = "http://example.org/products/table#"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# ------------------------------------------------------------------ 1. plan YAML / Turtle directly
def test_plan_yaml_directly_complete_and_validated(capsys):
    code, out, err = run(capsys, "plan", str(TABLE))
    assert code == 0, out + err
    assert "complete: Table_1 (Table) is fully specified" in out
    assert "validated: the independent plan validator agrees" in out
    assert "not resolved" not in err


def test_plan_compiled_turtle_alone_with_the_models_prefix(capsys, tmp_path):
    ttl = tmp_path / "table.ttl"
    compile_model_file(TABLE, ttl)
    code, out, err = run(capsys, "plan", str(ttl), "--target", "table:Table")
    assert code == 0, out + err
    assert "complete:" in out and "validated:" in out and "not resolved" not in err


def test_yaml_prefix_and_agenda_are_available():
    loaded = load_source([TABLE])
    assert loaded.target == NS + "Table"
    assert loaded.kb.expand("table:LegFixed") == NS + "LegFixed"
    assert "http://owlassembly.org/ontology/agenda" in loaded.kb.ontologies
    # the report names the YAML file, not the temporary file it was compiled to
    assert loaded.kb.reports[0].files[0] == str(TABLE)


@pytest.mark.parametrize("command", ["actions", "simulate"])
def test_other_commands_read_yaml(capsys, command):
    code, out, err = run(capsys, command, str(TABLE))
    assert code == 0, out + err


def test_validate_command_on_yaml(capsys, tmp_path):
    code, out, _ = run(capsys, "plan", str(TABLE), "--format", "json")
    assert code == 0
    plan_file = tmp_path / "plan.json"
    plan_file.write_text(out)
    code, out, err = run(capsys, "validate", str(plan_file), str(TABLE))
    assert code == 0, out + err


def test_xml_catalog(tmp_path):
    lib = tmp_path / "lib" / "lib.ttl"
    lib.parent.mkdir()
    lib.write_text("@prefix owl: <http://www.w3.org/2002/07/owl#> .\n<http://example.org/lib> a owl:Ontology .\n"
                   "<http://example.org/lib#C> a owl:Class .\n")
    main_ttl = tmp_path / "main.ttl"
    main_ttl.write_text("@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
                        "<http://example.org/main> a owl:Ontology ; owl:imports <http://example.org/lib> .\n")
    cat = tmp_path / "catalog-v001.xml"
    cat.write_text('<?xml version="1.0" encoding="UTF-8" standalone="no"?>\n'
                   '<catalog prefer="public" xmlns="urn:oasis:names:tc:entity:xmlns:xml:catalog">\n'
                   '  <uri id="lib" name="http://example.org/lib" uri="lib/lib.ttl"/>\n</catalog>\n')
    assert read_catalog(cat) == {"http://example.org/lib": str(lib)}
    kb = load_files([main_ttl], catalog=cat, strict=True)
    assert "http://example.org/lib" in kb.ontologies


def test_xml_catalog_refuses_entities(tmp_path, capsys):
    cat = tmp_path / "catalog-v001.xml"
    cat.write_text('<?xml version="1.0"?>\n<!DOCTYPE c [<!ENTITY a "x">]>\n'
                   '<catalog><uri name="http://e/a" uri="&a;"/></catalog>\n')
    with pytest.raises(LoadError, match="DTD or entities"):
        read_catalog(cat)
    code, _, err = run(capsys, "load", "--catalog", str(cat), str(TABLE))
    assert code == 1 and "catalog-v001.xml:2" in err


# ------------------------------------------------------------------ 2. repeated parts
def test_table_with_four_identical_legs_is_short_and_each_part_used_once():
    assert len(TABLE.read_text().splitlines()) <= 40
    kb = load_source([TABLE]).kb
    p = plan(kb, NS + "Table")
    assert p.complete, p.verdict()
    data = p.to_json()
    data["actions"] = designators_json(p)   # as `owlassembly plan` hands it to the validator
    report = validate_final(p.kb, data)
    assert report.valid, report.lines()
    mobile = [p.kb.name(a.mobile) for a in plan_actions(p)]
    assert sorted(mobile) == [f"Bolt_{i}" for i in range(1, 5)] + [f"Leg_{i}" for i in range(1, 5)]
    parts = sorted(p.kb.name(x) for x in p.model.parts(p.root))
    assert "Tabletop_1" in parts


def test_three_bolts_exits_3_naming_the_bolt(capsys):
    code, out, _ = run(capsys, "plan", str(EXAMPLES / "table_three_bolts.yaml"))
    assert code == 3
    assert "INCOMPLETE" in out and re.search(r"\bBolt\b", out) and "no free BoltThreadM" in out


def test_repeat_writes_numbered_copies_with_their_own_requirements():
    m = load_model(TABLE)
    assert [n for n in m.assemblages if n.startswith("LegFixed")] == ["LegFixed1", "LegFixed2", "LegFixed3",
                                                                       "LegFixed"]
    table = m.assemblages["Table"]
    assert table.connection == "LegBolted"
    reqs = [r for r, _ in table.requires]
    assert reqs == ["LegInserted4", "LegFixed1", "LegFixed2", "LegFixed3"]   # the table is the fourth copy
    for k in (1, 2, 3):      # copy k requires copy k
        assert [r for r, _ in m.assemblages[f"LegFixed{k}"].requires] == [f"LegInserted{k}"]
    assert (table.copy_number, m.assemblages["LegFixed2"].copy_number, m.assemblages["LegFixed"].copy_number) \
        == (4, 2, None)


def test_counted_requires_is_the_same_as_repeat():
    text = TABLE.read_text().replace("Table: {repeat: LegFixed, count: 4}",
                                     "Table: {connection: LegBolted, requires: [LegInserted, {type: LegFixed, count: 3}]}")
    m = parse_model(text, "t.yaml")
    assert [r for r, _ in m.assemblages["Table"].requires] == ["LegInserted", "LegFixed1", "LegFixed2", "LegFixed3"]


def test_copies_are_bounded(monkeypatch):
    monkeypatch.setattr(limits, "MAX_ASSEMBLAGE_COPIES", 5)
    with pytest.raises(LoadError, match="more than 5 copies"):
        load_model(TABLE)


def test_repeat_needs_count_and_no_connection():
    text = TABLE.read_text()
    with pytest.raises(LoadError, match=r"t.yaml:\d+: assemblages.Table.repeat: 'repeat' needs a 'count'"):
        parse_model(text.replace("{repeat: LegFixed, count: 4}", "{repeat: LegFixed}"), "t.yaml")
    with pytest.raises(LoadError, match="takes its connection from the repeated"):
        parse_model(text.replace("{repeat: LegFixed, count: 4}", "{repeat: LegFixed, count: 4, connection: LegBolted}"),
                    "t.yaml")
    with pytest.raises(LoadError, match="did you mean 'LegFixed'"):
        parse_model(text.replace("{repeat: LegFixed, count: 4}", "{repeat: LegFixd, count: 4}"), "t.yaml")


# ------------------------------------------------------------------ 3. compile-time checks
BASE = """product: {name: S, namespace: "http://example.org/s#", prefix: s}
parts:
  Shaft:
    affordances:
      - {name: ShaftEndM, type: SlideInAffordanceM}
      - {name: ShaftSeatF, type: SlideInAffordanceF}
      - {name: ShaftGrasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.04}}
  Nut:
    affordances:
      - {name: NutM, type: ScrewAffordanceM}
      - {name: NutF, type: SlideInAffordanceF}
      - {name: NutGrasp, grasp: {kind: PinchGrasp, force: 5, opening: 0.04}}
connections:
  C: {kind: slide, consumes: CONSUMES, transform: {reference: Shaft}}
assemblages:
  A: {connection: C}
target: A
"""


def test_connection_of_a_single_part_is_an_error():
    with pytest.raises(LoadError, match=r"s.yaml:14: connections.C: connection 'C' joins a single part"):
        parse_model(BASE.replace("CONSUMES", "[ShaftEndM, ShaftSeatF]"), "s.yaml")


def test_two_parts_of_one_type_are_allowed_when_listed():
    parse_model(BASE.replace("CONSUMES", "[ShaftEndM, ShaftSeatF]")
                .replace("A: {connection: C}", "A: {connection: C, parts: [{type: Shaft, count: 2}]}"), "s.yaml")


def test_male_meets_male_is_an_error():
    with pytest.raises(LoadError, match="no male and female affordance of the same kind"):
        parse_model(BASE.replace("CONSUMES", "[ShaftEndM, NutM]"), "s.yaml")
    parse_model(BASE.replace("CONSUMES", "[ShaftEndM, NutF]"), "s.yaml")   # male and female slide: fine


def test_affordance_only_on_abstract_parts_is_an_error():
    text = BASE.replace("CONSUMES", "[ShaftEndM, GhostF]").replace(
        "connections:", "  Ghost:\n    abstract: true\n    affordances:\n"
        "      - {name: GhostF, type: SlideInAffordanceF}\nconnections:")
    with pytest.raises(LoadError, match="offered only by abstract part types"):
        parse_model(text, "s.yaml")


def test_unconsumed_affordance_is_a_warning(capsys, tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(BASE.replace("CONSUMES", "[ShaftEndM, NutF]"))
    m = load_model(f)
    assert any("'ShaftSeatF'" in w and "consumed by no connection" in w for w in m.warnings)
    assert not any("NutGrasp" in w for w in m.warnings)   # grasps are not consumed by connections
    assert compile_main([str(f), "-o", str(tmp_path / "s.ttl")]) == 0
    assert "s.yaml:6: parts.Shaft.affordances[1]: warning" in capsys.readouterr().err


# ------------------------------------------------------------------ 5. errors
def test_compiler_exit_codes(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(BASE.replace("CONSUMES", "[ShaftEndM, NutM]"))
    assert compile_main([str(bad)]) == 1
    assert compile_main([str(tmp_path / "missing.yaml")]) == 1
    with pytest.raises(SystemExit) as e:
        compile_main([str(bad), "--check"])
    assert e.value.code == 2


def test_unknown_iri_did_you_mean():
    kb = load_source([TABLE]).kb
    with pytest.raises(UnknownTermError, match="did you mean 'table:Table'"):
        kb.iri("table:Tabel")
    with pytest.raises(UnknownTermError, match="did you mean 'table:Table'"):
        kb.iri("tabel:Table")
    with pytest.raises(UnknownTermError, match="did you mean 'table:LegFixed'"):
        kb.iri("LegFixd")


def test_load_list_names(capsys):
    code, out, _ = run(capsys, "load", "--list", "classes", str(TABLE))
    assert code == 0 and "table:LegFixed1" in out.splitlines() and "table:Leg" in out.splitlines()
    code, out, _ = run(capsys, "load", "--list", "individuals", str(TABLE), "--format", "json")
    assert code == 0 and "table:Leg_4" in json.loads(out)["individuals"]


def test_lint_quiet_on_the_projects_vocabulary(capsys):
    code, out, _ = run(capsys, "lint", str(TABLE))
    assert code == 0 and "hasAtomicPart" not in out and "0 findings" in out


# ------------------------------------------------------------------ 6. explain --product
def test_explain_with_product(capsys):
    code, out, err = run(capsys, "explain", "--product", "car", "--individual", "car:Chassis_1")
    assert code == 0, err
    assert "Chassis_1" in out
