"""The plan picture: sub-assemblage hierarchy DAG, layered layout, PNG/SVG output, `owlassembly graph`."""

from __future__ import annotations

import json

import pytest

from owlassembly.assembly.actions import plan_actions
from owlassembly.assembly.graph import GraphError, draw, draw_plan, hierarchy, layered_layout, levels
from owlassembly.assembly.planning import plan
from owlassembly.cli import main
from owlassembly.kb import KnowledgeBase
from owlassembly.models.sources import bundled_product

AIRPLANE = "knowrob_assembly/owl/battat_airplane_test.owl"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def body(knowrob_dir):
    kb = KnowledgeBase.from_files([knowrob_dir / AIRPLANE], [knowrob_dir])
    p = plan(kb, "bt:BattatPlaneBody")
    return kb, p, plan_actions(p)


@pytest.fixture(scope="module")
def car():
    kb, target, strategy = bundled_product("car")
    p = plan(kb, target, strategy=strategy)
    return kb, p, plan_actions(p)


def _by_name(g):
    return {d["name"]: n for n, d in g.nodes(data=True)}


def test_hierarchy_of_the_airplane_body(body):
    kb, p, acts = body
    g = hierarchy(p, acts)
    names = _by_name(g)
    assert set(names) == {kb.name(a.assemblage) for a in acts}
    root = g.nodes[kb.text(p.root)]
    assert root["root"] and root["action"] == 4 and root["connection_type"] == "UpperBodySlideInFrame"
    assert root["mobile"] == "PlaneUpperBody_1" and len(root["fixed"]) == 3
    # edges: sub-assemblage -> assemblage
    assert g.has_edge(names["BottomWingOnChassis_16"], names["PlaneUnderBodyOnChassis_14"])
    assert g.has_edge(names["MotorGrillOnUnderBody_12"], names["BattatPlaneBody_1"])
    for u, v in g.edges:
        assert g.nodes[u]["action"] < g.nodes[v]["action"]      # children are made before their parents
    assert sorted(d["action"] for _n, d in g.nodes(data=True)) == list(range(1, 10))
    lv = levels(g)
    assert lv[names["BottomWingOnChassis_16"]] == 0
    assert lv[names["BattatPlaneBody_1"]] == 3
    assert all(lv[u] < lv[v] for u, v in g.edges)


def test_layout_is_deterministic_and_layered(car):
    kb, p, acts = car
    g = hierarchy(p, acts)
    pos = layered_layout(g)
    assert pos == layered_layout(hierarchy(p, acts))
    lv = levels(g)
    for n, (_x, y) in pos.items():
        assert y == lv[n]
    for k in set(lv.values()):
        row = sorted((pos[n][0], n) for n in pos if lv[n] == k)
        assert [n for _x, n in row] == sorted(n for n in pos if lv[n] == k)   # left to right by IRI
        assert sum(x for x, _n in row) == pytest.approx(0.0)                 # centred


@pytest.mark.slow
def test_draw_png_and_svg(body, tmp_path):
    kb, p, acts = body
    png = draw_plan(p, tmp_path / "body.png", acts)
    data = (tmp_path / "body.png").read_bytes()
    assert png.endswith("body.png") and data.startswith(PNG_MAGIC) and len(data) > 10_000
    draw_plan(p, tmp_path / "body.svg", acts)
    svg = (tmp_path / "body.svg").read_text(encoding="utf-8")
    assert "<svg" in svg and "BottomWingOnChassis_16" in svg and "Action order" in svg
    # same plan, same picture
    draw_plan(p, tmp_path / "again.svg", acts)
    assert (tmp_path / "again.svg").read_text(encoding="utf-8") == svg


def test_draw_rejects_unknown_formats(car, tmp_path):
    kb, p, acts = car
    with pytest.raises(GraphError):
        draw(hierarchy(p, acts), tmp_path / "car.jpg")


@pytest.mark.slow  # in `make test-slow` (CI runs both parts)
def test_graph_cycle_is_drawn(tmp_path):
    import networkx as nx

    g = nx.DiGraph()
    for n in ("a", "b", "c"):
        g.add_node(n, name=n, parts=[], fixed=[], action=None, specified=False)
    g.add_edges_from([("a", "b"), ("b", "c"), ("c", "a")])
    lv = levels(g)
    assert sorted(lv.values()) == [0, 1, 2]
    draw(g, tmp_path / "cycle.png")
    assert (tmp_path / "cycle.png").stat().st_size > 0


@pytest.mark.slow
def test_cli_graph(tmp_path, capsys, knowrob_dir):
    out = tmp_path / "car.png"
    assert main(["graph", "--product", "car", "-o", str(out)]) == 0
    assert out.read_bytes().startswith(PNG_MAGIC)
    assert "wrote" in capsys.readouterr().out
    svg = tmp_path / "sub" / "body.svg"
    # the directory is not created (issue 11): exit 1 naming it, nothing written
    assert main(["graph", "--product", "car", "-o", str(svg)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "does not exist" in err and str(svg.parent) in err
    assert not svg.parent.exists()
    svg.parent.mkdir()
    assert main(["graph", str(knowrob_dir / AIRPLANE), "--package-path", str(knowrob_dir),
                 "--target", "bt:BattatPlaneBody", "-o", str(svg), "--format", "json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["complete"] and d["actions"] == 9 and d["output"] == str(svg)
    assert svg.stat().st_size > 0 and "<svg" in svg.read_text(encoding="utf-8")
    assert main(["graph", "--product", "car", "-o", str(tmp_path / "car.jpg")]) == 2
    assert main(["graph", "--product", "car"]) == 2          # -o is required
