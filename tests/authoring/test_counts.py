"""Counts everywhere a product file has a list a user would repeat (issue 14): per-copy poses of
counted scene parts (``poses:``), one transform per copy of a connection type (``transforms:``),
counted scene connections and scene assemblages, and the documented limits."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from owlassembly import limits
from owlassembly.authoring import load_model, parse_model
from owlassembly.cli import main
from owlassembly.errors import LoadError

ROOT = Path(__file__).resolve().parents[2]
TRAY = ROOT / "docs" / "examples" / "table_tray.yaml"
NS = "http://example.org/products/table_tray#"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def variant(tmp_path, old: str, new: str) -> Path:
    text = TRAY.read_text()
    assert old in text, old
    p = tmp_path / "t.yaml"
    p.write_text(text.replace(old, new), encoding="utf-8")
    return p


def test_the_tray_table_plans_with_a_socket_pose_per_leg(capsys):
    code, out, err = run(capsys, "plan", str(TRAY), "--format", "json")
    assert code == 0, out + err
    data = json.loads(out)
    assert data["complete"] and data["validation"]["valid"]
    sockets = {a["connection_type"].rsplit("#", 1)[1]: tuple(a["transform"]["translation"])
               for a in data["actions"] if "LegInSocket" in a["connection_type"]}
    assert sockets == {"LegInSocket1": (0.5, 0.3, 0.0), "LegInSocket2": (-0.5, 0.3, 0.0),
                       "LegInSocket3": (-0.5, -0.3, 0.0), "LegInSocket4": (0.5, -0.3, 0.0)}
    legs = {a["part"] for a in data["actions"] if "LegInSocket" in a["connection_type"]}
    bolts = {a["part"] for a in data["actions"] if a["connection_type"].endswith("#LegBolted")}
    assert legs == {NS + f"Leg_{i}" for i in range(1, 5)} and bolts == {NS + f"Bolt_{i}" for i in range(1, 5)}
    # every bolt is taken out of its own tray slot first
    taken = {a["part"]: [t["connection"] for t in a["take_out_of_holder"]]
             for a in data["actions"] if a["connection_type"].endswith("#LegBolted")}
    assert taken == {NS + f"Bolt_{i}": [NS + f"Bolt_InTray_{i}"] for i in range(1, 5)}


def test_per_copy_poses_transforms_and_scene_connections_compile():
    m = load_model(TRAY)
    sc = m.scene
    assert [sc.parts[f"Leg_{i}"].pose.translation for i in range(1, 5)] == \
        [(x, -0.4, 0.0) for x in (0.1, 0.2, 0.3, 0.4)]
    assert {sc.parts[f"Bolt_{i}"].pose.relative_to for i in range(1, 5)} == {"Tray_1"}
    assert [m.connections[f"LegInSocket{i}"].transform.translation[0] for i in range(1, 5)] == [0.5, -0.5, -0.5, 0.5]
    assert "LegInSocket" not in m.connections and m.connection_families["LegInSocket"][0] == "LegInSocket1"
    # copy k of LegInserted uses socket k; the table (the fourth LegFixed) requires LegInserted4
    assert [m.assemblages[f"LegInserted{i}"].connection for i in range(1, 5)] == \
        [f"LegInSocket{i}" for i in range(1, 5)]
    assert m.assemblages["LegInserted"].connection == "LegInSocket1"
    conns = [sc.connections[f"Bolt_InTray_{i}"] for i in range(1, 5)]
    assert [(c.type, [n for n, _ in c.parts]) for c in conns] == \
        [(f"BoltInTray{i}", [f"Bolt_{i}", "Tray_1"]) for i in range(1, 5)]


TRAY_TRANSFORMS = """\
    transforms:
      - {reference: BoltTray, translation: -0.03 0.0 0.02}
      - {reference: BoltTray, translation: -0.01 0.0 0.02}
      - {reference: BoltTray, translation: 0.01 0.0 0.02}
      - {reference: BoltTray, translation: 0.03 0.0 0.02}
"""


def test_counted_scene_assemblages(tmp_path):
    """A counted scene assemblage takes copy i of a counted scene connection (here the tray's
    connection type has one transform, so every copy is of that type)."""
    p = variant(tmp_path, TRAY_TRANSFORMS, "    transform: {reference: BoltTray}\n")
    p.write_text(p.read_text().replace("assemblages:\n  LegInserted:",
                "assemblages:\n  BoltStored: {connection: BoltInTray}\n  LegInserted:")
                 + "  assemblages:\n    Stored: {type: BoltStored, connection: Bolt_InTray, count: 4,"
                 " established: false}\n", encoding="utf-8")
    m = load_model(p)
    assert [(a.name, a.connection, a.established) for a in m.scene.assemblages.values()] == \
        [(f"Stored_{i}", f"Bolt_InTray_{i}", False) for i in range(1, 5)]


@pytest.mark.parametrize("old,new,message", [
    ("poses: [0.1 -0.4 0.0, 0.2 -0.4 0.0, 0.3 -0.4 0.0, 0.4 -0.4 0.0]", "poses: [0.1 -0.4 0.0, 0.2 -0.4 0.0]",
     "2 poses for 4 copies"),
    ("{type: Leg, count: 4, poses:", "{type: Leg, pose: 0 0 0, count: 4, poses:", "not both"),
    ("Tray_1: {type: BoltTray, pose: 0.6 0.4 0.0}", "Tray_1: {type: BoltTray, poses: [0.6 0.4 0.0]}",
     "'poses' (one pose per copy) goes with 'count'"),
    ("parts: [Bolt, Tray_1], count: 4}", "parts: [Bolt, Tray_1], count: 3}", "the same count (4)"),
    ("{type: BoltInTray, parts: [Bolt, Tray_1], count: 4}", "{type: BoltInTray1, parts: [Bolt, Tray_1]}",
     "is a counted entry"),
    ("{type: BoltInTray, parts: [Bolt, Tray_1], count: 4}", "{type: BoltInTray, parts: [Bolt_1, Tray_1]}",
     "name one of BoltInTray1, BoltInTray2, BoltInTray3 ..."),
    ("Table: {repeat: LegFixed, count: 4}", "Table: {repeat: LegFixed, count: 5}",
     "has 4 transforms, one per copy, but assemblage type 'LegInserted5' is copy 5"),
    ("    transform: {reference: Leg, translation: 0.0 0.0 0.05}",
     "    transform: {reference: Leg}\n    transforms: [{reference: Leg}]", "exactly one of them"),
    ("    transform: {reference: Leg, translation: 0.0 0.0 0.05}", "    transforms: []", "lists no transform"),
])
def test_count_mistakes_exit_1_with_file_line_and_what_to_do(tmp_path, capsys, old, new, message):
    p = variant(tmp_path, old, new)
    code, out, err = run(capsys, "plan", str(p))
    assert code == 1, out + err
    assert message in err and "t.yaml:" in err and "Traceback" not in err


def test_transforms_count_against_the_limits(monkeypatch):
    monkeypatch.setattr(limits, "MAX_COUNT", 3)
    with pytest.raises(LoadError, match="count 4 is more than the limit of 3"):
        load_model(TRAY)


def test_a_transform_list_longer_than_the_total_budget_is_refused(monkeypatch):
    monkeypatch.setattr(limits, "MAX_TOTAL_COUNT", 10)
    with pytest.raises(LoadError, match="add up to more than 10"):
        load_model(TRAY)


def test_the_plane_still_reads_one_transform_per_connection():
    m = parse_model((ROOT / "src/owlassembly/models/products/plane.yaml").read_text(), "plane.yaml")
    assert m.connection_families == {} and "BoltInHolderSlot3" in m.connections
