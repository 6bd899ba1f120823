"""Rigid transforms as immutable values (paper §3; KnowRob ``ps:hasTransform`` strings).

A :class:`Pose` is the pose of a child frame in a parent frame, ``T_parent_child``: it maps
child coordinates to parent coordinates. The quaternion is stored ``(x, y, z, w)`` (w last),
as in KnowRob's ``kr:quaternion "x y z w"`` strings. All rotation math goes through
pytransform3d, whose position-quaternion ("pq") order is ``(x, y, z, qw, qx, qy, qz)``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import pytransform3d.rotations as pr
import pytransform3d.transformations as pt

Vector3 = tuple[float, float, float]
QuaternionXYZW = tuple[float, float, float, float]

_IDENTITY_Q: QuaternionXYZW = (0.0, 0.0, 0.0, 1.0)


def _floats(values: Iterable[float], n: int, what: str) -> tuple[float, ...]:
    out = tuple(float(v) for v in values)
    if len(out) != n:
        raise ValueError(f"{what} needs {n} numbers, got {len(out)}")
    if not all(math.isfinite(v) for v in out):
        raise ValueError(f"{what} must be finite, got {out}")
    return out


def _unit(v: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """``pytransform3d.rotations.norm_vector`` (the same operations). For a contiguous vector of
    float64, ``np.linalg.norm`` is ``sqrt(v.dot(v))`` (numpy computes it so); taken directly it
    costs a third (both square roots are the correctly rounded IEEE one)."""
    if v.ndim == 1 and v.dtype == np.float64 and v.flags.c_contiguous:
        n = math.sqrt(v.dot(v))
    else:
        n = float(np.linalg.norm(v))
    return v if n == 0.0 else v / n


def _parse(text: str, n: int, what: str) -> tuple[float, ...]:
    try:
        values = [float(tok) for tok in text.split()]
    except ValueError:
        raise ValueError(f"{what} string {text!r} is not {n} numbers") from None
    return _floats(values, n, f"{what} string {text!r}")


def _quaternion_from_valid_rotation(R: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """``pytransform3d.rotations.quaternion_from_matrix(R, strict_check=False)`` for a rotation
    matrix known to be valid (a product of valid transforms): the same arithmetic, step by step,
    without the orthonormality and determinant checks that cost most of its time (with
    ``strict_check=False`` they only warn), on Python floats (the same IEEE operations, ``sqrt``
    correctly rounded in both). ``tests/belief/test_pose_fast.py`` checks that both give the same
    bits."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
    trace = r00 + r11 + r22
    if trace > 0.0:
        sqrt_trace = math.sqrt(1.0 + trace)
        q = (0.5 * sqrt_trace, 0.5 / sqrt_trace * (r21 - r12), 0.5 / sqrt_trace * (r02 - r20),
             0.5 / sqrt_trace * (r10 - r01))
    elif r00 > r11 and r00 > r22:
        sqrt_trace = math.sqrt(1.0 + r00 - r11 - r22)
        q = (0.5 / sqrt_trace * (r21 - r12), 0.5 * sqrt_trace, 0.5 / sqrt_trace * (r10 + r01),
             0.5 / sqrt_trace * (r02 + r20))
    elif r11 > r22:
        sqrt_trace = math.sqrt(1.0 + r11 - r00 - r22)
        q = (0.5 / sqrt_trace * (r02 - r20), 0.5 / sqrt_trace * (r10 + r01), 0.5 * sqrt_trace,
             0.5 / sqrt_trace * (r21 + r12))
    else:
        sqrt_trace = math.sqrt(1.0 + r22 - r00 - r11)
        q = (0.5 / sqrt_trace * (r10 - r01), 0.5 / sqrt_trace * (r02 + r20), 0.5 / sqrt_trace * (r21 + r12),
             0.5 * sqrt_trace)
    return np.array(q)


@dataclass(frozen=True, slots=True)
class Pose:
    """Pose of a frame in its parent frame: translation (x, y, z) and unit quaternion (x, y, z, w).

    The quaternion is normalised on construction. Compose with ``@``:
    ``T_a_c = T_a_b @ T_b_c``.
    """

    translation: Vector3 = (0.0, 0.0, 0.0)
    quaternion: QuaternionXYZW = _IDENTITY_Q
    _matrix: npt.NDArray[np.float64] = field(init=False, repr=False, compare=False)
    _inverse: Pose | None = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self) -> None:
        t = _floats(self.translation, 3, "translation")
        q = _floats(self.quaternion, 4, "quaternion")
        if math.hypot(*q) < 1e-12:
            raise ValueError(f"quaternion {q} has zero norm")
        # What ``pr.check_quaternion(pr.quaternion_wxyz_from_xyzw(q), unit=True)``, then
        # ``pr.quaternion_xyzw_from_wxyz`` and ``pt.transform_from_pq`` compute, step by step and
        # in the same order (each normalises its input again), without their argument checks and
        # intermediate arrays: the same bits (``tests/belief/test_pose_fast.py``), a fifth of the time.
        q1 = _unit(np.asarray(q, dtype=np.float64))                  # quaternion_wxyz_from_xyzw
        q2 = _unit(np.array([q1[3], q1[0], q1[1], q1[2]]))           # check_quaternion(unit=True)
        w, x, y, z = _unit(q2).tolist()      # quaternion_xyzw_from_wxyz and matrix_from_quaternion
        object.__setattr__(self, "translation", t)
        object.__setattr__(self, "quaternion", (x, y, z, w))
        x2, y2, z2 = 2.0 * x * x, 2.0 * y * y, 2.0 * z * z
        xy, xz, yz = 2.0 * x * y, 2.0 * x * z, 2.0 * y * z
        xw, yw, zw = 2.0 * x * w, 2.0 * y * w, 2.0 * z * w
        matrix = np.array([[1.0 - y2 - z2, xy - zw, xz + yw, t[0]],
                           [xy + zw, 1.0 - x2 - z2, yz - xw, t[1]],
                           [xz - yw, yz + xw, 1.0 - x2 - y2, t[2]],
                           [0.0, 0.0, 0.0, 1.0]])
        matrix.flags.writeable = False
        object.__setattr__(self, "_matrix", matrix)

    # -- constructors ------------------------------------------------------------------------
    @classmethod
    def identity(cls) -> Pose:
        """The identity transform (one shared instance: a Pose is immutable, its matrix read-only)."""
        if cls is Pose:
            return _IDENTITY
        return cls()

    @classmethod
    def from_strings(cls, translation: str, quaternion: str) -> Pose:
        """From KnowRob strings: ``kr:translation "x y z"`` and ``kr:quaternion "x y z w"``."""
        return cls(_parse(translation, 3, "translation"),  # type: ignore[arg-type]
                   _parse(quaternion, 4, "quaternion"))  # type: ignore[arg-type]

    @classmethod
    def from_pq(cls, pq: npt.ArrayLike) -> Pose:
        """From pytransform3d's position-quaternion ``(x, y, z, qw, qx, qy, qz)``."""
        pq = pt.check_pq(pq)
        return cls(tuple(pq[:3]), tuple(pr.quaternion_xyzw_from_wxyz(pq[3:])))

    @classmethod
    def from_matrix(cls, matrix: npt.ArrayLike) -> Pose:
        """From a 4x4 homogeneous transform (checked by pytransform3d)."""
        return cls.from_pq(pt.pq_from_transform(pt.check_transform(matrix)))

    @classmethod
    def _from_valid_matrix(cls, matrix: npt.NDArray[np.float64]) -> Pose:
        """From a product of valid transforms (skips pytransform3d's costly full check)."""
        # ``pr.quaternion_xyzw_from_wxyz`` normalises once more: the same operation here
        w, x, y, z = _unit(_quaternion_from_valid_rotation(matrix[:3, :3])).tolist()
        return cls(tuple(matrix[:3, 3].tolist()), (x, y, z, w))

    # -- conversions -------------------------------------------------------------------------
    def to_pq(self) -> npt.NDArray[np.float64]:
        """pytransform3d position-quaternion ``(x, y, z, qw, qx, qy, qz)``."""
        return np.concatenate([self.translation, pr.quaternion_wxyz_from_xyzw(self.quaternion)])

    def matrix(self) -> npt.NDArray[np.float64]:
        """The 4x4 homogeneous transform (a fresh array)."""
        return self._matrix.copy()

    @property
    def translation_string(self) -> str:
        """KnowRob ``kr:translation`` text ``"x y z"``."""
        return " ".join(repr(v) for v in self.translation)

    @property
    def quaternion_string(self) -> str:
        """KnowRob ``kr:quaternion`` text ``"x y z w"``."""
        return " ".join(repr(v) for v in self.quaternion)

    def to_strings(self) -> tuple[str, str]:
        return self.translation_string, self.quaternion_string

    # -- algebra -----------------------------------------------------------------------------
    def __matmul__(self, other: Pose) -> Pose:
        """``T_a_b @ T_b_c == T_a_c``."""
        if not isinstance(other, Pose):
            return NotImplemented
        # pytransform3d: concat(A2B, B2C) == B2C · A2B; here A = c, B = b, C = a.
        return Pose._from_valid_matrix(pt.concat(other._matrix, self._matrix, check=False))

    def compose(self, other: Pose) -> Pose:
        """Same as ``self @ other``."""
        return self @ other

    def inverse(self) -> Pose:
        """``T_b_a`` for ``self == T_a_b`` (computed once: a Pose is immutable)."""
        inv = self._inverse
        if inv is None:
            inv = Pose._from_valid_matrix(pt.invert_transform(self._matrix, check=False))
            object.__setattr__(self, "_inverse", inv)
        return inv

    def apply(self, point: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Map a point from the child frame into the parent frame."""
        return pt.transform(self._matrix, pt.vector_to_point(point), strict_check=False)[:3]

    def isclose(self, other: Pose, *, atol: float = 1e-9) -> bool:
        """Same rigid transform within ``atol`` (q and -q are the same rotation)."""
        return bool(np.allclose(self._matrix, other._matrix, rtol=0.0, atol=atol))


#: the identity transform, shared (:meth:`Pose.identity`)
_IDENTITY = Pose()
