"""Hardening, second round (issue 32): output names and folders, closed and full standard
streams, messages that name the file and the field, trajectory files. Each case once ended
in a traceback, an internal error, a hang, a wrong name or a silent surprise; the signals
at start-up are in test_signals.py."""

from __future__ import annotations

import os
import shlex
import stat
import subprocess
import sys

import pytest
from conftest import (
    BAR_HEADER,
    ENV,
    EXAMPLES,
    bar_robot,
    bar_samples,
    one_line_error,
    program,
    run_shell,
    solve_once,
    write_bar,
)
from dgpsolver.cli import main

TABLE_5_2 = str(EXAMPLES / "table_5_2.txt")


@pytest.fixture
def no_solve(monkeypatch):
    """`dgpsolver solve` with the solve replaced by a failure: the check must come first."""
    import dgpsolver.dgp.cli as solve_cli

    def must_not_solve(*args, **kwargs):
        raise AssertionError("solved before the output folder was checked")

    monkeypatch.setattr(solve_cli, "solve", must_not_solve)


@pytest.fixture
def quick_solve(monkeypatch):
    import dgpsolver.dgp.cli as solve_cli

    monkeypatch.setattr(solve_cli, "solve", solve_once)


# ---- output names and folders -------------------------------------------------------------


def name_max(folder) -> int:
    return os.pathconf(folder, "PC_NAME_MAX")


def test_a_name_too_long_for_the_staging_folder_is_refused_before_solving(tmp_path, capsys, no_solve):
    # the staging folder `.NAME.xxxxxxxx.partial` is 18 characters longer than NAME
    name = "n" * (name_max(tmp_path) - 17)
    assert main(["solve", TABLE_5_2, "-o", str(tmp_path / name), "--quiet"]) == 2
    err = one_line_error(capsys, "cannot create the output folder there: File name too long")
    assert ".partial" not in err and list(tmp_path.iterdir()) == []


def test_the_longest_name_the_staging_folder_allows_is_written(tmp_path, capsys, quick_solve):
    name = "n" * (name_max(tmp_path) - 18)
    assert main(["solve", TABLE_5_2, "-o", str(tmp_path / name), "--quiet"]) == 0
    assert [p.name for p in tmp_path.iterdir()] == [name] and (tmp_path / name / "result.json").exists()


@pytest.mark.parametrize("umask,mode", [(0o022, 0o755), (0o077, 0o700), (0o002, 0o775)])
def test_output_folders_follow_the_umask(tmp_path, quick_solve, umask, mode):
    previous = os.umask(umask)
    try:
        assert main(["solve", TABLE_5_2, "-o", str(tmp_path / "out"), "--quiet"]) == 0
    finally:
        os.umask(previous)
    folders = [tmp_path / "out", *(p for p in (tmp_path / "out").iterdir() if p.is_dir())]
    assert len(folders) > 1
    assert {stat.S_IMODE(p.stat().st_mode) for p in folders} == {mode}
    assert stat.S_IMODE((tmp_path / "out" / "result.json").stat().st_mode) == mode & 0o666


def test_a_name_that_is_not_utf8_is_refused_before_solving(tmp_path, capsys, no_solve, monkeypatch):
    monkeypatch.chdir(tmp_path)
    name = os.fsdecode(b"\xff")  # `-o $'\xff'`: the byte kept as a surrogate
    assert main(["solve", TABLE_5_2, "-o", name, "--quiet"]) == 2
    one_line_error(capsys, "\\xff: the output folder's name is not UTF-8 text")
    assert list(tmp_path.iterdir()) == []


# ---- closed and full standard streams ---------------------------------------------------

CLOSED_STDOUT = (
    "dgpsolver: error: standard output is closed: the results could not be printed (the files the"
    " command writes are written)\n"
)


def test_closed_standard_output_still_writes_the_folder_and_says_so(tmp_path):
    proc = run_shell(["solve", TABLE_5_2, "-o", "out", "--quiet"], ">&-", tmp_path)
    assert (proc.returncode, proc.stdout, proc.stderr) == (2, "", CLOSED_STDOUT)
    assert (tmp_path / "out" / "result.json").exists() and (tmp_path / "out" / "Summary").exists()


def test_closed_standard_input(tmp_path):
    proc = run_shell(["solve", "-"], "<&-", tmp_path)
    assert (proc.returncode, proc.stdout) == (2, "")
    assert proc.stderr == "dgpsolver: error: <stdin>: cannot read: standard input is closed\n"
    # a named file needs no standard input
    proc = run_shell(["solve", TABLE_5_2, "--quiet"], "<&-", tmp_path)
    assert proc.returncode == 0 and "proven complete" in proc.stdout and proc.stderr == ""


def test_closed_standard_error(tmp_path):
    # the progress bar has nowhere to go, and an error line goes to standard output
    proc = run_shell(["solve", TABLE_5_2, "-o", "out"], "2>&-", tmp_path)
    assert proc.returncode == 0 and "results written to out" in proc.stdout
    proc = run_shell(["solve", str(tmp_path / "missing.txt")], "2>&-", tmp_path)
    assert (proc.returncode, proc.stderr) == (2, "")
    assert proc.stdout == f"dgpsolver: error: {tmp_path / 'missing.txt'}: cannot read: No such file or directory\n"


def test_every_standard_stream_closed(tmp_path):
    proc = run_shell(["solve", TABLE_5_2, "-o", "out"], "<&- >&- 2>&-", tmp_path)
    assert proc.returncode == 2 and (tmp_path / "out" / "result.json").exists()


def test_a_closed_stream_keeps_its_file_descriptor_from_the_files_the_program_opens(tmp_path):
    # the console script's start: fd 1 is /dev/null at once, not the first file opened
    script = tmp_path / "dgpsolver"
    script.write_text("import os, sys\nimport dgpsolver\nsys.stderr.write(os.readlink('/proc/self/fd/1'))\n")
    proc = subprocess.run(
        ["sh", "-c", f"exec {shlex.quote(sys.executable)} {shlex.quote(str(script))} >&-"],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=60,
    )
    assert (proc.returncode, proc.stderr) == (0, os.devnull)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_a_full_standard_output_is_named(tmp_path):
    proc = run_shell(["solve", TABLE_5_2, "-o", "out", "--json"], "> /dev/full", tmp_path)
    assert proc.returncode == 2
    assert proc.stderr == "dgpsolver: error: standard output: cannot write: No space left on device\n"
    assert (tmp_path / "out" / "result.json").exists()
    proc = run_shell(["--version"], ">&-", tmp_path)
    assert (proc.returncode, proc.stderr) == (2, CLOSED_STDOUT)


# ---- messages that name the file ----------------------------------------------------------


def test_a_damaged_study_json_is_named_on_resume(tmp_path, capsys):
    folder = tmp_path / "s"
    folder.mkdir()
    (folder / "study.json").write_text("{\n")
    assert main(["study", str(folder), "--samples", "1", "--sizes", "2", "--quiet", "--no-plots"]) == 2
    one_line_error(capsys, f"{folder / 'study.json'}:2: not valid JSON", "cannot be resumed")
    (folder / "study.json").write_text("[1, 2]\n")
    assert main(["study", str(folder), "--samples", "1", "--sizes", "2", "--quiet", "--no-plots"]) == 2
    one_line_error(capsys, f"{folder / 'study.json'}: not a dgpsolver study")


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_a_full_disk_names_the_file_of_a_study_and_of_a_search_checkpoint(tmp_path, capsys):
    folder = tmp_path / "s"
    args = ["study", str(folder), "--samples", "1", "--sizes", "2", "--quiet", "--no-plots"]
    assert main(args) == 0
    capsys.readouterr()
    for name in ("tables.txt", "results.parquet.tmp"):  # a file written in place, and one renamed into place
        (folder / "tables.txt").unlink(missing_ok=True)
        (folder / name).symlink_to("/dev/full")
        assert main(args) == 2
        written = folder / name.removesuffix(".tmp")
        one_line_error(capsys, f"{written}: ", "No space left on device")
        (folder / name).unlink(missing_ok=True)
    checkpoint = tmp_path / "ck"
    checkpoint.mkdir()
    (checkpoint / "m2_seed1.json.tmp").symlink_to("/dev/full")
    assert main(["search", "--cables", "2", "--budget", "3", "--quiet", "--checkpoint", str(checkpoint)]) == 2
    one_line_error(capsys, f"{checkpoint / 'm2_seed1.json'}: No space left on device")
    assert list(checkpoint.iterdir()) == []


def test_an_input_file_whose_name_is_not_utf8_is_solved_and_named_in_text(tmp_path):
    # with a strict UTF-8 standard output (PYTHONIOENCODING, or a UTF-8 locale), the name's
    # surrogates once failed the Summary and the printout after the whole solve
    name = os.fsdecode(b"robot\xff.txt")
    (tmp_path / name).write_text((EXAMPLES / "table_5_2.txt").read_text())
    proc = subprocess.run(
        program("solve", name, "-o", "out", "--quiet"),
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env={**ENV, "PYTHONIOENCODING": "utf-8"},
        timeout=120,
    )
    assert (proc.returncode, proc.stderr) == (0, "")
    assert "DGP-Solver results for robot\\xff.txt" in (tmp_path / "out" / "Summary").read_text()
    proc = subprocess.run(
        program("solve", os.fsdecode(b"missing\xff.txt")),
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env={**ENV, "PYTHONIOENCODING": "utf-8"},
        timeout=120,
    )
    assert (proc.returncode, proc.stderr) == (
        2,
        "dgpsolver: error: missing\\xff.txt: cannot read: No such file or directory\n",
    )


def test_a_study_folder_whose_name_is_not_utf8_is_refused_before_solving(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["study", os.fsdecode(b"s\xff"), "--samples", "1", "--sizes", "2", "--quiet", "--no-plots"]) == 2
    one_line_error(capsys, "s\\xff: the output folder's name is not UTF-8 text")
    assert list(tmp_path.iterdir()) == []


# ---- trajectory files ---------------------------------------------------------------------

SAMPLES = bar_samples(range(5), rate=0.1)


@pytest.fixture
def bar(tmp_path) -> str:
    return str(write_bar(tmp_path))


def test_a_byte_order_mark_before_the_header_is_read(tmp_path, bar, capsys):
    from dgpsolver.motion import read_trajectory

    plain, marked = tmp_path / "plain.csv", tmp_path / "marked.csv"
    plain.write_text(BAR_HEADER + SAMPLES)
    marked.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())  # what a spreadsheet writes
    a, b = read_trajectory(plain, 2), read_trajectory(marked, 2)
    assert a.t.tolist() == b.t.tolist() and a.lengths.tolist() == b.lengths.tolist()
    assert main(["track", bar, str(marked), "--quiet"]) == 0
    assert "5 samples" in capsys.readouterr().out


def test_a_fifo_trajectory_with_no_writer_does_not_hang(tmp_path, bar, capsys, monkeypatch):
    import threading

    import dgpsolver.io.config as config

    monkeypatch.setattr(config, "FIFO_WAIT", 0.5)
    fifo = tmp_path / "traj.csv"
    os.mkfifo(fifo)
    codes: list[int] = []
    thread = threading.Thread(target=lambda: codes.append(main(["track", bar, str(fifo), "--quiet"])), daemon=True)
    thread.start()
    thread.join(20)
    if thread.is_alive():  # a reader blocked in open(): a writer that closes at once lets it go
        os.close(os.open(fifo, os.O_WRONLY))
        thread.join(20)
        pytest.fail("reading the trajectory from a named pipe with no writer hung")
    assert codes == [2]
    one_line_error(capsys, f"{fifo}: a named pipe with nothing written to it (waited 0.5 s)")


def test_a_fifo_trajectory_with_a_writer_is_read(tmp_path, bar, capsys):
    fifo = tmp_path / "traj.csv"
    os.mkfifo(fifo)
    text = BAR_HEADER + SAMPLES
    writer = subprocess.Popen([sys.executable, "-c", f"open({str(fifo)!r}, 'w').write({text!r})"])
    try:
        assert main(["track", bar, str(fifo), "--quiet"]) == 0
    finally:
        writer.wait(20)
    assert "5 samples" in capsys.readouterr().out


@pytest.mark.parametrize("value", ["1e308", "1.7976931348623157e308", "2e300"])
def test_a_length_beyond_1e300_in_a_trajectory_is_refused(tmp_path, bar, capsys, value):
    traj = tmp_path / "traj.csv"
    traj.write_text(f"t,rho_1,rho_2\n0,1.2,1.2\n1,1.2,1.2\n2,{value},1.2\n")
    assert main(["track", bar, str(traj), "-o", str(tmp_path / "out")]) == 2
    one_line_error(capsys, f"{traj}:4: rho_1 (column 2) is {float(value):g}, larger than 1e+300")
    assert not (tmp_path / "out").exists()


def test_a_length_beyond_1e300_given_as_arrays_is_refused():
    import dgpsolver

    with pytest.raises(ValueError, match=r"^<trajectory>: sample 2: rho_2 \(column 3\) is 1e\+308, larger than"):
        dgpsolver.track(bar_robot(), ([0, 1], [[1.2, 1.2], [1.2, 1e308]]))


def test_a_trajectory_without_line_ends_is_refused_not_read_whole(tmp_path, bar, capsys):
    traj = tmp_path / "traj.csv"
    traj.write_text("t,rho_1,rho_2\n" + "0" * 100_000)
    assert main(["track", bar, str(traj)]) == 2
    one_line_error(capsys, f"{traj}:2: a line longer than 65536 bytes")


# ---- igp: the field the user wrote, with its line -------------------------------------------

IGP_ROBOT = """a = [[0, 0, 0], [10, 0, 0], [0, 12, 0], [5, 5, 5]]
b = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]]
load = [0, 0, 10]
[assign]
"""


@pytest.mark.parametrize(
    "assign,line,message",
    [
        (
            "rodrigues = [1e308, 1e308, 0]\nplanes = [{ normal = [1, 0, 0], offset = 1 }]\n",
            5,
            "[assign] rodrigues [1e+308, 1e+308, 0.0]: too large to give a rotation",
        ),
        (
            "position = [3.0, 4.0, 7.0]\nplanes = [{ normal = [1e-320, 0, 0], offset = 1 }]\n",
            6,
            "[assign] planes[0].normal [1e-320, 0.0, 0.0] is too short",
        ),
        (
            "position = [1e300, 4.0, 7.0]\nplanes = [{ normal = [1, 0, 0], offset = 1 }]\n",
            5,
            "[assign] position: 1e+300 is",
        ),
        (
            "# planes = [{ normal = [1, 1, 1] }]\nplanes = [\n"
            "  { normal = [1, 0, 0], offset = 1 },  # point = [1, 2, 3]\n"
            "  { offset = 1e200, normal = [1e-100, 0, 0] },\n  { normal = [0, 1, 0], offset = 2 },\n"
            "  { normal = [0, 0, 1], offset = 3 },\n]\n",
            8,
            "[assign] planes[1] (offset / largest component of the normal: how far the plane is from the origin): "
            "1e+300 is",
        ),
        (
            "planes = [{ normal = [1, 0, 0], offset = 1 }, { normal = [0, 1, 0], offset = 1 }, { normal = [0, 0, 1],"
            " offset = 1 },\n  { normal = [1, 1, 0], offset = 1, point = [1e300, 0, 0] }]\n",
            6,
            "[assign] planes[3].point: 1e+300 is",
        ),
        (
            'position = [3.0, 4.0, 7.0]\nplanes = [{ normal = [1, 0, 0], offset = 1, point = [0, "x", 0] }]\n',
            6,
            "[assign] planes[0].point[1] is 'x', not a number",
        ),
    ],
)
def test_igp_messages_name_the_field_and_its_line(tmp_path, capsys, assign, line, message):
    path = tmp_path / "p.toml"
    path.write_text(IGP_ROBOT + assign)
    assert main(["igp", str(path)]) == 2
    one_line_error(capsys, f"{path}:{line}: {message}")


def test_igp_json_messages_have_the_line_too(tmp_path, capsys):
    import json

    doc = {
        "a": [[0, 0, 0], [10, 0, 0], [0, 12, 0]],
        "b": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
        "load": [0, 0, 10],
        "assign": {"position": [3, 4, 7], "rodrigues": [1e308, 1e308, 0]},
    }
    path = tmp_path / "p.json"
    path.write_text(json.dumps(doc, indent=1))
    line = next(i for i, text in enumerate(path.read_text().splitlines(), start=1) if '"rodrigues"' in text)
    assert main(["igp", str(path)]) == 2
    one_line_error(capsys, f"{path}:{line}: [assign] rodrigues [1e+308, 1e+308, 0.0]: too large")


def test_a_huge_quaternion_is_the_same_turn():
    from dgpsolver import igp_problem

    a, b, load = [[0, 0, 0], [10, 0, 0], [0, 12, 0]], [[1, 0, 0], [0, 1, 0], [0, 0, 1]], [0, 0, 10]
    huge = igp_problem(a, b, load, {"quaternion": [1e308, 1e308, 0, 0]})
    plain = igp_problem(a, b, load, {"quaternion": [1, 1, 0, 0]})
    assert huge.assignment == plain.assignment
