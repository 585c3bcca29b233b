"""Design studies (thesis section 5.2): the sampler, the derived robots' equilibria against
direct solves, resuming and dask runs against uninterrupted local runs, the tables and CLI.

Studies here are tiny (a few samples, small derived robots) to keep the suite fast."""

from __future__ import annotations

import io
import itertools
import json
import os
import signal
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from conftest import run_cli, solve_once, thesis_robot
from dgpsolver import Robot
from dgpsolver.study import (
    HexagonSampler,
    StudyFolder,
    in_hexagon_support,
    load_study,
    run_study,
    sample_rng,
    share_interval,
    solve_sample,
    sub_robot,
)
from dgpsolver.study.derived import derived_robots


class Stop(Exception):
    """Stands for an interruption (Ctrl-C, a killed client)."""


def stop_after(count: int):
    def progress(done, total, rate, left):
        if done >= count:
            raise Stop()

    return progress


# ---- sampler ----------------------------------------------------------------------------


def test_sampler_draws_inside_the_cubes_of_section_5_2():
    sampler = HexagonSampler()
    robots = [sampler.sample(sample_rng(7, i)) for i in range(400)]
    angles = np.arange(6) * np.pi / 3
    base = np.stack([10 * np.cos(angles), 10 * np.sin(angles), np.zeros(6)], axis=1)
    platform = np.stack([3.5 * np.cos(angles), 3.5 * np.sin(angles), np.full(6, 1.5)], axis=1)
    da = np.array([r.a - base for r in robots])
    db = np.array([r.b - platform for r in robots])
    lengths = np.array([r.lengths for r in robots])
    assert np.all(np.abs(da) <= 2.0) and np.all(np.abs(db) <= 0.5)
    # uniform: the draws fill their ranges
    assert da.min() < -1.95 and da.max() > 1.95 and db.min() < -0.49 and db.max() > 0.49
    assert 10 <= lengths.min() < 10.1 and 15.9 < lengths.max() <= 16
    assert abs(lengths.mean() - 13) < 0.15 and abs(np.mean(da)) < 0.05
    for r in robots[:5]:
        assert np.array_equal(r.g, [0, 0, 0]) and np.array_equal(r.load, [0, 0, 10])


def test_sample_i_depends_on_the_seed_and_i_only():
    sampler = HexagonSampler()
    assert sampler.sample(sample_rng(3, 5)) == sampler.sample(sample_rng(3, 5))
    assert sampler.sample(sample_rng(3, 5)) != sampler.sample(sample_rng(3, 6))
    assert sampler.sample(sample_rng(3, 5)) != sampler.sample(sample_rng(4, 5))


@pytest.mark.parametrize("name", ["table_5_2", "table_5_3", "table_5_4"])
def test_the_thesis_robots_lie_in_the_sampler_support(thesis, name):
    robot = thesis_robot(thesis[name])
    angles = np.arange(6) * np.pi / 3
    # each cable belongs to the base hexagon vertex nearest its anchor A_i
    vertex = [int(np.argmin(np.hypot(a[0] - 10 * np.cos(angles), a[1] - 10 * np.sin(angles)))) for a in robot.a]
    assert len(set(vertex)) == robot.cables
    assert in_hexagon_support(robot, vertices=vertex)
    # and a robot just outside is not
    moved = Robot(a=robot.a + [0, 0, 2.1], b=robot.b, g=robot.g, load=robot.load, lengths=robot.lengths)
    assert not in_hexagon_support(moved, vertices=vertex)


# ---- the derived robots against direct solves --------------------------------------------


def direct_counts(robot: Robot) -> dict:
    """The counts of a derived robot, by solving it as a robot of its own."""
    result = solve_once(robot)
    confs = [c for g in result.groups for c in g.configurations]
    feasible = [c for c in confs if c.flag == 1]
    out = {
        "real": len(confs),
        "admissible": sum(c.flag >= -1 for c in confs),
        "nonnegative": sum(c.flag >= 0 for c in confs),
        "feasible": len(feasible),
        "complete": result.complete,
    }
    for m in range(1, 7):
        out[f"feasible_{m}"] = sum(len(c.group) == m for c in feasible)
    return out


def rows_of(columns: dict) -> list[dict]:
    return [{k: columns[k][i] for k in columns} for i in range(len(columns["sample"]))]


def test_derived_robots_count_as_direct_solves_of_them():
    # A 3-cable sample: its three 2-cable robots re-check one slack cable fewer than the
    # sample does, and the sample itself (all cables kept) must equal the engine's flags.
    robot = HexagonSampler(cables=3).sample(sample_rng(11, 0))
    rows = rows_of(solve_sample(robot, 0, sizes=[2, 3], seed=1))
    assert [r["cables"] for r in rows] == ["2-12", "2-13", "2-23", "3-123"]
    for row, cables in zip(rows, derived_robots(3, [2, 3])):
        derived = sub_robot(robot, cables)
        assert Robot.from_dict(json.loads(row["robot"])) == derived
        expected = direct_counts(derived)
        assert {k: row[k] for k in expected} == expected, row["cables"]
    assert sum(r["feasible"] for r in rows) >= 4  # every robot has a feasible equilibrium


def test_derived_two_cable_robots_of_a_six_cable_sample():
    robot = HexagonSampler().sample(sample_rng(1, 0))
    rows = rows_of(solve_sample(robot, 0, sizes=[2], seed=1))
    assert len(rows) == 15
    for row, cables in zip(rows, itertools.combinations(range(6), 2)):
        expected = direct_counts(sub_robot(robot, cables))
        assert {k: row[k] for k in expected} == expected, row["cables"]


def test_derived_four_cable_robots_of_a_five_cable_sample():
    # The slack cables re-checked are those of the four kept, not the fifth.
    robot = HexagonSampler(cables=5).sample(sample_rng(2, 0))
    rows = {r["cables"]: r for r in rows_of(solve_sample(robot, 0, sizes=[4], seed=1))}
    assert sorted(rows) == ["4-1234", "4-1235", "4-1245", "4-1345", "4-2345"]
    for name in ("4-1234", "4-2345"):
        cables = [int(c) - 1 for c in name[2:]]
        expected = direct_counts(sub_robot(robot, cables))
        assert expected["complete"] and expected["nonnegative"] > expected["feasible"] > 0
        assert {k: rows[name][k] for k in expected} == expected, name


def test_thesis_table_5_3_robot_as_a_study(thesis, tmp_path):
    # Table 5.3: six admissible configurations with nonnegative tensions, confs. 4 (three
    # taut cables) and 6 (four) stable.
    robot = thesis_robot(thesis["table_5_3"])
    result = run_study(tmp_path / "s", samples=1, robots=[robot], sizes=[4], workers=1)
    (row,) = result.table.to_pylist()
    assert row["cables"] == "4-1234"
    assert row["nonnegative"] == 6 and row["feasible"] == 2
    assert (row["feasible_3"], row["feasible_4"]) == (1, 1)
    assert sorted(row["feasible_groups"].split()) == ["3-134", "4-1234"]


# ---- resuming, threads, dask ----------------------------------------------------------

SMALL = dict(samples=6, seed=5, sizes=[2])


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted run on one thread."""
    return run_study(tmp_path_factory.mktemp("ref") / "study", workers=1, **SMALL)


def test_interrupted_run_resumes_without_losing_or_duplicating(tmp_path, reference):
    folder = tmp_path / "study"
    with pytest.raises(Stop):
        run_study(folder, workers=2, flush_samples=2, progress=stop_after(3), **SMALL)
    store = StudyFolder(folder)
    done = store.done_samples()
    assert 3 <= len(done) < 6  # the completed samples were kept
    # a part lost before it was flushed: its samples are solved again
    first = store.part_files()[0]
    lost = set(pq.read_table(first, columns=["sample"]).column("sample").to_pylist())
    os.remove(first)
    result = run_study(folder, workers=2, **SMALL)
    assert result.table.equals(reference.table)
    assert pq.read_table(folder / "results.parquet").equals(reference.table)
    assert sorted(set(result.table.column("sample").to_pylist())) == list(range(6))
    assert result.table.num_rows == 6 * 15 and lost


def test_resolving_incomplete_samples_solves_exactly_them_again(tmp_path, reference):
    folder = tmp_path / "study"
    run_study(folder, workers=1, **SMALL)
    store = StudyFolder(folder)
    # a part as an older engine might have left it: sample 2 with an incomplete group, and
    # its counts off
    from dgpsolver.study.store import SCHEMA

    part = next(f for f in store.part_files() if 2 in pq.read_table(f).column("sample").to_pylist())
    rows = pq.read_table(part).to_pylist()
    for r in rows:
        if r["sample"] == 2 and r["cables"] == "2-13":
            r["complete"], r["feasible"] = False, r["feasible"] + 5
    pq.write_table(pa.Table.from_pylist(rows, schema=SCHEMA), part)
    assert not run_study(folder, workers=1, **SMALL).table.equals(reference.table)  # kept as stored
    solved = []
    result = run_study(
        folder,
        workers=1,
        resolve_incomplete=True,
        progress=lambda done, total, rate, left: solved.append(done),
        **SMALL,
    )
    assert solved == [6]  # one sample solved, and all six done
    assert result.table.equals(reference.table)
    assert store.forget_incomplete() == []


def test_resume_refuses_another_study(tmp_path):
    run_study(tmp_path / "s", samples=1, seed=5, sizes=[2], workers=1)
    with pytest.raises(ValueError, match=r"study.json.*seed = 5, not 6"):
        run_study(tmp_path / "s", samples=1, seed=6, sizes=[2], workers=1)


def test_a_study_extends_and_its_first_samples_stay_the_same(tmp_path, reference):
    run_study(tmp_path / "s", samples=2, workers=1, **{k: v for k, v in SMALL.items() if k != "samples"})
    bigger = run_study(tmp_path / "s", workers=2, **SMALL)
    assert bigger.table.equals(reference.table)
    first_two = load_study(tmp_path / "s", samples=2)
    assert first_two.table.num_rows == 2 * 15
    with pytest.raises(ValueError, match="not solved yet"):
        load_study(tmp_path / "s", samples=8)


def test_dask_cluster_losing_a_worker_gives_the_same_table(tmp_path, reference):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, host="127.0.0.1", processes=True, dashboard_address=None, silence_logs=50
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        pids = client.run(os.getpid)
        killed = []

        def kill_one(done, total, rate, left):
            busy = [address for address, tasks in client.processing().items() if tasks]
            if not killed and busy:  # a worker with samples in hand
                victim = pids[busy[0]]
                os.kill(victim, signal.SIGKILL)
                killed.append(victim)

        result = run_study(tmp_path / "study", scheduler=client, progress=kill_one, flush_samples=1, **SMALL)
        assert killed and killed[0] not in client.run(os.getpid).values()
    assert result.table.equals(reference.table)


# ---- tables -------------------------------------------------------------------------------


def test_share_interval_is_wilsons_for_independent_draws_and_wider_for_clusters():
    # 300 successes in 1000 independent draws: Wilson's interval is [0.2724, 0.3292]
    x = np.r_[np.ones(300), np.zeros(700)]
    p, lo, hi = share_interval(x, np.ones(1000))
    assert p == 0.3 and abs(lo - 0.2724) < 5e-4 and abs(hi - 0.3292) < 5e-4
    # the same share in clusters of 10 that all succeed or all fail: about sqrt(10) wider
    _, clo, chi = share_interval(10 * x[::10], np.full(100, 10.0))
    assert 2.5 < (chi - clo) / (hi - lo) < 3.5
    # none observed: a nonempty interval from 0
    p, lo, hi = share_interval(np.zeros(50), np.ones(50))
    assert p == 0 and lo == 0 and 0.05 < hi < 0.1


def test_thesis_z_score_counts_both_studies_sampling_errors():
    from dgpsolver.study.report import Share

    # the thesis' share at the edge of our 95 % interval, both from 500 samples: the
    # difference is 1.96 of our standard errors and sqrt(2) of ours of the difference
    edge = Share(150, 500, 30.0, 26.0, 34.0, thesis_count=170, thesis_total=500, samples=500)
    assert edge.thesis_in_interval and abs(edge.thesis_z + 1.959964 / 2**0.5) < 1e-6
    # the same share from 20 times more samples: a 4.47 times narrower interval excludes it,
    # but the thesis' own error keeps the z-score within sqrt(21 / 2) of it
    narrow = Share(3000, 10000, 30.0, 29.105, 30.895, thesis_count=170, thesis_total=500, samples=10000)
    assert not narrow.thesis_in_interval
    se = (30.895 - 29.105) / (2 * 1.959964)
    assert abs(narrow.thesis_z - (30.0 - 34.0) / (se * 21**0.5)) < 1e-6
    assert -1.96 < narrow.thesis_z < 0


def test_tables_from_a_study_and_the_thesis_side_by_side(tmp_path, reference):
    result = run_study(tmp_path / "s", workers=1, **SMALL)
    t55 = result.table_5_5()[2]
    rows = result.table.to_pylist()
    assert t55["robots"] == 90 and t55["feasible"] == sum(r["feasible"] for r in rows)
    assert t55["active"][1].count == sum(r["feasible_1"] for r in rows)
    assert t55["active"][2].thesis_count == 6715 and t55["active"][2].thesis_total == 7500
    t56 = result.table_5_6()[2]
    assert t56["cases"]["1"].count == sum(r["feasible"] == 1 for r in rows)
    paths = result.write_report(str(tmp_path / "report"))
    assert [os.path.basename(p) for p in paths] == ["tables.txt", "tables.csv", "table_5_5.png", "table_5_6.png"]
    text = Path(paths[0]).read_text()
    assert "Table 5.5" in text and "Table 5.6" in text and "6715" in text and " z " in text
    with open(paths[1], encoding="utf-8") as f:
        assert "thesis_z" in f.readline()


def test_thesis_table_5_6_five_cable_denominator():
    from dgpsolver.study import THESIS_TABLE_5_6

    five = THESIS_TABLE_5_6[5]
    assert sum(five["cases"].values()) == five["samples"] == 500 * 6
    assert five["printed_samples"] == 4000


# ---- command line -----------------------------------------------------------------------


def test_cli_study_writes_rows_and_tables(tmp_path, reference):
    code, out, err = run_cli(
        "study", str(tmp_path / "s"), "--samples", "2", "--seed", "5", "--sizes", "2", "--quiet", "--no-plots"
    )
    assert code == 0, err
    assert "2-2 CDPRs: 30 robots" in out and err == ""
    assert pq.read_table(tmp_path / "s" / "results.parquet").equals(load_study(reference.folder, 2).table)
    assert (tmp_path / "s" / "tables.csv").exists()
    # same folder, another seed: bad input, one line naming the file
    code, out, err = run_cli("study", str(tmp_path / "s"), "--samples", "6", "--seed", "6", "--sizes", "2")
    assert code == 2 and "study.json" in err and err.count("\n") == 1


@pytest.mark.parametrize(
    "args, message",
    [
        (["--sizes", "2,x"], "--sizes"),
        (["--sizes", "7"], "between 1 and 6"),
        (["--samples", "0"], "samples must be a positive integer"),
    ],
)
def test_cli_study_bad_options(tmp_path, args, message):
    code, _out, err = run_cli("study", str(tmp_path / "s"), "--quiet", *args)
    assert code == 2 and message in err and err.count("\n") == 1


def test_cli_study_robots_file(tmp_path, thesis):
    robots = tmp_path / "robots.json"
    good = thesis_robot(thesis["table_5_2"]).to_dict()
    robots.write_text(json.dumps([good, {**good, "lengths": [1.0]}]))
    code, _out, err = run_cli("study", str(tmp_path / "s"), "--robots", str(robots), "--samples", "1")
    assert code == 2 and "robots.json: robot 1: lengths" in err


def test_progress_bar_shows_the_rate_and_the_time_left():
    from dgpsolver.study import ProgressBar

    stream = io.StringIO()
    bar = ProgressBar(stream, every=0)
    bar(10, 500, 0.25, 1960.0)
    bar(500, 500, 0.25, 0.0)
    lines = stream.getvalue().splitlines()
    assert lines == [
        "dgpsolver study: 10/500 samples, 0.25 samples/s, 32 min 40 s left",
        "dgpsolver study: 500/500 samples, 0.25 samples/s, 0 s left",
    ]


def test_cli_study_ctrl_c_keeps_the_samples_and_says_how_to_resume(tmp_path, monkeypatch):
    import dgpsolver.study.run as run_module

    def interrupted(folder, **options):
        raise KeyboardInterrupt

    monkeypatch.setattr(run_module, "run_study", interrupted)
    code, _out, err = run_cli("study", str(tmp_path / "s"), "--quiet")
    assert code == 130 and "interrupted" in err and "run the same command again to resume" in err
