"""`dgpsolver solve`: the output folder (solution files, Summary, result.json), the tables,
exit codes, progress, plots and the all-or-nothing folder."""

from __future__ import annotations

import io
import json
import os
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
from conftest import EXAMPLES, run_program, solve_once
from dgpsolver import DgpResult, read_config
from dgpsolver.cli import main
from dgpsolver.dgp.cli import _ProgressBar
from dgpsolver.engine import PathsProgress
from dgpsolver.io.output import SOLUTION_FILES, listed, parse_solution_line

TABLES = ["table_5_2", "table_5_3", "table_5_4"]
PRINTED = 1e-11  # 12 significant digits


@pytest.fixture(scope="session")
def cli_run(tmp_path_factory):
    """cli_run(name) -> (exit code, stdout, output folder) of `dgpsolver solve examples/<name>.txt -o DIR`.

    The solve itself is shared with the other tests (same robot, same options, same result).
    """
    runs: dict[str, tuple[int, str, Path]] = {}

    def run(name: str):
        if name not in runs:
            folder = tmp_path_factory.mktemp(name) / "Results"
            out = io.StringIO()
            with mock.patch("dgpsolver.dgp.cli.solve", solve_once), mock.patch("sys.stdout", out):
                code = main(["solve", str(EXAMPLES / f"{name}.txt"), "-o", str(folder), "--quiet"])
            runs[name] = (code, out.getvalue(), folder)
        return runs[name]

    return run


def close(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= PRINTED * np.maximum(1.0, np.abs(b))))


@pytest.mark.parametrize("name", TABLES)
def test_solution_files_parse_back(cli_run, dgp_solved, name):
    code, _, folder = cli_run(name)
    result = dgp_solved(name)
    assert code == 0
    expected_names = [g.name for g in result.groups] + ["Summary", "result.json"]
    assert sorted(p.name for p in folder.iterdir()) == sorted(expected_names)
    g = result.robot.g
    for group in result.groups:
        sub = folder / group.name
        assert sorted(p.name for p in sub.iterdir()) == sorted(list(SOLUTION_FILES) + ["Summary"])
        confs = listed(group)
        for file_name, min_flag in SOLUTION_FILES.items():
            lines = (sub / file_name).read_text().splitlines()
            expected = [c for c in confs if c.flag >= min_flag]
            assert len(lines) == len(expected), (group.name, file_name)
            for line, conf in zip(lines, expected):
                parsed = parse_solution_line(line, len(group.group))
                assert parsed["flag"] == conf.flag
                if conf.rotation is None:
                    assert close(parsed["position"], conf.position)
                else:
                    assert close(parsed["position"], conf.origin(g))
                    assert close(parsed["rotation"], conf.rotation)
                    assert close(parsed["tensions"], conf.tensions[list(group.group)])


def test_one_cable_files_list_the_hanging_configuration(cli_run, dgp_solved):
    _, _, folder = cli_run("table_5_2")
    for group in dgp_solved("table_5_2").groups[:2]:
        (line,) = (folder / group.name / "RealSols").read_text().splitlines()
        parsed = parse_solution_line(line, 1)
        below = max(group.configurations, key=lambda c: c.position[2])  # z is along the load
        assert below.stable and close(parsed["position"], below.position)


def group_counts(g) -> tuple:
    return (g.name, g.expected, g.found, g.complete, g.complex, g.real, g.admissible, g.nonnegative, g.feasible)


@pytest.mark.parametrize("name", TABLES)
def test_result_json_parses_back(cli_run, dgp_solved, name):
    _, _, folder = cli_run(name)
    result = dgp_solved(name)
    doc = json.loads((folder / "result.json").read_text())
    assert doc["format"] == "dgpsolver-result" and doc["source"].endswith(f"{name}.txt")
    assert doc["complete"] == result.complete
    back = DgpResult.from_json((folder / "result.json").read_text())
    assert back.robot == result.robot and (back.method, back.seed) == (result.method, result.seed)
    for a, b in zip(back.groups, result.groups):
        assert group_counts(a) == group_counts(b)
        assert len(a.configurations) == len(b.configurations)
        for ca, cb in zip(a.configurations, b.configurations):
            assert (ca.flag, ca.stable, ca.group) == (cb.flag, cb.stable, cb.group)
            np.testing.assert_array_equal(ca.position, cb.position)  # JSON keeps every digit
            np.testing.assert_array_equal(ca.tensions, cb.tensions)
            assert (ca.rotation is None) == (cb.rotation is None)
            if ca.rotation is not None:
                np.testing.assert_array_equal(ca.rotation, cb.rotation)
                np.testing.assert_array_equal(ca.quaternion, cb.quaternion)
    grp = doc["groups"][-1]
    assert grp["counts"] == {
        "real": result.groups[-1].real,
        "admissible": result.groups[-1].admissible,
        "nonnegative": result.groups[-1].nonnegative,
        "feasible": result.groups[-1].feasible,
    }


def test_summary_files(cli_run):
    _, _, folder = cli_run("table_5_4")
    summary = (folder / "Summary").read_text()
    line = next(x for x in summary.splitlines() if x.startswith("3-134 "))
    assert line.split()[1:] == ["10", "1", "0", "0", "146", "156/156"]
    assert "INCOMPLETE" not in summary
    five = (folder / "5-12345" / "Summary").read_text()
    assert "admissible solutions with nonnegative tensions: 2\n" in five
    assert "feasible solutions: 2\n" in five
    assert "solutions in the complex field: 140 found, 140 expected\n" in five
    assert "solutions in the complex field: 156 found, 156 expected\n" in (folder / "3-134" / "Summary").read_text()


def test_incomplete_solve_says_so(tmp_path):
    # Three steps per path cannot reach the robot: every file and the exit code must say so.
    text = (EXAMPLES / "table_5_2.txt").read_text().replace("CONFIG\n", "CONFIG\nMaxNumberSteps: 3;\n")
    config = tmp_path / "short.txt"
    config.write_text(text)
    out = io.StringIO()
    with mock.patch("sys.stdout", out):
        code = main(["solve", str(config), "-o", str(tmp_path / "Results"), "--quiet"])
    assert code == 3
    assert "INCOMPLETE: 1 group(s) short of the expected solutions: 2-12 (" in out.getvalue()
    summary = (tmp_path / "Results" / "Summary").read_text()
    assert "INCOMPLETE" in next(x for x in summary.splitlines() if x.startswith("2-12 "))
    assert "INCOMPLETE" in (tmp_path / "Results" / "2-12" / "Summary").read_text()


@pytest.mark.parametrize("name", TABLES)
def test_table_on_stdout(cli_run, thesis, name):
    _, out, _ = cli_run(name)
    confs = thesis[name]["solutions"]
    assert out.startswith(
        f"admissible configurations with nonnegative tensions: {len(confs)}"
        f" ({sum(c['stable'] for c in confs)} stable, Hr >)\n"
    )
    rows = out.split("\n\n")[0].splitlines()[2:]
    assert len(rows) == len(confs)
    for ref in confs:
        # the row with this G, within printed rounding, has the thesis' stability verdict
        row = next(
            r.split()
            for r in rows
            if abs(float(r.split()[2]) - ref["G"][0]) < 6e-4 and abs(float(r.split()[4]) - ref["G"][2]) < 6e-4
        )
        assert row[-1] == (">" if ref["stable"] else "<>")
        assert row[5] == "1"  # e0
    assert "counts per number of taut cables" in out
    assert "INCOMPLETE" not in out


def test_end_to_end_with_plots(tmp_path):
    # A real run in a fresh process, nothing shared: table 5.2, with plots and JSON output.
    folder = tmp_path / "out"
    proc = run_program("solve", "examples/table_5_2.txt", "-o", str(folder), "--plot", "--json", "--threads", "2")
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""  # no tty and a short run: no progress lines
    doc = json.loads(proc.stdout)
    assert doc["complete"] and [g["name"] for g in doc["groups"]] == ["1-1", "1-2", "2-12"]
    assert json.loads((folder / "result.json").read_text()) == doc
    plots = sorted(p.name for p in (folder / "plots").iterdir())
    assert plots == [f"conf{k:02d}_2-12.png" for k in range(1, 7)] + ["overview.png"]
    for p in (folder / "plots").iterdir():
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # no temporary folder left


def test_group_sizes_option(tmp_path, capsys, monkeypatch):
    import dgpsolver.dgp.cli as solve_cli

    monkeypatch.setattr(solve_cli, "solve", solve_once)
    assert main(["solve", str(EXAMPLES / "table_5_3.txt"), "-o", str(tmp_path / "r"), "--groups", "2,4"]) == 0
    names = sorted(p.name for p in (tmp_path / "r").iterdir() if p.is_dir())
    assert names == ["2-12", "2-13", "2-14", "2-23", "2-24", "2-34", "4-1234"]
    assert "admissible configurations with nonnegative tensions: 3 (1 stable, Hr >)" in capsys.readouterr().out


@pytest.mark.parametrize(
    "args,message",
    [
        (["--groups", "2,x"], "--groups: 'x' is not a group size"),
        (["--groups", "5"], "cable group size 5: the robot has 2 cables"),
        (["--method", "newton"], "invalid choice: 'newton'"),
        (["--threads", "0"], "threads is 0"),
        (["--plot"], "--plot needs an output folder"),
        (["-o", "{tmp}/missing/Results"], "the parent folder"),
        (["-o", "{tmp}/exists"], "the output folder exists"),
    ],
)
def test_bad_arguments_exit_2(tmp_path, capsys, args, message):
    (tmp_path / "exists").mkdir()
    (tmp_path / "exists" / "keep").write_text("mine")
    args = [a.format(tmp=tmp_path) for a in args]
    assert main(["solve", str(EXAMPLES / "table_5_2.txt"), "--quiet", *args]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith("dgpsolver: error: ")
    assert message in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["exists"]
    assert (tmp_path / "exists" / "keep").read_text() == "mine"


def test_failed_write_leaves_nothing(tmp_path, monkeypatch, capsys):
    import dgpsolver.dgp.cli as solve_cli
    import dgpsolver.plotting as plot

    def broken(result, folder):
        os.makedirs(folder)
        raise OSError(28, "No space left on device", folder)

    monkeypatch.setattr(solve_cli, "solve", solve_once)
    monkeypatch.setattr(plot, "write_plots", broken)
    assert main(["solve", str(EXAMPLES / "table_5_2.txt"), "-o", str(tmp_path / "Results"), "--plot", "--quiet"]) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_interrupted_write_leaves_nothing(tmp_path, monkeypatch):
    import dgpsolver.io.output as output

    def interrupted(path, text):
        raise KeyboardInterrupt

    monkeypatch.setattr(output, "_write_text", interrupted)
    result = solve_once(read_config(EXAMPLES / "table_5_2.txt").robot)
    with pytest.raises(KeyboardInterrupt):
        result.write(str(tmp_path / "Results"))
    assert list(tmp_path.iterdir()) == []


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_on_a_terminal():
    stream = FakeTerminal()
    bar = _ProgressBar(stream)
    for done, name in enumerate(["1-1", "2-12"]):
        bar(done, 2, name)
    bar(2, 2, None)
    text = stream.getvalue()
    assert text.startswith("\r[" + "." * 30 + "] 0/2 groups 1-1 ")
    assert "\r[" + "#" * 15 + "." * 15 + "] 1/2 groups 2-12 " in text
    assert text.endswith("\r\033[K")  # the bar is cleared at the end


def test_progress_lines_only_for_long_runs(monkeypatch):
    stream = io.StringIO()
    bar = _ProgressBar(stream)
    bar(0, 3, "1-1")
    assert stream.getvalue() == ""
    monkeypatch.setattr(bar, "start", bar.start - 60)  # as if a minute had gone by
    bar(1, 3, "2-12")
    bar(3, 3, None)
    assert stream.getvalue().splitlines() == [
        "dgpsolver: 1/3 groups done, solving 2-12, 60 s",
        "dgpsolver: 3/3 groups done, 60 s",
    ]


def test_paths_progress_of_one_long_call(monkeypatch):
    # taut, igp and study's family start systems: paths done / planned of one engine call
    stream = FakeTerminal()
    line = PathsProgress(stream, "group 1,2")
    line(3, 40)
    line(41, 80)
    line.close()
    assert stream.getvalue().startswith("\rgroup 1,2: 3/40 paths, 0 s\033[K\rgroup 1,2: 41/80 paths, 0 s\033[K")
    assert stream.getvalue().endswith("\r\033[K")
    logs = io.StringIO()
    line = PathsProgress(logs, "inverse problem")
    line(1, 24)
    monkeypatch.setattr(line, "start", line.start - 60)
    line(20, 24)
    line.close()
    assert logs.getvalue() == "dgpsolver: inverse problem: 20/24 paths, 60 s\n"
