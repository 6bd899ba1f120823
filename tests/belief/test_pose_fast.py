"""The pose fast paths give exactly what the checked pytransform3d calls give (issue 17)."""

from __future__ import annotations

import itertools
import math
import random

import numpy as np
import pytransform3d.rotations as pr
import pytransform3d.transformations as pt

from owlassembly.belief import Pose
from owlassembly.belief.pose import _quaternion_from_valid_rotation, _unit


def _random_rotations(n: int, seed: int) -> list[np.ndarray]:
    rnd = random.Random(seed)
    out = []
    for _ in range(n):
        q = [rnd.gauss(0, 1) for _ in range(4)]
        out.append(pr.matrix_from_quaternion(np.array(q) / np.linalg.norm(q)))
    # each branch of the conversion: trace > 0, and a half turn about x, y and z (trace = -1)
    for axis in np.eye(3):
        for angle in (math.pi, math.pi - 1e-3, math.pi + 1e-3):
            out.append(pr.matrix_from_axis_angle([*axis, angle]))
    return out


def test_quaternion_from_valid_rotation_is_bit_identical() -> None:
    branches = set()
    for R in _random_rotations(400, 1):
        tr = np.trace(R)
        branches.add("trace" if tr > 0 else ("x" if R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]
                                             else "y" if R[1, 1] > R[2, 2] else "z"))
        got = _quaternion_from_valid_rotation(R)
        want = pr.quaternion_from_matrix(R, strict_check=False)
        assert got.tobytes() == want.tobytes()
    assert branches == {"trace", "x", "y", "z"}


def test_products_and_inverses_as_before() -> None:
    """Composition and inversion give the same bits as the checked pytransform3d path did."""
    rnd = random.Random(2)
    poses = [Pose(tuple(rnd.uniform(-1, 1) for _ in range(3)), tuple(rnd.gauss(0, 1) for _ in range(4)))
             for _ in range(60)]
    for a, b in itertools.pairwise(poses):
        m = pt.concat(b._matrix, a._matrix, check=False)
        want = Pose(tuple(m[:3, 3]), tuple(pr.quaternion_xyzw_from_wxyz(pr.quaternion_from_matrix(m[:3, :3], strict_check=False))))
        got = a @ b
        assert got.translation == want.translation and got.quaternion == want.quaternion
        assert got.matrix().tobytes() == want.matrix().tobytes()
        inv = pt.invert_transform(a._matrix, check=False)
        want_inv = Pose(tuple(inv[:3, 3]), tuple(pr.quaternion_xyzw_from_wxyz(
            pr.quaternion_from_matrix(inv[:3, :3], strict_check=False))))
        assert a.inverse() == want_inv and a.inverse() is a.inverse()
        assert (a @ a.inverse()).isclose(Pose.identity())


def test_identity_is_shared_and_immutable() -> None:
    assert Pose.identity() is Pose.identity()
    assert Pose.identity() == Pose()
    assert not Pose.identity()._matrix.flags.writeable
    assert Pose.identity().inverse() == Pose.identity()


def _checked_pose(t, q) -> tuple:
    """What the constructor computed through pytransform3d's checked calls (before issue 17's
    fast path): the stored translation, quaternion and matrix."""
    q_wxyz = pr.check_quaternion(pr.quaternion_wxyz_from_xyzw(q), unit=True)
    quat = tuple(float(v) for v in pr.quaternion_xyzw_from_wxyz(q_wxyz))
    matrix = pt.transform_from_pq(np.concatenate([[float(v) for v in t], q_wxyz]))
    return tuple(float(v) for v in t), quat, matrix


def test_the_constructor_gives_the_bits_of_the_checked_calls() -> None:
    rnd = random.Random(3)
    cases = [((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)), ((1.0, -2.0, 3.5), (0.0, 0.0, 0.0, -1.0)),
             ((0.1, 0.2, 0.3), (1e-7, 0.0, 0.0, 1.0)), ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0, 1.0))]
    for _ in range(2000):
        scale = 10 ** rnd.uniform(-6, 3)
        cases.append((tuple(rnd.uniform(-5, 5) for _ in range(3)), tuple(scale * rnd.gauss(0, 1) for _ in range(4))))
    for t, q in cases:
        p = Pose(t, q)
        want_t, want_q, want_m = _checked_pose(t, q)
        assert p.translation == want_t and p.quaternion == want_q, (t, q)
        assert p._matrix.tobytes() == want_m.tobytes(), (t, q)
        assert all(type(v) is float for v in (*p.translation, *p.quaternion))


def test_unit_vectors_have_the_bits_of_numpys_norm():
    """``_unit`` takes ``sqrt(v.dot(v))`` directly for a contiguous float64 vector: the bits of
    ``v / np.linalg.norm(v)`` (and a strided or integer vector goes through ``norm`` itself)."""
    rng = np.random.default_rng(17)
    for _ in range(5000):
        v = rng.normal(size=int(rng.choice([3, 4]))) * 10.0 ** int(rng.integers(-9, 9))
        assert _unit(v).tobytes() == (v / np.linalg.norm(v)).tobytes()
    strided = rng.normal(size=8)[::2]
    assert _unit(strided).tobytes() == (strided / np.linalg.norm(strided)).tobytes()
    assert _unit(np.array([3, 4])).tolist() == [0.6, 0.8]
    zero = np.zeros(4)
    assert _unit(zero) is zero
