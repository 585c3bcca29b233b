"""Start systems adapted to a family of robots: same equilibria as the generic start,
picklable, and used by the studies."""

from __future__ import annotations

import pickle

import dgpsolver
import numpy as np
import pytest
from dgpsolver.study.sampling import HexagonSampler


@pytest.fixture(scope="module")
def starts():
    return dgpsolver.family_starts(HexagonSampler().centre(), sizes=[3, 4])


def _poses(result: dgpsolver.DgpResult) -> dict[tuple[int, ...], np.ndarray]:
    out = {}
    for g in result.groups:
        poses = [np.concatenate([e.position, np.ravel(e.rotation)]) for e in g.configurations]
        out[tuple(g.group)] = np.array(sorted(poses, key=lambda p: tuple(np.round(p, 6))))
    return out


def test_family_starts_cover_the_groups_asked_for(starts):
    groups = sorted(tuple(g) for g in starts.groups)
    assert groups == sorted(tuple(g) for g in dgpsolver.cable_groups(6, [3, 4]))


def test_same_equilibria_as_the_generic_start(starts):
    robot = HexagonSampler().sample(np.random.default_rng(7))
    generic = dgpsolver.solve(robot, sizes=[3, 4])
    family = dgpsolver.solve(robot, sizes=[3, 4], starts=starts)
    assert all(g.complete for g in generic.groups) and all(g.complete for g in family.groups)
    assert [g.complex for g in generic.groups] == [g.complex for g in family.groups]
    a, b = _poses(generic), _poses(family)
    assert a.keys() == b.keys()
    for group in a:
        assert a[group].shape == b[group].shape, group
        np.testing.assert_allclose(a[group], b[group], rtol=1e-7, atol=1e-7 * 13)


def test_family_starts_pickle(starts):
    again = pickle.loads(pickle.dumps(starts))
    assert again.groups == starts.groups
    assert again.to_json() == starts.to_json()


def test_bad_family_centre():
    with pytest.raises(TypeError):
        dgpsolver.family_starts("robot")
    with pytest.raises(ValueError, match="coincide"):
        dgpsolver.family_starts(
            dgpsolver.Robot(
                a=[[0, 0, 0], [0, 0, 0]], b=[[0, 0, 0], [1, 0, 0]], g=[0, 0, 0], load=[0, 0, 1], lengths=[1, 1]
            )
        )
