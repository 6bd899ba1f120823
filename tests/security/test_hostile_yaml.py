"""Hostile product (YAML) files for ``python -m owlassembly.authoring``: each refused with exit 1,
``error: FILE:LINE`` and the reason (no traceback), in bounded time and memory; nothing is
written to the output file."""

from __future__ import annotations

import time

import pytest
from hostile_support import PEAK_MB, assert_refused, peak_rss_mb, run_limited

from owlassembly.authoring.__main__ import main
from owlassembly.models import product_path

with open(product_path("car", "yaml"), encoding="utf-8") as _f:
    CAR = _f.read()
WHEEL_AFF = "      - {name: WheelSnapInF, type: SnapInAffordanceF, comment: The hub the axle end snaps into.}"
assert WHEEL_AFF in CAR


def car(old: str, new: str) -> str:
    assert old in CAR, old
    return CAR.replace(old, new, 1)


def alias_bomb(levels: int = 12) -> str:
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, levels)]
    return "\n".join(lines) + "\n" + CAR


SCENE_AFFORDANCES = "\n".join(f"      - {{name: Extra{i}, type: SnapInAffordanceF, count: 9000}}" for i in range(3))
MANY_AFFORDANCES = "\n".join(f"      - {{name: Extra{i}, type: SnapInAffordanceF, count: 1000}}" for i in range(101))

#: name -> (YAML text or bytes, what the message says, the line it names or None)
BAD_YAML = {
    "python-name-tag": (car("  name: ToyCar", "  name: !!python/name:os.system ToyCar"), "!!python/name:os.system", 9),
    "python-object-apply": (car("  name: ToyCar", '  name: !!python/object/apply:os.system ["true"]'),
                            "!!python/object/apply:os.system", 9),
    "python-module-key": (car("product:", "!!python/module:os product:"), "!!python/module:os", None),
    "binary-tag": (car("  label: toy car", "  label: !!binary aGVsbG8="), "!!binary", 10),
    "custom-tag": (car("  label: toy car", "  label: !shell rm -rf /"), "tag !shell", 10),
    "set-tag": (car("  label: toy car", "  label: !!set {a, b}"), "!!set", 10),
    "alias-bomb": (alias_bomb(), "aliases", 2),
    "anchor-and-alias": (car("  label: toy car", "  label: &l toy car\n  comment2: *l"), "aliases", None),
    "deep-flow-lists": ("[" * 50_000 + "]" * 50_000, "nested deeper than 64", 1),
    "deep-flow-maps": ("{a: " * 50_000 + "1" + "}" * 50_000, "nested deeper than 64", 1),
    "deep-block-maps": ("".join(" " * i + f"k{i}:\n" for i in range(200)) + " " * 200 + "v: 1\n",
                        "nested deeper than 64", None),
    "count-100000000": (car(WHEEL_AFF, "      - {name: WheelSnapInF, type: SnapInAffordanceF, count: 100000000}"),
                        "more than the limit of 10000", 52),
    "count-huge-int": (car(WHEEL_AFF, "      - {name: WheelSnapInF, type: SnapInAffordanceF, count: " + "9" * 5000 + "}"),
                       "count", 52),
    "count-zero": (car(WHEEL_AFF, "      - {name: WheelSnapInF, type: SnapInAffordanceF, count: 0}"), "at least 1", 52),
    "count-negative": (car(WHEEL_AFF, "      - {name: WheelSnapInF, type: SnapInAffordanceF, count: -3}"),
                       "at least 1", 52),
    "count-fraction": (car(WHEEL_AFF, "      - {name: WheelSnapInF, type: SnapInAffordanceF, count: 1.5}"),
                       "whole number", 52),
    "count-text": (car(WHEEL_AFF, '      - {name: WheelSnapInF, type: SnapInAffordanceF, count: "3"}'),
                   "whole number", 52),
    "count-bool": (car(WHEEL_AFF, "      - {name: WheelSnapInF, type: SnapInAffordanceF, count: yes}"),
                   "whole number", 52),
    "scene-affordances": (car(WHEEL_AFF, WHEEL_AFF + "\n" + SCENE_AFFORDANCES), "more than 100,000 affordances", 162),
    "counts-add-up": (car(WHEEL_AFF, WHEEL_AFF + "\n" + MANY_AFFORDANCES), "add up to more than 100,000", None),
    "yes-part-key": (car("  Seat:\n", "  yes:\n"), "'yes' is read by YAML as bool True", 77),
    "no-part-key": (car("  Seat:\n", "  no:\n"), "'no' is read by YAML as bool False", 77),
    "on-top-key": (car("target: ToyCar", "on: ToyCar"), "'on' is read by YAML as bool True", None),
    "null-key": (car("  Seat:\n", "  ~:\n"), "is read by YAML as NoneType", 77),
    "int-key": (car("  Seat:\n", "  1234:\n"), "is read by YAML as int", 77),
    "float-key": (car("  Seat:\n", "  2.5:\n"), "is read by YAML as float", 77),
    "yes-as-type-name": (car("Seat_1: {type: Seat,", "Seat_1: {type: yes,"), "'yes' is read by YAML as bool", None),
    "infinite-number": (car("force: 15,", "force: .inf,"), "expected a number", None),
    "nan-number": (car("force: 15,", "force: .nan,"), "expected a number", None),
    "merge-key": (car("  Seat:\n", "  Seat:\n    <<: {comment: x}\n"), "merge keys", None),
    "duplicate-key": (car("target: ToyCar", "target: ToyCar\ntarget: Chassis"), "duplicate key", None),
    "tab-indent": (car("  name: ToyCar", "\tname: ToyCar"), "malformed YAML", 9),
    "top-level-list": ("- a\n- b\n", "expected a mapping", 1),
    "top-level-scalar": ("just text\n", "expected a mapping", 1),
    "empty": ("", "empty product file", None),
    "not-utf8": (b"product:\n  name: \xff\xfe\n", "not UTF-8", 2),
    "too-big": ("# " + "x" * (5 * 1024 * 1024) + "\n" + CAR, "larger than 4 MiB", None),
    "timestamp-name": (car("  name: ToyCar", "  name: 2024-01-01"), "expected a text", 9),
}


@pytest.mark.parametrize("case", sorted(BAD_YAML))
def test_hostile_product_file_is_refused(case, tmp_path, capsys):
    content, says, line = BAD_YAML[case]
    src = tmp_path / "product.yaml"
    if isinstance(content, bytes):
        src.write_bytes(content)
    else:
        src.write_text(content, encoding="utf-8")
    out = tmp_path / "out.ttl"
    base = peak_rss_mb()
    t0 = time.monotonic()
    code = main([str(src), "-o", str(out)])
    err = capsys.readouterr().err
    where = f"product.yaml:{line}" if line else "product.yaml"
    assert_refused(code, err, names=where, says=says)
    assert not out.exists() and not (tmp_path / "out.ttl.tmp").exists()
    assert time.monotonic() - t0 < 20
    assert peak_rss_mb() - base < PEAK_MB


@pytest.mark.parametrize("case", ["alias-bomb", "count-100000000", "deep-flow-lists"])
def test_yaml_bombs_stay_under_200_MB_in_a_fresh_process(case, tmp_path):
    content, says, _line = BAD_YAML[case]
    src = tmp_path / "product.yaml"
    src.write_text(content, encoding="utf-8")
    r = run_limited([str(src)], module="owlassembly.authoring")
    assert_refused(r.code, r.err, names="product.yaml", says=says)
    assert r.peak_mb < PEAK_MB and r.seconds < 20


def test_the_bundled_products_are_within_the_bounds(tmp_path):
    for name in ("car", "plane"):
        assert main([str(product_path(name, "yaml")), "-o", str(tmp_path / f"{name}.ttl")]) == 0
