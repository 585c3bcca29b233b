"""Shared data and helpers: the thesis tables, the example robots and their (cached) solves,
a bar on two cables and its trajectories, the `dgpsolver` program run in this process or in
another one (with a signal, with a standard stream closed)."""

from __future__ import annotations

import io
import json
import shlex
import signal
import subprocess
import sys
import time
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import dgpsolver
import mpmath as mp
import numpy as np
import pytest
from dgpsolver import Robot, TautResult, solve_taut
from dgpsolver.cli import main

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


# ---- a bar on two cables ------------------------------------------------------------------


def bar_robot(b: float = 0.2, c: float = 0.3, rho: float = 1.2) -> Robot:
    """A bar on two cables in the plane y = 0, z along the load, G below the anchors' line."""
    return Robot(
        a=[[-1, 0, 0], [1, 0, 0]], b=[[-b, 0, -c], [b, 0, -c]], g=[0, 0, 0], load=[0, 0, 10], lengths=[rho, rho]
    )


# bar_robot() as a CONFIG file
BAR = """Coordinates Points A: -1, 0, 0; 1, 0, 0
Coordinates Points B: -0.2, 0, -0.3; 0.2, 0, -0.3
Coordinates Point G: 0, 0, 0
Load: 0, 0, 10
Cable Lengths: 1.2, 1.2
CONFIG
END
"""


def write_bar(folder: Path, name: str = "bar.txt") -> Path:
    """BAR written as `folder/name`."""
    path = folder / name
    path.write_text(BAR)
    return path


def bar_samples(times, rate: float = 0.9) -> str:
    """The lines `t,rho_1,rho_2` of a trajectory for the bar: cable 1 lengthened at `rate`
    from 1.2 (at 0.9 it goes slack before t = 2: a slack event, then the bar hangs from
    cable 2), cable 2 kept at 1.2."""
    return "".join(f"{t},{1.2 + rate * t},1.2\n" for t in times)


BAR_HEADER = "t,rho_1,rho_2\n"


# ---- the program in this process ----------------------------------------------------------


def run_cli(*args: str) -> tuple[int, str, str]:
    """`dgpsolver ARGS` through cli.main in this process: (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(list(args))
    return code, out.getvalue(), err.getvalue()


def one_line_error(capsys, *fragments: str) -> str:
    """What the command printed: nothing on stdout, one line `dgpsolver: error: ...` holding
    every fragment on stderr."""
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith("dgpsolver: error: "), err
    for fragment in fragments:
        assert fragment in err, err
    return err


# ---- the program in another process -------------------------------------------------------

# The package from this tree, and nothing of the user's environment.
ENV = {"PYTHONPATH": str(ROOT / "python"), "PATH": "/usr/bin:/bin"}


def program(*args: str) -> list[str]:
    """The command line of `dgpsolver ARGS` with this Python."""
    return [sys.executable, "-m", "dgpsolver", *args]


def run_program(*args: str) -> subprocess.CompletedProcess:
    """`dgpsolver ARGS` in a fresh process, in the repository's folder."""
    return subprocess.run(program(*args), capture_output=True, text=True, cwd=ROOT)


def run_shell(args: list[str], redirect: str, cwd, env: dict | None = None) -> subprocess.CompletedProcess:
    """`dgpsolver ARGS REDIRECT` through sh's exec, so that `>&-` starts the program with the
    stream really closed (not open on /dev/null)."""
    command = " ".join(shlex.quote(a) for a in program(*args))
    return subprocess.run(
        ["sh", "-c", f"exec {command} {redirect}"],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=ENV if env is None else env,
        timeout=300,
    )


def far_g_robot(folder: Path) -> Path:
    """Table 5.2's robot with G 1e13 times the robot's size away, as `folder/far_g.txt`:
    beyond what double precision follows even about a point of the platform, its group of
    two cables takes seconds (13 s on one core) and ends INCOMPLETE."""
    path = folder / "far_g.txt"
    path.write_text(
        (EXAMPLES / "table_5_2.txt")
        .read_text()
        .replace("Coordinates Point G: 0, 0, 0", "Coordinates Point G: 0, 0, 1e13")
    )
    return path


def handles_sigterm(pid: int) -> bool:
    """Whether the process has installed its SIGTERM handler (the program's first step, before
    its imports)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    caught = next((int(line.split()[1], 16) for line in status.splitlines() if line.startswith("SigCgt:")), 0)
    return bool(caught >> (signal.SIGTERM - 1) & 1)


def started(command: list[str], cwd: Path, pause: float = 0.0) -> subprocess.Popen:
    """`command` (a `dgpsolver` command line) started with its output piped, once it handles
    SIGTERM (or has ended, or after 30 s); checked every `pause` seconds, 0 for at once."""
    proc = subprocess.Popen(command, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    begun = time.monotonic()
    while not handles_sigterm(proc.pid) and proc.poll() is None and time.monotonic() - begun < 30:
        if pause:
            time.sleep(pause)
    return proc


def exact_rotation(q):
    """The rotation matrix of the quaternion q (entries of any number type, mpmath's for the
    checks in many digits), without normalising q."""
    q0, q1, q2, q3 = q
    return mp.matrix(
        [
            [q0**2 + q1**2 - q2**2 - q3**2, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
            [2 * (q1 * q2 + q0 * q3), q0**2 - q1**2 + q2**2 - q3**2, 2 * (q2 * q3 - q0 * q1)],
            [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0**2 - q1**2 - q2**2 + q3**2],
        ]
    )
