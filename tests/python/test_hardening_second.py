"""Hardening, second round (issue 32): output names and folders, closed and full standard
streams, messages that name the file and the field, trajectory files. Each case once ended
in a traceback, an internal error, a hang, a wrong name or a silent surprise; the signals
at start-up are in test_signals.py."""

from __future__ import annotations

import os
import stat
import subprocess
import sys

import pytest
from conftest import EXAMPLES, ROOT, solve_once
from dgpsolver.cli import main

TABLE_5_2 = str(EXAMPLES / "table_5_2.txt")


def one_line_error(capsys, *fragments: str) -> str:
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith("dgpsolver: error: "), err
    for fragment in fragments:
        assert fragment in err, err
    return err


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
