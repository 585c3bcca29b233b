"""The command line: text and JSON output, exit codes, one-line errors."""

from __future__ import annotations

import json
from importlib import metadata

import pytest
from conftest import EXAMPLES, run_program
from dgpsolver.cli import main

TABLE_5_2 = str(EXAMPLES / "table_5_2.json")


def test_console_script_declared():
    eps = metadata.distribution("dgpsolver").entry_points
    scripts = {ep.name: ep.value for ep in eps if ep.group == "console_scripts"}
    assert scripts == {"dgpsolver": "dgpsolver.cli:main"}


def test_taut_json_output():
    proc = run_program("taut", "examples/table_5_2.json", "--json")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    (group,) = doc["groups"]
    assert group["group"] == [1, 2]
    assert len(group["solutions"]) == 24 and group["found"] == group["expected"] == 24
    assert len(group["zero_tension"]) == 16
    real = [s for s in group["solutions"] if s["is_real"]]
    assert real and all(max(abs(v) for v in s["position"]["im"]) < 1e-10 for s in real)
    assert all(s["zero_tension_cable"] in (1, 2) for s in group["zero_tension"])
    assert all(len(s["tensions"]["re"]) == 2 for s in group["solutions"])


def test_taut_text_output(capsys, thesis):
    assert main(["taut", TABLE_5_2]) == 0
    out = capsys.readouterr().out
    assert "24 found, 24 expected" in out
    for conf in thesis["table_5_2"]["solutions"]:
        assert f"{conf['G'][0]:.4f}" in out  # every thesis configuration is in the table


def test_taut_group_option(capsys):
    assert main(["taut", str(EXAMPLES / "table_5_3.json"), "--group", "1,3", "--threads", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["groups"][0]["group"] == [1, 3]
    assert doc["groups"][0]["found"] == 24


def test_incomplete_result_exits_3(monkeypatch, capsys, solved):
    import dgpsolver.taut.cli as taut_cli

    r = solved("table_4_4")
    short = type(r)(**{**r.__dict__, "found": 150, "complete": False})
    monkeypatch.setattr(taut_cli, "solve_taut", lambda *a, **k: short)
    assert main(["taut", str(EXAMPLES / "table_4_4.json")]) == 3
    assert "INCOMPLETE: found 150 of 156 solutions" in capsys.readouterr().out


def write(tmp_path, text: str) -> str:
    path = tmp_path / "robot.json"
    path.write_text(text)
    return str(path)


def robot_doc(**changes) -> dict:
    doc = json.loads((EXAMPLES / "table_5_2.json").read_text())
    doc.update(changes)
    return {k: v for k, v in doc.items() if v is not None}


@pytest.mark.parametrize(
    "doc,expected",
    [
        (robot_doc(lengths=None), "missing key 'lengths'"),
        (robot_doc(a=None), "missing key 'a'"),
        (robot_doc(load=[0, "ten", 10]), "load[1] is 'ten', not a number"),
        (robot_doc(lengths=[10.29326, None]), "lengths[1] is None, not a number"),
        (robot_doc(lengths=[10.29326]), "lengths must have shape (2,)"),
        (
            robot_doc(a=[[0, 0, 0], [0, 0, 0]], b=[[1, 0, 0], [1, 0, 0]]),
            "invalid robot: cables 1 and 2 are one cable (A1 = A2 and B1 = B2): give it once",
        ),
        ([1, 2, 3], "expected an object"),
    ],
)
def test_malformed_file_exits_2(tmp_path, capsys, doc, expected):
    path = write(tmp_path, json.dumps(doc))
    assert main(["taut", path]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1
    assert err.startswith(f"dgpsolver: error: {path}: ")
    assert expected in err


def test_malformed_file_subprocess(tmp_path):
    path = write(tmp_path, json.dumps(robot_doc(b=None)))
    proc = run_program("taut", path)
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr == f"dgpsolver: error: {path}: missing key 'b'\n"


@pytest.mark.parametrize(
    "args,expected",
    [
        (["taut", "{tmp}/nothing.json"], "{tmp}/nothing.json: cannot read"),
        (["taut", "{tmp}/bad.json"], "{tmp}/bad.json:1: not valid JSON"),
        (["taut", TABLE_5_2, "--group", "1,x"], "--group: 'x' is not a cable number"),
        (["taut", TABLE_5_2, "--group", "1,3"], "--group: cable 3 does not exist, the robot has cables 1 to 2"),
        (["taut", TABLE_5_2, "--group", "2,2"], "--group: cable 2 is listed twice"),
        (["taut", TABLE_5_2, "--group", "1"], "invalid cable group: 1 taut cable:"),
        (["taut", TABLE_5_2, "--method", "newton"], "unknown method 'newton'"),
        (["taut", TABLE_5_2, "--threads", "0"], "threads is 0"),
        (["taut", TABLE_5_2, "--threads", "two"], "--threads"),
        (["taut"], "required"),
        (["frobnicate"], "invalid choice"),
        ([], "required"),
    ],
)
def test_bad_arguments_exit_2(tmp_path, capsys, args, expected):
    (tmp_path / "bad.json").write_text('{"a": [1, 2,}')
    args = [a.format(tmp=tmp_path) for a in args]
    assert main(args) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("dgpsolver: error: ")
    assert expected.format(tmp=tmp_path) in err
