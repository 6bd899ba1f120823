"""Seeded random poses for the belief-state tests (paper §3)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
import pytransform3d.rotations as pr

from owlassembly.belief import Pose

SEED = 20180710
N_CASES = 50
#: the first FAST_CASES cases run in `make test`, the others in `make test-slow` (CI runs all)
FAST_CASES = 10


def make_random_pose(rng: np.random.Generator, scale: float = 2.0) -> Pose:
    q_wxyz = pr.random_quaternion(rng)
    return Pose(tuple(rng.uniform(-scale, scale, 3)), tuple(pr.quaternion_xyzw_from_wxyz(q_wxyz)))


def pose_close(a: Pose, b: Pose, atol: float = 1e-9) -> bool:
    return bool(np.allclose(a.matrix(), b.matrix(), rtol=0.0, atol=atol))


@pytest.fixture(params=[pytest.param(i, id=f"case{i}", marks=() if i < FAST_CASES else pytest.mark.slow)
                        for i in range(N_CASES)])
def rng(request: pytest.FixtureRequest) -> np.random.Generator:
    """One of N_CASES generators with fixed seeds (SEED, case)."""
    return np.random.default_rng([SEED, request.param])


@pytest.fixture
def random_pose() -> Callable[..., Pose]:
    return make_random_pose


@pytest.fixture
def close() -> Callable[..., bool]:
    return pose_close
