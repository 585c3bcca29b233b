"""Shared data: the thesis tables, the example robots and their (cached) solves."""

from __future__ import annotations

import json
from pathlib import Path

import dgpsolver
import numpy as np
import pytest
from dgpsolver import Robot, TautResult, solve_taut

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
DATA = ROOT / "tests" / "data"
THESIS_TABLES = DATA / "thesis-tables.json"


@pytest.fixture(scope="session")
def thesis() -> dict:
    with open(THESIS_TABLES, encoding="utf-8") as f:
        return json.load(f)


def thesis_robot(table: dict) -> Robot:
    """The thesis' robot: b is given relative to G, so G is the platform-frame origin."""
    return Robot(a=table["a"], b=table["b"], g=[0.0, 0.0, 0.0], load=table["load"], lengths=table["rho"])


_solved: dict[str, TautResult] = {}


@pytest.fixture(scope="session")
def solved(thesis):
    """solved(name) -> the all-taut result of thesis table `name`, solved once per session."""

    def get(name: str) -> TautResult:
        if name not in _solved:
            _solved[name] = solve_taut(thesis_robot(thesis[name]))
        return _solved[name]

    return get


def equilibrium_errors(robot: Robot, group, sols) -> np.ndarray:
    """Largest relative error of the geometrico-static equations for each solution.

    Independent of the engine's own residual: cable closure |A_i - G - R b_i| = rho_i,
    force balance sum tau_i u_i + load = 0 and moment balance about G, with u_i = (A_i - B_i) / rho_i.
    The equations are polynomial, so they hold for complex solutions too (no conjugation).
    """
    idx = list(group)
    a, b, rho = robot.a[idx], robot.b[idx] - robot.g, robot.lengths[idx]
    errors = []
    for p, rot, tau in zip(sols.position, sols.rotation, sols.tensions):
        rb = b @ rot.T  # R b_i, rows
        d = a - p - rb  # A_i - B_i
        closure = np.abs(np.sum(d * d, axis=1) - rho**2) / rho**2
        u = d / rho[:, None]
        force = np.sum(tau[:, None] * u, axis=0) + robot.load
        moment = np.sum(np.cross(rb, tau[:, None] * u), axis=0)
        scale = np.linalg.norm(robot.load) + np.sum(np.abs(tau))
        errors.append(
            max(closure.max(), np.abs(force).max() / scale, np.abs(moment).max() / (scale * np.abs(rb).max()))
        )
    return np.array(errors)


_dgp_cache: dict[tuple, dgpsolver.DgpResult] = {}


def solve_once(
    robot: Robot,
    sizes=None,
    method="parameter-then-general",
    threads=None,
    seed=1,
    progress=None,
    nsolmiss=1,
    tracker=None,
    time_limit=None,
):
    """dgpsolver.solve, computed once per session for given robot and options.

    threads is left out of the key: the engine gives the same result for any number of threads.
    """
    key = (
        tuple(getattr(robot, k).tobytes() for k in ("a", "b", "g", "load", "lengths")),
        None if sizes is None else tuple(sizes),
        method,
        seed,
        nsolmiss,
        tuple(sorted((tracker or {}).items())),
    )
    if key not in _dgp_cache:
        _dgp_cache[key] = dgpsolver.solve(
            robot,
            sizes=sizes,
            method=method,
            threads=threads,
            seed=seed,
            progress=progress,
            nsolmiss=nsolmiss,
            tracker=tracker,
        )
    return _dgp_cache[key]


@pytest.fixture(scope="session")
def dgp_solved(thesis):
    """dgp_solved(name) -> the DgpResult of thesis table `name` over every group, solved once."""
    return lambda name: solve_once(thesis_robot(thesis[name]))
