"""rosbag2 recordings (issue 16): ``simulate --record DIR`` writes a bag that an independent reader
(``rosbags.rosbag2.Reader`` with the ROS 2 Jazzy typestore, the project's own types registered from
the definitions stored in the bag) decodes completely, whose last ``/tf`` poses are the belief
state's final poses, on the plane, the car, the documented examples and a generated product, with
faults and retries."""

from __future__ import annotations

import json
import random
from pathlib import Path

import pytest

from optional_extras import need

need("rosbags")

from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from owlassembly.belief import Pose
from owlassembly.cli import main
from owlassembly.loop import AssemblyTask, FaultSpec, simulate
from owlassembly.models.generate import random_product, to_yaml
from owlassembly.models.sources import load_source, require_target
from owlassembly.ros.bag import BagSink, read_source
from owlassembly.ros.scene import COLOURS, FIXTURE, HELD, LogicalClock, TaskWatch, Transform, world_poses

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "docs" / "examples").glob("*.yaml"))
TOPICS = {"/tf", "/tf_static", "/owlassembly/markers", "/owlassembly/actions", "/owlassembly/events"}


def read_bag(path: Path) -> list[tuple[str, str, int, object]]:
    """Every message of the bag, decoded independently of owlassembly: (topic, type, stamp, msg)."""
    ts = get_typestore(Stores.ROS2_JAZZY)
    out = []
    with Reader(path) as r:
        for c in r.connections:
            if c.msgtype not in ts.types:   # the project's own types: from the bag's definitions
                assert c.msgdef.data, c.msgtype
                ts.register(get_types_from_msg(c.msgdef.data, c.msgtype))
        for c, stamp, raw in r.messages():
            out.append((c.topic, c.msgtype, stamp, ts.deserialize_cdr(raw, c.msgtype)))
        assert r.message_count == len(out)
    return out


def transforms(msgs) -> list[Transform]:
    out = []
    for topic, _t, _s, m in msgs:
        if topic in ("/tf", "/tf_static"):
            for x in m.transforms:
                tr, q = x.transform.translation, x.transform.rotation
                out.append(Transform(x.header.frame_id, x.child_frame_id, Pose((tr.x, tr.y, tr.z), (q.x, q.y, q.z, q.w))))
    return out


def close(a: Pose, b: Pose, tol: float = 1e-9) -> bool:
    return (max(abs(x - y) for x, y in zip(a.translation, b.translation, strict=True)) < tol
            and (max(abs(x - y) for x, y in zip(a.quaternion, b.quaternion, strict=True)) < tol
                 or max(abs(x + y) for x, y in zip(a.quaternion, b.quaternion, strict=True)) < tol))


def record(tmp_path: Path, loaded, faults: str = "", seed: int = 0, name: str = "bag"):
    task = AssemblyTask(loaded.kb, require_target(loaded), strategy=loaded.strategy)
    spec = FaultSpec.parse(faults)
    spec.check(task)
    bag = tmp_path / name
    watch = TaskWatch(task, [BagSink(bag, source={"product": "x"})], clock=LogicalClock())
    ok, _lines = simulate(task, spec, seed=seed)
    watch.close()
    return task, ok, bag


def check_final(task, msgs) -> None:
    f = task.beliefs.frames
    names = {*f.objects(), *f.links()}
    tfs = transforms(msgs)
    assert {t.child for t in tfs} == names, "every frame of the belief state, by its name"
    latest = {t.child: t for t in tfs}
    for n in names:
        assert latest[n].parent == f.parent(n), n
        assert close(latest[n].pose, f.pose(n)), n
    wp = world_poses(tfs, f.world)
    for n in names:
        assert close(wp[n], f.world_pose(n)), n


def check_markers(task, msgs) -> None:
    arrays = [m for topic, _t, _s, m in msgs if topic == "/owlassembly/markers"]
    assert arrays
    objects = set(task.beliefs.frames.objects())
    for a in arrays:   # parts without a pose get a frame when an action first uses them
        assert {m.header.frame_id for m in a.markers} <= objects
        assert len({m.id for m in a.markers}) == len(a.markers) == len({m.header.frame_id for m in a.markers})
    assert {m.header.frame_id for m in arrays[-1].markers} == objects     # one marker per part
    last = {m.header.frame_id: m for m in arrays[-1].markers}
    for name, m in last.items():
        state = "fixture" if task.beliefs.is_fixture(name) else None
        if state:
            assert (m.color.r, m.color.g, m.color.b) == pytest.approx(COLOURS[FIXTURE][:3])


@pytest.mark.slow
@pytest.mark.parametrize("faults,seed", [("", 0), ("slip=0.4,vanish=Bolt_2@3,move=Chassis_1@2,missing=Nut_1", 5)])
def test_plane_bag_decodes_and_ends_in_the_belief_state(tmp_path, faults, seed):
    loaded = load_source(product="plane")
    task, ok, bag = record(tmp_path, loaded, faults, seed)
    assert (bag / "metadata.yaml").is_file() and list(bag.glob("*.mcap"))
    msgs = read_bag(bag)
    assert {topic for topic, *_ in msgs} == TOPICS
    check_final(task, msgs)
    check_markers(task, msgs)
    # the gripper holds parts along the way: some marker array shows a held part
    held = [m for topic, _t, _s, a in msgs if topic == "/owlassembly/markers" for m in a.markers
            if (m.color.r, m.color.g, m.color.b) == pytest.approx(COLOURS[HELD][:3])]
    assert held
    # the plane's parts name their CAD models: mesh markers; fixtures are boxes
    last = next(a for topic, _t, _s, a in reversed(msgs) if topic == "/owlassembly/markers")
    meshes = {m.mesh_resource for m in last.markers if m.type == 10}
    assert "package://owlassembly_models/plane/Chassis.stl" in meshes
    events = [m for topic, _t, _s, m in msgs if topic == "/owlassembly/events"]
    assert [e.index for e in events] == list(range(len(task.timeline)))
    assert [(e.kind, e.text) for e in events] == [(e.kind, e.text) for e in task.timeline]
    actions = [m for topic, _t, _s, m in msgs if topic == "/owlassembly/actions"]
    issued = [a for a in actions if a.status == "issued"]
    assert [a.id for a in issued] == list(task.issued)
    assert all(json.loads(a.json)["designator"] == a.designator for a in actions)
    stamps = [s for _topic, _t, s, _m in msgs]
    assert stamps == sorted(stamps)
    if faults:
        kinds = {e.kind for e in events}
        assert {"failure", "perceive", "replan"} <= kinds
        outcomes = {a.outcome for a in actions if a.status == "failed"}
        assert "grasp-slip" in outcomes and "part-missing" in outcomes
        assert any(a.attempt > 1 for a in issued)      # a retry
        perceived = [json.loads(e.data_json)["perception"]["kind"] for e in events if e.kind == "perceive"]
        assert "part-vanished" in perceived and "pose-changed" in perceived
    else:
        assert ok and task.done()


@pytest.mark.parametrize("path", [pytest.param(p, id=p.stem, marks=() if p.stem == "gearbox" else pytest.mark.slow)
                                  for p in EXAMPLES])
def test_documented_examples(tmp_path, path):
    loaded = load_source([path])
    task, _ok, bag = record(tmp_path, loaded, "slip=0.2", seed=1)
    msgs = read_bag(bag)
    check_final(task, msgs)
    check_markers(task, msgs)


def test_car_with_faults(tmp_path):
    loaded = load_source(product="car")
    task, _ok, bag = record(tmp_path, loaded, "slip=0.3", seed=2)
    msgs = read_bag(bag)
    check_final(task, msgs)
    check_markers(task, msgs)


@pytest.mark.slow
def test_generated_product_through_the_cli(tmp_path):
    gen = random_product(random.Random(11), spares=1)
    product = tmp_path / "gen.yaml"
    product.write_text(to_yaml(gen.spec), encoding="utf-8")
    bag = tmp_path / "genbag"
    assert main(["simulate", str(product), "--record", str(bag), "--faults", "slip=0.2", "--seed", "3"]) in (0, 3)
    msgs = read_bag(bag)
    assert {topic for topic, *_ in msgs} == TOPICS
    src = read_source(bag)
    assert src["files"] == [str(product)] and src["target"] == gen.target_iri
    # the same run again in-process ends in the poses the bag ends in
    task, _ok, _bag = record(tmp_path, load_source([product]), "slip=0.2", seed=3, name="again")
    check_final(task, msgs)


@pytest.mark.slow
def test_cli_plane_record_and_determinism(tmp_path, capsys):
    """The issue's 'done when': `simulate --product plane --record run_bag`."""
    a, b = tmp_path / "run_bag", tmp_path / "run_bag2"
    assert main(["simulate", "--product", "plane", "--record", str(a)]) == 0
    assert main(["simulate", "--product", "plane", "--record", str(b)]) == 0
    assert "recorded" in capsys.readouterr().err
    msgs = read_bag(a)
    assert len(msgs) > 50 and {topic for topic, *_ in msgs} == TOPICS
    assert read_source(a)["product"] == "plane"
    def raw(path):
        with Reader(path) as r:
            return [(c.topic, stamp, bytes(data)) for c, stamp, data in r.messages()]

    assert raw(a) == raw(b), "the same run gives the same messages at the same times (a logical clock)"
    # an empty directory is fine too
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["simulate", "--record", str(empty)]) == 0
    assert (empty / "metadata.yaml").is_file()


def test_bad_record_directories(tmp_path, capsys):
    full = tmp_path / "full"
    full.mkdir()
    (full / "x").write_text("x")
    afile = tmp_path / "afile"
    afile.write_text("x")
    for where, words in ((full, "not empty"), (afile, "a file of that name exists"),
                         (afile / "sub", "cannot be written")):
        assert main(["simulate", "--record", str(where)]) == 1
        err = capsys.readouterr().err
        assert err.startswith("error: --record") and words in err and "Traceback" not in err
    assert list(full.iterdir()) == [full / "x"]


def test_without_the_extra(monkeypatch, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "owlassembly.ros.bag", None)   # as if rosbags were not installed
    assert main(["simulate", "--record", "x"]) == 1
    assert "pip install 'owlassembly[ros]'" in capsys.readouterr().err
