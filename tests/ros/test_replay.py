"""``owlassembly perceive --from-bag DIR`` (issue 16): the perceptions recorded in a bag, replayed
into a new task, re-plan it offline as the same perceptions given directly do; a user's topic of
``std_msgs/msg/String`` perceptions (written here with rosbags' own writer) replays too."""

from __future__ import annotations

import json

import pytest

from optional_extras import need

need("rosbags")

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from owlassembly.cli import main
from owlassembly.loop import AssemblyTask
from owlassembly.models.sources import load_source


def run_json(capsys, argv) -> tuple[int, dict]:
    rc = main(argv)
    out = capsys.readouterr().out
    return rc, json.loads(out) if rc == 0 else {}


@pytest.mark.slow
def test_recorded_perceptions_replan_offline(tmp_path, capsys):
    bag = tmp_path / "bag"
    faults = "vanish=Bolt_2@3,move=Chassis_1@2,slip=0.2"
    assert main(["simulate", "--record", str(bag), "--faults", faults, "--seed", "4"]) in (0, 3)
    capsys.readouterr()
    rc, out = run_json(capsys, ["perceive", "--from-bag", str(bag), "--format", "json"])
    assert rc == 0
    kinds = [p["perception"]["kind"] for p in out["perceptions"]]
    assert sorted(kinds) == ["part-vanished", "pose-changed"]
    assert out["accepted"] == 2 and out["rejected"] == 0 and out["replans"] >= 1
    assert out["model"].startswith("the bag's metadata")
    # the same perceptions given directly to a new task give the same plan
    loaded = load_source(product="plane")
    task = AssemblyTask(loaded.kb, loaded.target, strategy=loaded.strategy)
    for p in out["perceptions"]:
        task.perceive(p["perception"])
    assert out["plan"] == {"complete": task.plan.complete, "steps": len(task.plan.steps),
                           "verdict": task.plan.verdict()}
    assert out["account"] == task.account()


def write_string_bag(path, topic: str, payloads: list[str]) -> None:
    ts = get_typestore(Stores.ROS2_JAZZY)
    String = ts.types["std_msgs/msg/String"]
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection(topic, "std_msgs/msg/String", typestore=ts)
        for i, p in enumerate(payloads):
            w.write(conn, 1_000_000_000 + i, bytes(ts.serialize_cdr(String(data=p), "std_msgs/msg/String")))


@pytest.mark.slow
def test_a_users_perception_topic(tmp_path, capsys):
    bag = tmp_path / "user"
    write_string_bag(bag, "/perception", [
        json.dumps({"kind": "part-vanished", "part": "plane:Bolt_1"}),
        json.dumps({"kind": "part-appeared", "part": "SpareBolt", "type": "plane:Bolt"}),
        json.dumps({"kind": "part-vanished", "part": "plane:NoSuchPart"}),
    ])
    rc, out = run_json(capsys, ["perceive", "--from-bag", str(bag), "--topic", "/perception", "--product", "plane",
                                "--format", "json"])
    assert rc == 0
    assert [p["accepted"] for p in out["perceptions"]] == [True, True, False]
    assert "NoSuchPart" in out["perceptions"][2]["message"]
    assert out["plan"]["complete"], "the spare bolt takes the vanished one's place"
    assert main(["perceive", "--from-bag", str(bag), "--topic", "/perception", "--product", "plane"]) == 0
    text = capsys.readouterr().out
    assert "2 accepted, 1 rejected" in text and "rejected: " in text and "next action: A1" in text


def test_bad_bags(tmp_path, capsys):
    assert main(["perceive", "--from-bag", str(tmp_path)]) == 1
    assert "not a rosbag2 bag" in capsys.readouterr().err
    bag = tmp_path / "user"
    write_string_bag(bag, "/perception", ["not json"])
    assert main(["perceive", "--from-bag", str(bag)]) == 1
    err = capsys.readouterr().err
    assert "no topic /owlassembly/events" in err and "/perception" in err
    assert main(["perceive", "--from-bag", str(bag), "--topic", "/perception", "--product", "plane"]) == 1
    assert "not a perception as JSON" in capsys.readouterr().err
    write_string_bag(tmp_path / "nosource", "/p", [json.dumps({"kind": "part-vanished", "part": "plane:Bolt_1"})])
    assert main(["perceive", "--from-bag", str(tmp_path / "nosource"), "--topic", "/p"]) == 1
    assert "give FILE... or --product" in capsys.readouterr().err
