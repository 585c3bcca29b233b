"""Counts and configurations of the thesis' tables, through the Python API."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import equilibrium_errors, thesis_robot

POSE_TOL = 5e-4  # G and Rodrigues printed with 4 decimals
TENSION_TOL = 5e-3  # tensions printed with 2 decimals


def matches(sols, conf: dict) -> list[int]:
    """Indices of the real solutions within printed rounding of a thesis configuration."""
    real = sols.real()
    e_ref = np.array(conf["rodrigues"])
    e_tol = np.maximum(POSE_TOL, POSE_TOL * np.abs(e_ref))  # relative for large values
    found = []
    for k in range(len(real)):
        if (
            np.all(np.abs(real.position[k] - conf["G"]) <= POSE_TOL)
            and np.all(np.abs(real.rodrigues[k] - e_ref) <= e_tol)
            and np.all(np.abs(real.tensions[k] - conf["tension"]) <= TENSION_TOL)
        ):
            found.append(k)
    return found


def assert_confs_found(result, confs: list[dict]) -> None:
    hits = {}
    for conf in confs:
        found = matches(result.solutions, conf)
        assert len(found) == 1, f"conf {conf['conf']}: {len(found)} matching real solutions"
        hits[conf["conf"]] = found[0]
    assert len(set(hits.values())) == len(hits), f"two configurations match one solution: {hits}"


def all_positive(table: dict) -> list[dict]:
    return [c for c in table["solutions"] if all(t > 0 for t in c["tension"])]


def test_table_5_2_counts(solved):
    r = solved("table_5_2")
    assert r.group == (0, 1)
    assert (r.expected, r.found) == (24, 24)
    assert (r.expected_zero_tension, r.found_zero_tension) == (16, 16)
    assert len(r.solutions) == 24 and len(r.zero_tension) == 16
    assert r.complete


def test_table_5_2_configurations(thesis, solved):
    table = thesis["table_5_2"]
    assert [c["conf"] for c in table["solutions"]] == [1, 2, 3, 4, 5, 6]
    assert_confs_found(solved("table_5_2"), table["solutions"])


def test_table_5_2_residuals(solved):
    r = solved("table_5_2")
    assert np.all(r.solutions.residual < 1e-10)
    assert np.all(r.zero_tension.residual < 1e-10)


def test_table_5_2_zero_tension_set(solved):
    zt = solved("table_5_2").zero_tension
    slack = zt.zero_tension_cable
    assert np.all((slack == 0) | (slack == 1))
    t = np.abs(zt.tensions[np.arange(len(zt)), slack])
    assert np.all(t <= 1e-6 * np.abs(zt.tensions).max(axis=1))
    assert np.all(solved("table_5_2").solutions.zero_tension_cable == -1)


def test_table_4_4_156_distinct(thesis, solved):
    r = solved("table_4_4")
    assert thesis["table_4_4"]["complex_solutions"] == 156
    assert (r.expected, r.found) == (156, 156)
    assert r.complete
    # distinct as poses: q and -q are the same orientation
    z = np.hstack([r.solutions.position, r.solutions.quaternion, r.solutions.tensions])
    flipped = z.copy()
    flipped[:, 3:7] *= -1
    size = 1 + np.abs(z).max(axis=1)
    for k in range(len(z)):
        d = np.minimum(np.abs(z - z[k]).max(axis=1), np.abs(flipped - z[k]).max(axis=1)) / size
        d[k] = np.inf
        assert d.min() > 1e-6, f"solution {k} repeats solution {d.argmin()}"


def test_table_5_3_all_taut(thesis, solved):
    r = solved("table_5_3")
    assert (r.expected, r.found) == (216, 216)
    assert r.complete
    confs = all_positive(thesis["table_5_3"])
    assert [c["conf"] for c in confs] == [6]
    assert_confs_found(r, confs)


def test_table_5_4_all_taut(thesis, solved):
    r = solved("table_5_4")
    assert (r.expected, r.found) == (140, 140)
    assert r.complete
    confs = all_positive(thesis["table_5_4"])
    assert [c["conf"] for c in confs] == [12, 13]
    assert_confs_found(r, confs)


TABLES = ["table_5_2", "table_4_4", "table_5_3", "table_5_4"]


@pytest.mark.parametrize("name", TABLES)
def test_equilibrium_equations_hold(thesis, solved, name):
    r = solved(name)
    robot = thesis_robot(thesis[name])
    for sols in (r.solutions, r.zero_tension):
        if len(sols):
            assert equilibrium_errors(robot, r.group, sols).max() < 1e-9


@pytest.mark.parametrize("name", TABLES)
def test_rotation_matches_quaternion(solved, name):
    sols = solved(name).solutions
    q0, q1, q2, q3 = sols.quaternion.T
    # q is of unit norm (as a polynomial identity, so no conjugation)
    assert np.allclose(q0**2 + q1**2 + q2**2 + q3**2, 1, atol=1e-9)
    r00 = q0**2 + q1**2 - q2**2 - q3**2
    r01 = 2 * (q1 * q2 - q0 * q3)
    r20 = 2 * (q1 * q3 - q0 * q2)
    scale = 1 + np.abs(sols.quaternion).max(axis=1) ** 2
    assert np.all(np.abs(sols.rotation[:, 0, 0] - r00) / scale < 1e-9)
    assert np.all(np.abs(sols.rotation[:, 0, 1] - r01) / scale < 1e-9)
    assert np.all(np.abs(sols.rotation[:, 2, 0] - r20) / scale < 1e-9)


@pytest.mark.parametrize("name", TABLES)
def test_complex_solutions_in_conjugate_pairs(solved, name):
    r = solved(name)
    for sols in (r.solutions, r.zero_tension):
        z = np.hstack([sols.position, sols.quaternion, sols.tensions])
        size = 1 + np.abs(z).max(axis=1)
        imag = np.abs(z.imag).max(axis=1) / size
        # is_real agrees with the numbers themselves
        assert np.all(imag[sols.is_real] < 1e-7)
        assert np.all(imag[~sols.is_real] > 1e-7)
        for k in np.flatnonzero(~sols.is_real):
            conj = np.conj(z[k])
            conj_flipped = conj.copy()
            conj_flipped[3:7] *= -1
            d = np.minimum(np.abs(z - conj).max(axis=1), np.abs(z - conj_flipped).max(axis=1)) / size
            assert d.min() < 1e-8, f"{name}: no conjugate of solution {k}"
            assert d.argmin() != k
