"""Issue 14, "Done when", from a fresh user's side: products written from docs/authoring.md alone
(``tests/authoring/fresh/``, not the bundled examples) plan in one command; the impossible variant
exits 3 naming the part; bad input exits 1; a Protégé catalog resolves an import for ``plan``; the
bundled products' targets contain every part."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from owlassembly.authoring import compile_model_file, load_model
from owlassembly.cli import main

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent / "fresh"
DESK = HERE / "desk.yaml"
GEARBOX = HERE / "gearbox.yaml"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("path,actions", [(DESK, 8), (GEARBOX, 5)])
def test_one_command_plans_complete_and_validated(capsys, path, actions):
    code, out, err = run(capsys, "plan", str(path))
    assert code == 0, out + err
    assert f"actions ({actions}):" in out and "is fully specified" in out
    assert "validated: the independent plan validator agrees (0 violations)" in out
    assert err == ""


def test_desk_uses_each_leg_and_screw_once(capsys):
    code, out, _ = run(capsys, "plan", str(DESK), "--format", "json")
    assert code == 0
    moved = sorted(a["part"].rsplit("#", 1)[1] for a in json.loads(out)["actions"])
    assert moved == [f"Leg_{i}" for i in range(1, 5)] + [f"Screw_{i}" for i in range(1, 5)]


def test_three_screws_exit_3_naming_the_screw(capsys, tmp_path):
    p = tmp_path / "three.yaml"
    p.write_text(DESK.read_text().replace("Screw: {type: Screw, count: 4}", "Screw: {type: Screw, count: 3}"))
    code, out, _ = run(capsys, "plan", str(p))
    assert code == 3
    assert "INCOMPLETE" in out and re.search(r"hasAtomicPart exactly 1 Screw\b", out) and "no free ScrewM" in out


@pytest.mark.parametrize("argv,message", [
    (["plan", "{desk}", "--target", "desk:Dsk"], "did you mean 'desk:Desk'?"),
    (["explain", "{desk}", "--individual", "desk:Top1"], "did you mean 'desk:Top_1'?"),
    (["query", "parts", "desk:Desk_9", "{desk}"], "unknown IRI 'desk:Desk_9'"),
    (["plan", "{missing}"], "no such file"),
    (["plan", "{bad}"], "did you mean 'HoleF'?"),
    (["lint", "{bad}"], "did you mean 'HoleF'?"),
    (["load", "{bad}"], "did you mean 'HoleF'?"),
])
def test_bad_input_exits_1_with_a_hint(capsys, tmp_path, argv, message):
    bad = tmp_path / "bad.yaml"
    bad.write_text(DESK.read_text().replace("consumes: [PegM, HoleF]", "consumes: [PegM, HolF]"))
    names = {"{desk}": str(DESK), "{missing}": str(tmp_path / "nosuch.yaml"), "{bad}": str(bad)}
    code, out, err = run(capsys, *[names.get(a, a) for a in argv])
    assert code == 1, out + err
    assert message in err and "Traceback" not in err


def test_unknown_individual_points_to_the_individuals_list(capsys):
    code, _, err = run(capsys, "explain", str(DESK), "--individual", "desk:Top1")
    assert code == 1 and "--list individuals" in err


def test_lint_and_load_list_on_the_fresh_products(capsys):
    for path in (DESK, GEARBOX):
        code, out, err = run(capsys, "lint", str(path))
        assert code == 0 and out.startswith("0 findings"), out + err
    code, out, _ = run(capsys, "load", "--list", "individuals", str(DESK))
    assert code == 0 and {"desk:Leg_4", "desk:Screw_1", "desk:Top_1"} <= set(out.split())


def test_plan_through_a_protege_catalog(capsys, tmp_path):
    """An ontology that imports the compiled desk by IRI; catalog-v001.xml maps the IRI to the file."""
    (tmp_path / "sub").mkdir()
    compile_model_file(DESK, tmp_path / "sub" / "desk.ttl")
    ext = tmp_path / "ext.ttl"
    ext.write_text("@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
                   "<http://example.com/desk-ext> a owl:Ontology ; owl:imports <http://example.com/desk> .\n")
    # not beside ext.ttl (a catalog-v001.xml there would be used without --catalog, as Protégé does)
    (tmp_path / "catalogs").mkdir()
    cat = tmp_path / "catalogs" / "catalog-v001.xml"
    cat.write_text('<?xml version="1.0" encoding="UTF-8" standalone="no"?>\n'
                   '<catalog prefer="public" xmlns="urn:oasis:names:tc:entity:xmlns:xml:catalog">\n'
                   '  <uri id="desk" name="http://example.com/desk" uri="../sub/desk.ttl"/>\n</catalog>\n')
    code, out, err = run(capsys, "plan", str(ext), "--catalog", str(cat))
    assert code == 0, out + err
    assert "complete: Desk_1 (Desk)" in out and "validated:" in out
    # without the catalog: the unresolved import is reported before the missing target
    code, out, err = run(capsys, "plan", str(ext))
    assert code == 2
    lines = err.splitlines()
    assert "owl:imports http://example.com/desk is not resolved" in lines[0] and "--target" in lines[-1]


@pytest.mark.parametrize("product", ["plane", "car"])
def test_bundled_targets_contain_every_part(capsys, product):
    """`query parts @root --recursive --plan` lists every part the plan builds in, and for the plane
    that is every part of the product (20; the car leaves its spare body out)."""
    code, out, err = run(capsys, "query", "parts", "@root", "--recursive", "--plan", "--product", product,
                         "--format", "json")
    assert code == 0, out + err
    listed = set(json.loads(out)["parts"])
    code, out, _ = run(capsys, "plan", "--product", product, "--format", "json")
    data = json.loads(out)
    built = {p for a in data["actions"] for p in (a["part"], *a["with_parts"])}
    assert built == listed
    m = load_model(ROOT / "src" / "owlassembly" / "models" / "products" / f"{product}.yaml")

    def fixed(t: str) -> bool:
        return any(q == "FixedPart" or (q in m.parts and fixed(q)) for q in m.parts[t].parents)

    product_parts = {m.namespace + n for n, sp in m.scene.parts.items() if not fixed(sp.type)}
    spare = {"plane": set(), "car": {m.namespace + "CoupeBody_1"}}[product]   # the first body in IRI order is built in
    assert listed == product_parts - spare
    assert len(listed) == {"plane": 20, "car": 9}[product]


@pytest.mark.xfail(strict=True, reason="known gap (agenda detach, not authoring): taking a part out of a holder "
                   "leaves the established scene assemblage on the emptied holder connection, and the validator "
                   "rejects the plan (exit 4)")
def test_an_established_holder_assemblage_whose_part_is_taken_out(capsys, tmp_path):
    tray = (ROOT / "docs" / "examples" / "table_tray.yaml").read_text()
    transforms = tray[tray.index("    transforms:\n      - {reference: BoltTray"):tray.index("assemblages:\n")]
    text = tray.replace(transforms, "    transform: {reference: BoltTray}\n").replace(
        "assemblages:\n  LegInserted:", "assemblages:\n  BoltStored: {connection: BoltInTray}\n  LegInserted:")
    text += "  assemblages:\n    Stored: {type: BoltStored, connection: Bolt_InTray, count: 4}\n"
    p = tmp_path / "stored.yaml"
    p.write_text(text, encoding="utf-8")
    code, out, err = run(capsys, "plan", str(p))
    assert code == 0, out + err


def test_make_run_prints_a_concise_validated_complete_plan(capsys):
    """`make run` is `owlassembly plan` on the bundled plane: at most 40 lines, complete, validated."""
    code, out, err = run(capsys, "plan")
    assert code == 0, out + err
    lines = out.splitlines()
    assert len(lines) <= 40
    assert "actions (18):" in lines and any(x.startswith("complete: ToyPlane_1 (ToyPlane)") for x in lines)
    assert "validated: the independent plan validator agrees (0 violations)" in lines


def test_files_may_follow_the_options(capsys):
    """`owlassembly query parts @root --recursive --plan desk.yaml`, as a user types it."""
    code, out, err = run(capsys, "query", "parts", "@root", "--recursive", "--plan", str(DESK))
    assert code == 0, out + err
    assert out.startswith("Desk_1 contains 9 part(s)")
    code, _, err = run(capsys, "plan", str(DESK), "--no-such-option")
    assert code == 2 and "unrecognized arguments: --no-such-option" in err
