"""Pose values: KnowRob strings, matrices, pytransform3d pq order, composition (paper §3)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from owlassembly.belief import Pose

S = math.sqrt(0.5)


def test_identity() -> None:
    p = Pose.identity()
    assert p == Pose()
    assert p.translation == (0.0, 0.0, 0.0)
    assert p.quaternion == (0.0, 0.0, 0.0, 1.0)
    assert np.array_equal(p.matrix(), np.eye(4))
    m = p.matrix()
    m[0, 3] = 5.0  # a copy: the pose stays unchanged
    assert p.matrix()[0, 3] == 0.0


def test_knowrob_strings_are_xyz_and_xyzw() -> None:
    p = Pose.from_strings("0.1 -0.2 0.3", f"0 0 {S!r} {S!r}")
    assert p.translation == (0.1, -0.2, 0.3)
    assert p.quaternion == pytest.approx((0.0, 0.0, S, S))
    assert p.translation_string == "0.1 -0.2 0.3"
    assert Pose.from_strings(*p.to_strings()) == p


def test_quaternion_w_last_means_rotation_about_z() -> None:
    # 90 degrees about z: x axis goes to y axis (would be wrong if w were read first)
    p = Pose((1.0, 2.0, 3.0), (0.0, 0.0, S, S))
    assert p.apply([1.0, 0.0, 0.0]) == pytest.approx([1.0, 3.0, 3.0])
    assert p.matrix()[:3, :3] == pytest.approx(np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]]), abs=1e-12)


def test_pq_uses_pytransform3d_order() -> None:
    p = Pose((1.0, 2.0, 3.0), (0.0, 0.0, S, S))
    assert p.to_pq() == pytest.approx([1.0, 2.0, 3.0, S, 0.0, 0.0, S])
    assert Pose.from_pq([1.0, 2.0, 3.0, S, 0.0, 0.0, S]).isclose(p)


def test_quaternion_is_normalised() -> None:
    assert Pose(quaternion=(0.0, 0.0, 0.0, 2.0)).quaternion == (0.0, 0.0, 0.0, 1.0)
    q = Pose(quaternion=(1.0, 1.0, 1.0, 1.0)).quaternion
    assert q == pytest.approx((0.5, 0.5, 0.5, 0.5))


@pytest.mark.parametrize(("translation", "quaternion"), [
    ((0, 0), (0, 0, 0, 1)),
    ((0, 0, 0), (0, 0, 1)),
    ((0, 0, 0), (0, 0, 0, 0)),
    ((0, math.nan, 0), (0, 0, 0, 1)),
    ((0, 0, 0), (0, math.inf, 0, 1)),
])
def test_invalid_poses_are_rejected(translation, quaternion) -> None:
    with pytest.raises(ValueError):
        Pose(translation, quaternion)


@pytest.mark.parametrize(("t", "q"), [("1 2", "0 0 0 1"), ("1 2 x", "0 0 0 1"), ("1 2 3", "0 0 0 1 0"), ("", "")])
def test_invalid_strings_are_rejected(t: str, q: str) -> None:
    with pytest.raises(ValueError):
        Pose.from_strings(t, q)


def test_pose_is_frozen_and_hashable() -> None:
    p = Pose((1.0, 0.0, 0.0))
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.translation = (0.0, 0.0, 0.0)  # type: ignore[misc]
    assert {p, Pose((1.0, 0.0, 0.0))} == {p}


def test_non_pose_operand() -> None:
    with pytest.raises(TypeError):
        Pose() @ (1, 2, 3)  # type: ignore[operator]


def test_invalid_matrix_is_rejected() -> None:
    m = np.eye(4)
    m[0, 0] = 2.0
    with pytest.raises(ValueError):
        Pose.from_matrix(m)


# -- seeded random cases -------------------------------------------------------------------------

def test_matrix_round_trip(rng, random_pose, close) -> None:
    p = random_pose(rng)
    assert close(Pose.from_matrix(p.matrix()), p)
    assert close(Pose.from_pq(p.to_pq()), p)
    assert close(Pose.from_strings(*p.to_strings()), p, atol=1e-12)


def test_compose_with_inverse_is_identity(rng, random_pose, close) -> None:
    p = random_pose(rng)
    assert close(p @ p.inverse(), Pose.identity())
    assert close(p.inverse() @ p, Pose.identity())
    assert close(p.inverse().inverse(), p)


def test_composition_is_matrix_product_and_associative(rng, random_pose, close) -> None:
    a, b, c = random_pose(rng), random_pose(rng), random_pose(rng)
    assert np.allclose(a.compose(b).matrix(), a.matrix() @ b.matrix())
    assert close((a @ b) @ c, a @ (b @ c))
    assert close((a @ b).inverse(), b.inverse() @ a.inverse())
    point = rng.uniform(-1, 1, 3)
    assert (a @ b).apply(point) == pytest.approx(a.apply(b.apply(point)))


def test_negated_quaternion_is_the_same_pose(rng, random_pose) -> None:
    p = random_pose(rng)
    q = Pose(p.translation, tuple(-v for v in p.quaternion))
    assert p != q
    assert p.isclose(q)
