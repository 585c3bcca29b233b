"""`dgpsolver map`: every cell against an independent solve at its lengths, the same rows
with one and two threads, bad --vary specs, incomplete groups, the output folder."""

from __future__ import annotations

import json

import dgpsolver
import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import EXAMPLES
from dgpsolver.cli import main
from dgpsolver.map import grid, map_robot, parse_vary, robot_at

CONFIG = EXAMPLES / "table_5_3.txt"
# cable 4 from 12 to 14.2: the all-taut equilibrium is the only feasible one at the short
# end, and is gone at the long end, where two with three taut cables are left
VARY = ["rho4=12:14.2:4", "rho1=14.5:15.3:3"]
SMALL = ["rho4=12:14.2:2", "rho1=14.5:15.3:2"]  # the corners, for the command's tests


@pytest.fixture(scope="module")
def robot():
    return dgpsolver.read_config(CONFIG).robot


@pytest.fixture(scope="module")
def two_threads(robot):
    return map_robot(robot, [parse_vary(v) for v in VARY], workers=2)


def test_every_cell_is_an_independent_solve(robot, two_threads):
    axes = two_threads.axes
    assert [r["stable"] for r in two_threads.rows[:3]] == [1, 1, 1]  # the short end
    assert {r["lowest_group"] for r in two_threads.rows} == {"4-1234", "3-234"}  # the map shows something
    assert len(two_threads.rows) == 12
    for row in two_threads.rows:
        lengths = (axes[0].values[row["i"]], axes[1].values[row["j"]])
        assert (row["rho4"], row["rho1"]) == lengths
        # from the stored generic start, every group solved at these lengths
        result = dgpsolver.solve(robot_at(robot, axes, lengths), threads=2, starts=None)
        feasible = result.configurations(min_flag=1)
        assert row["stable"] == len(feasible), row
        assert row["nonnegative"] == len(result.configurations(min_flag=0))
        lowest = max(feasible, key=lambda c: float(np.dot(robot.load, c.position)))
        assert row["lowest_group"] == lowest.name
        assert row["lowest_potential"] == pytest.approx(-float(np.dot(robot.load, lowest.position)), rel=1e-9)
        taut = lowest.tensions[list(lowest.group)]
        assert row["tension_margin"] == pytest.approx(taut.min() / np.linalg.norm(robot.load), rel=1e-7, abs=1e-9)
        assert row["incomplete"] == 0 and row["proven"] == result.proven_complete


def test_one_thread_gives_the_same_rows(robot, two_threads):
    one = map_robot(robot, [parse_vary(v) for v in VARY], workers=1)
    assert one.rows == two_threads.rows


def test_reclassification_is_the_engines(robot):
    # every group of two or more cables solved at one robot, classified by the map at
    # another with other lengths outside the group, against the engine's flags there
    axes = [parse_vary(v) for v in VARY]
    here = robot_at(robot, axes, (14.2, 15.3))
    there = dgpsolver.solve(here, threads=2)
    for g in there.groups:
        if len(g.group) < 2:
            continue
        assert grid.flags_at(here, g) == [c.flag for c in g.configurations]
    elsewhere = robot_at(robot, axes, (12.0, 14.5))
    moved = dgpsolver.solve(elsewhere, threads=2)
    for g_here, g_there in zip(there.groups, moved.groups):
        if len(g_here.group) < 2 or axes[0].cable in g_here.group or axes[1].cable in g_here.group:
            continue
        # same solutions (their equations do not hold the varied lengths): same flags at `here`
        assert sorted(grid.flags_at(here, g_there)) == sorted(c.flag for c in g_here.configurations)


def test_the_command_writes_the_folder(tmp_path, capsys):
    out = tmp_path / "map"
    assert main(["map", str(CONFIG), "--vary", SMALL[0], "--vary", SMALL[1], "-o", str(out), "--quiet"]) == 0
    printed = capsys.readouterr().out.splitlines()
    assert printed[0].startswith("2 x 2 map of rho4 12..14.2 by rho1 14.5..15.3: 1 to 2 stable feasible equilibria;")
    assert "every group complete" in printed[0]
    table = pq.read_table(out / "map.parquet")
    assert table.num_rows == 4 and table.column_names[:4] == ["i", "j", "rho4", "rho1"]
    assert table.column("stable").to_pylist() == [1, 1, 2, 2]
    for name in ("stable.png", "lowest.png", "margin.png"):
        from matplotlib.image import imread

        assert imread(out / name).shape[2] in (3, 4)
    definition = json.loads((out / "map.json").read_text())
    assert definition["vary"] == SMALL and definition["points"] == 4
    assert (out / "summary.txt").read_text().splitlines()[0] == printed[0]


def test_a_dask_cluster_gives_the_same_rows(robot, two_threads):
    distributed = pytest.importorskip("distributed")
    axes = [parse_vary(v) for v in SMALL]
    local = map_robot(robot, axes, workers=1)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, host="127.0.0.1", processes=True, dashboard_address=None, silence_logs=50
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = map_robot(robot, axes, scheduler=client)
    assert remote.rows == local.rows
    # the corners of the 4 x 3 map are these points
    corners = [r for r in two_threads.rows if r["i"] in (0, 3) and r["j"] in (0, 2)]
    assert [r["stable"] for r in corners] == [r["stable"] for r in local.rows]


@pytest.mark.parametrize(
    "vary, message",
    [
        (["rho1=9.5:10.5"], "expected NAME=START:STOP:N"),
        (["rho9=1:2:3", "rho1=1:2:3"], "the robot has 4 cables, there is no cable 9"),
        (["w=1:2:3", "rho1=1:2:3"], "w is not a parameter; use rho1, rho2, ... (a cable's length) or x, y, z"),
        (["rho1=a:2:3", "rho2=1:2:3"], "START 'a' is not a number"),
        (["rho1=1:2:1", "rho2=1:2:3"], "N is 1, it must be between 2 and 2000"),
        (["rho1=1:2:2.5", "rho2=1:2:3"], "N '2.5' is not a whole number"),
        (["rho1=1:1:3", "rho2=1:2:3"], "START and STOP are equal"),
        (["rho1=-1:2:3", "rho2=1:2:3"], "START -1 is not a positive cable length"),
        (["rho1=1:2:3"], "a map has two axes, 1 given"),
        (["rho1=1:2:3", "rho1=1:3:3"], "both axes vary rho1"),
        (["rho1=1:2:3", "rho2=1:2:3", "rho3=1:2:3"], "a map has two axes, 3 given"),
        (["rho1=1:2:2000", "rho2=1:2:2000"], "more than 1,000,000"),
    ],
)
def test_bad_vary_is_one_line_exit_2(tmp_path, capsys, vary, message):
    args = ["map", str(CONFIG), "-o", str(tmp_path / "out"), "--quiet"]
    for v in vary:
        args += ["--vary", v]
    assert main(args) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith("dgpsolver: error: "), err
    assert message in err
    assert list(tmp_path.iterdir()) == []


def test_missing_options_exit_2(tmp_path, capsys):
    assert main(["map", str(CONFIG), "--vary", VARY[0], "--vary", VARY[1]]) == 2  # no -o
    assert main(["map", str(CONFIG), "-o", str(tmp_path / "out")]) == 2  # no --vary
    err = capsys.readouterr().err
    assert err.count("\n") == 2 and all(line.startswith("dgpsolver: error: ") for line in err.splitlines())


def test_incomplete_groups_are_reported_and_exit_3(tmp_path, capsys, monkeypatch):
    # the engine falls short for the all-taut group at one grid point (rho4 = 14.2, rho1 = 14.5)
    real = grid.solve_group

    def short(robot, group, method, seed, starts):
        result = real(robot, group, method, seed, starts)
        if len(group) == 4 and robot.lengths[3] == 14.2 and robot.lengths[0] == 14.5:
            from dataclasses import replace

            return replace(result, complete=False, proven_complete=False, found=result.found - 2)
        return result

    monkeypatch.setattr(grid, "solve_group", short)
    out = tmp_path / "map"
    assert (
        main(["map", str(CONFIG), "--vary", SMALL[0], "--vary", SMALL[1], "-o", str(out), "--quiet", "--threads", "1"])
        == 3
    )
    printed, err = capsys.readouterr()
    assert "INCOMPLETE: 1 group(s) at 1 point(s)" in printed
    assert err.strip() == "dgpsolver: INCOMPLETE at 1 point(s) (i,j): 1,0 (4-1234)"
    table = pq.read_table(out / "map.parquet").to_pylist()
    assert [(r["i"], r["j"], r["incomplete_groups"]) for r in table if r["incomplete"]] == [(1, 0, "4-1234")]
    assert sum(not r["proven"] for r in table) == 1


# ---- over the position of G: a 3-cable robot, the inverse problem at each point ----------


def test_position_map_against_the_direct_problem(tmp_path, capsys):
    # Table 4.4's robot, G over a 3 x 3 grid at z = 7: with the load straight down, three
    # taut cables with positive tensions hold G only above the triangle of the anchors
    # (0, 0), (10, 0), (0, 12): x / 10 + y / 12 < 1, which (3.5, 8) and (6, 8) are not
    robot = dgpsolver.Robot.from_json(EXAMPLES / "table_4_4.json")
    out = tmp_path / "map"
    assert (
        main(
            [
                "map",
                str(EXAMPLES / "table_4_4.json"),
                "--vary",
                "x=1:6:3",
                "--vary",
                "y=1:8:3",
                "--at",
                "z=7",
                "-o",
                str(out),
                "--quiet",
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out
    assert printed.startswith("3 x 3 map of x 1..6 by y 1..8 at z = 7: G held stably at 7 of 9 points;")
    rows = pq.read_table(out / "map.parquet").to_pylist()
    assert [r["candidates"] > 0 for r in rows] == [r["x"] / 10 + r["y"] / 12 < 1 for r in rows]
    assert sum(r["candidates"] > 0 for r in rows) == 7
    assert (out / "candidates.png").exists()
    for row in rows:
        if not row["candidates"]:
            assert row["stable"] is None and row["rho1"] is None
            continue
        lengths = [row["rho1"], row["rho2"], row["rho3"]]
        at = dgpsolver.Robot(a=robot.a, b=robot.b, g=robot.g, load=robot.load, lengths=lengths)
        result = dgpsolver.solve(at, threads=2)
        feasible = result.configurations(min_flag=1)
        assert row["stable"] == len(feasible)
        # the direct problem at the candidate's lengths finds G where it was assigned,
        # stable with every cable taut, its smallest tension the candidate's margin
        wanted = np.array([row["x"], row["y"], 7.0])
        here = [c for c in feasible if c.group == (0, 1, 2) and np.linalg.norm(c.position - wanted) < 1e-7]
        assert len(here) == 1
        assert row["candidate_margin"] == pytest.approx(here[0].tensions.min() / 10, rel=1e-7)
        lowest = max(feasible, key=lambda c: float(np.dot(robot.load, c.position)))
        assert row["lowest_group"] == lowest.name
        assert row["assigned_lowest"] == (lowest is here[0])


@pytest.mark.parametrize(
    "args, message",
    [
        (["--vary", "x=1:6:3", "--vary", "y=1:8:3"], "needs the third coordinate: --at z=VALUE"),
        (["--vary", "x=1:6:3", "--vary", "y=1:8:3", "--at", "x=7"], "give z=VALUE"),
        (["--vary", "x=1:6:3", "--vary", "y=1:8:3", "--at", "z=seven"], "'seven' is not a number"),
        (["--vary", "x=1:6:3", "--vary", "rho1=1:8:3"], "vary two cable lengths or two coordinates of G"),
        (["--vary", "rho2=1:6:3", "--vary", "rho1=1:8:3", "--at", "z=7"], "--at: only a map over the position of G"),
    ],
)
def test_bad_position_maps_exit_2(tmp_path, capsys, args, message):
    assert main(["map", str(EXAMPLES / "table_4_4.json"), "-o", str(tmp_path / "out"), "--quiet", *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert list(tmp_path.iterdir()) == []


def test_position_map_needs_three_cables(tmp_path, capsys):
    assert (
        main(["map", str(CONFIG), "--vary", "x=1:6:3", "--vary", "y=1:8:3", "--at", "z=7", "-o", str(tmp_path / "out")])
        == 2
    )
    assert "needs a 3-cable robot, this one has 4" in capsys.readouterr().err


def test_a_failed_write_leaves_nothing(robot, tmp_path, monkeypatch):
    from dgpsolver.map import report

    result = map_robot(robot, [parse_vary(v) for v in SMALL], workers=2)

    def full(result, folder):
        open(f"{folder}/stable.png", "w").close()
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(report, "write_heat_maps", full)
    with pytest.raises(ValueError, match="No space left on device"):
        result.write(str(tmp_path / "map"))
    assert list(tmp_path.iterdir()) == []
