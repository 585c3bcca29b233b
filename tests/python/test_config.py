"""Input files: DGP-Solver's RobotConfig.txt, its JSON and TOML forms, and malformed files."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from conftest import EXAMPLES, solve_once, thesis_robot
from dgpsolver import read_config, solve
from dgpsolver.cli import main

GOOD = """\
Coordinates Points A: 3.823126, 8.816128, 1.541947; -6.213115, 7.171288, 0.506044
Coordinates Points B: 1.962229, 3.138447, 1.186822; -2.104132, 2.813451, 1.176657
Coordinates Point G: 0, 0, 0
Load: 0, 0, 10
Cable Lengths: 10.29326, 11.09527
Cable Groups: 2
NCPUs: 2
Method Type: 1
NSolMiss: 1
CONFIG
END
"""


def write(tmp_path, text: str, name: str = "RobotConfig.txt") -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def replace_line(start: str, new: str | None) -> str:
    """GOOD with the line starting with `start` replaced (None: removed)."""
    lines = [(new if line.startswith(start) else line) for line in GOOD.splitlines()]
    return "\n".join(line for line in lines if line is not None) + "\n"


def test_examples_are_the_thesis_robots(thesis):
    for name in ("table_5_2", "table_5_3", "table_5_4"):
        cfg = read_config(EXAMPLES / f"{name}.txt")
        assert cfg.robot == thesis_robot(thesis[name])
        options = (cfg.sizes, cfg.threads, cfg.method, cfg.nsolmiss, cfg.seed)
        assert options == (None, None, "parameter-then-general", 1, None)
        assert cfg.tracker == {} and cfg.warnings == ()


def test_good_file(tmp_path):
    cfg = read_config(write(tmp_path, GOOD))
    assert cfg.robot.cables == 2
    assert (cfg.sizes, cfg.threads, cfg.method, cfg.nsolmiss) == ((2,), 2, "parameter-then-general", 1)


def test_layout_freedom(tmp_path):
    # keys in any case and spacing, "Point"/"Points", values going on over lines, comments
    text = (
        GOOD.replace("Coordinates Points A:", "coordinates   point a :")
        .replace("; -6.213115", ";\n   -6.213115")
        .replace("Load:", "% the load\nLOAD:")
        + "# done\n"
    )
    assert read_config(write(tmp_path, text)).robot == read_config(write(tmp_path, GOOD, "b.txt")).robot


@pytest.mark.parametrize(
    "value,method",
    [
        ("0", "parameter"),
        ("1", "parameter-then-general"),
        ("2", "general"),
        ("parameter", "parameter"),
        ("Parameter-Then-General", "parameter-then-general"),
        ("general", "general"),
    ],
)
def test_method_type(tmp_path, value, method):
    assert read_config(write(tmp_path, replace_line("Method Type:", f"Method Type: {value}"))).method == method


def test_optional_keys(tmp_path):
    text = (
        "\n".join(
            line for line in GOOD.splitlines() if not line.startswith(("Cable Groups", "NCPUs", "Method", "NSolMiss"))
        )
        + "\n"
    )
    cfg = read_config(write(tmp_path, text))
    assert (cfg.sizes, cfg.threads, cfg.method, cfg.nsolmiss) == (None, None, "parameter-then-general", 1)
    empty = read_config(write(tmp_path, replace_line("Cable Groups:", "Cable Groups:"), "e.txt"))
    assert empty.sizes is None


def test_bertini_settings(tmp_path):
    text = GOOD.replace(
        "CONFIG\n",
        "CONFIG\nRandomSeed: 7;\nMaxNumberSteps: 5000;\nTRACKTOLBEFOREEG: 1e-8;\n"
        "MaxStepSize: 0.1;\nMinStepSizeBeforeEG: 1e-12;\nMaxNewtonIts: 4;\n"
        "MPType: 2;\nSharpenDigits: 20;\n",
    )
    path = write(tmp_path, text)
    cfg = read_config(path)
    assert cfg.seed == 7
    assert cfg.tracker == {
        "max_steps": 5000,
        "corrector_tolerance": 1e-8,
        "max_step": 0.1,
        "min_step": 1e-12,
        "max_corrector_iterations": 4,
    }
    assert len(cfg.warnings) == 2
    assert cfg.warnings[0].startswith(f"{path}:17: warning: Bertini setting MPType is ignored")
    assert cfg.warnings[1].startswith(f"{path}:18: warning: Bertini setting SharpenDigits is ignored")


def test_cli_prints_the_warnings(tmp_path, capsys, monkeypatch):
    import dgpsolver.dgp.cli as solve_cli

    monkeypatch.setattr(solve_cli, "solve", solve_once)
    path = write(tmp_path, GOOD.replace("CONFIG\n", "CONFIG\nODEPredictor: 2;\n"))
    assert main(["solve", path, "--quiet"]) == 0
    err = capsys.readouterr().err
    assert (
        err == f"dgpsolver: {path}:11: warning: Bertini setting ODEPredictor is ignored:"
        " it has no counterpart in dgpsolver's engine\n"
    )


# Each kind of malformed RobotConfig: (text, line of the problem, part of the message).
MALFORMED = {
    "missing key": (replace_line("Load:", None), 9, "missing key 'Load:' before CONFIG"),
    "missing G": (replace_line("Coordinates Point G:", None), 9, "missing key 'Coordinates Point G:'"),
    "wrong count of coordinates": (
        GOOD.replace("-2.104132, 2.813451, 1.176657", "-2.104132, 2.813451"),
        2,
        "point 2 of 'Coordinates Points B:' has 2 coordinates, 3 expected",
    ),
    "wrong count of G coordinates": (
        replace_line("Coordinates Point G:", "Coordinates Point G: 0, 0"),
        3,
        "point 1 of 'Coordinates Point G:' has 2 coordinates",
    ),
    "two load vectors": (
        replace_line("Load:", "Load: 0, 0, 10; 0, 0, 5"),
        4,
        "'Load:' needs one point of 3 load components",
    ),
    "unequal numbers of A and B points": (
        GOOD.replace("; -2.104132, 2.813451, 1.176657", ""),
        2,
        "1 points B for 2 points A",
    ),
    "non-numeric value": (replace_line("Load:", "Load: 0, 0, ten"), 4, "'ten' in 'Load:' is not a number"),
    "not finite": (
        replace_line("Cable Lengths:", "Cable Lengths: 10.29326, inf"),
        5,
        "'inf' in 'Cable Lengths:' is not a finite number",
    ),
    "more than 6 cables": (
        replace_line("Coordinates Points A:", "Coordinates Points A: " + "; ".join(f"{k}, 0, 0" for k in range(7))),
        1,
        "7 points A: at most 6 cables are supported",
    ),
    "CONFIG without END": (GOOD.replace("END\n", ""), 10, "CONFIG without END"),
    "no CONFIG": (GOOD.replace("CONFIG\nEND\n", ""), 9, "missing the line CONFIG"),
    "unknown key": (GOOD.replace("NSolMiss: 1", "NSolMis: 1"), 9, "unknown key 'NSolMis:'"),
    "key given twice": (
        GOOD.replace("NSolMiss: 1", "NSolMiss: 1\nLoad: 0, 0, 1"),
        10,
        "'Load:' is given twice (first at line 4)",
    ),
    "line without key": (
        GOOD.replace("Coordinates Points A:", "3, 4\nCoordinates Points A:"),
        1,
        "expected 'Key: value'",
    ),
    "count of lengths": (replace_line("Cable Lengths:", "Cable Lengths: 10.29326"), 5, "1 cable lengths for 2 cables"),
    "invalid robot": (
        replace_line("Cable Lengths:", "Cable Lengths: 10.29326, -1"),
        5,
        "invalid robot: length of cable 2 is -1, it must be positive",
    ),
    "one cable twice": (
        GOOD.replace("-6.213115, 7.171288, 0.506044", "3.823126, 8.816128, 1.541947").replace(
            "-2.104132, 2.813451, 1.176657", "1.962229, 3.138447, 1.186822"
        ),
        1,
        "invalid robot: cables 1 and 2 are one cable (A1 = A2 and B1 = B2): give it once",
    ),
    "zero load": (replace_line("Load:", "Load: 0, 0, 0"), 4, "invalid robot: the load is zero"),
    "group size": (replace_line("Cable Groups:", "Cable Groups: 2, 3"), 6, "no group of 3 cables, the robot has 2"),
    "NCPUs": (replace_line("NCPUs:", "NCPUs: two"), 7, "NCPUs must be an integer, got 'two'"),
    "NCPUs zero": (replace_line("NCPUs:", "NCPUs: 0"), 7, "NCPUs must be at least 1"),
    "Method Type": (replace_line("Method Type:", "Method Type: 3"), 8, "Method Type '3' is not one of 0"),
    "NSolMiss": (replace_line("NSolMiss:", "NSolMiss: 1.5"), 9, "NSolMiss must be an integer"),
    "bad setting line": (
        GOOD.replace("CONFIG\n", "CONFIG\nMaxNumberSteps 100\n"),
        11,
        "expected a Bertini setting 'NAME: value;'",
    ),
    "bad setting value": (
        GOOD.replace("CONFIG\n", "CONFIG\nMaxNumberSteps: lots;\n"),
        11,
        "MaxNumberSteps must be an integer",
    ),
    "text after END": (GOOD + "INPUT\n", 12, "text after END"),
}


@pytest.mark.parametrize("kind", list(MALFORMED))
def test_malformed_robot_config(tmp_path, kind):
    text, line, message = MALFORMED[kind]
    path = write(tmp_path, text)
    with pytest.raises(ValueError) as info:
        read_config(path)
    error = str(info.value)
    assert "\n" not in error
    assert error.startswith(f"{path}:{line}: "), error
    assert message in error


@pytest.mark.parametrize(
    "kind",
    [
        "missing key",
        "wrong count of coordinates",
        "unequal numbers of A and B points",
        "non-numeric value",
        "more than 6 cables",
        "CONFIG without END",
    ],
)
def test_malformed_robot_config_cli(tmp_path, capsys, kind):
    text, line, message = MALFORMED[kind]
    path = write(tmp_path, text)
    out_dir = tmp_path / "Results"
    assert main(["solve", path, "-o", str(out_dir)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert re.fullmatch(rf"dgpsolver: error: {re.escape(path)}:{line}: [^\n]*\n", err)
    assert message in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["RobotConfig.txt"]  # no output folder


def test_unreadable_and_undecodable(tmp_path):
    with pytest.raises(ValueError, match=r"nothing\.txt: cannot read"):
        read_config(tmp_path / "nothing.txt")
    path = tmp_path / "binary.txt"
    path.write_bytes(b"Load: 0, 0, 10\n\xff\xfe")
    with pytest.raises(ValueError, match=r"binary\.txt:2: not a text file"):
        read_config(path)


# ---- JSON and TOML forms --------------------------------------------------------------


def as_dict(table: dict, **options) -> dict:
    return {"a": table["a"], "b": table["b"], "g": [0, 0, 0], "load": table["load"], "lengths": table["rho"], **options}


def toml_text(d: dict) -> str:
    lines = []
    for key, value in d.items():
        if not isinstance(value, dict):
            lines.append(f"{key} = {json.dumps(value)}")
    for key, value in d.items():
        if isinstance(value, dict):
            lines.append(f"[{key}]")
            lines += [f"{k} = {json.dumps(v)}" for k, v in value.items()]
    return "\n".join(lines) + "\n"


OPTIONS = {
    "cable_groups": [2],
    "ncpus": 2,
    "method": "parameter-then-general",
    "nsolmiss": 1,
    "config": {"RandomSeed": 3, "MaxNumberSteps": 30000, "MPType": 2},
}


@pytest.mark.parametrize("name", ["table_5_2", "table_5_3", "table_5_4"])
def test_json_and_toml_forms_read_alike(tmp_path, thesis, name):
    table = thesis[name]
    txt = read_config(EXAMPLES / f"{name}.txt")
    forms = [
        read_config(write(tmp_path, json.dumps(as_dict(table)), "r.json")),
        read_config(write(tmp_path, toml_text(as_dict(table)), "r.toml")),
        read_config(EXAMPLES / f"{name}.json"),
    ]
    for cfg in forms:
        assert cfg.robot == txt.robot
        assert (cfg.sizes, cfg.threads, cfg.method, cfg.nsolmiss, cfg.seed, cfg.tracker) == (
            txt.sizes,
            txt.threads,
            txt.method,
            txt.nsolmiss,
            txt.seed,
            txt.tracker,
        )


def test_options_read_alike(tmp_path, thesis):
    table = thesis["table_5_2"]
    settings = "\n".join(f"{k}: {v};" for k, v in OPTIONS["config"].items())
    txt = read_config(write(tmp_path, GOOD.replace("CONFIG\n", f"CONFIG\n{settings}\n")))
    for cfg in (
        read_config(write(tmp_path, json.dumps(as_dict(table, **OPTIONS)), "r.json")),
        read_config(write(tmp_path, toml_text(as_dict(table, **OPTIONS)), "r.toml")),
    ):
        assert cfg.robot == txt.robot
        assert (
            (cfg.sizes, cfg.threads, cfg.method, cfg.nsolmiss, cfg.seed, cfg.tracker)
            == (txt.sizes, txt.threads, txt.method, txt.nsolmiss, txt.seed, txt.tracker)
            == ((2,), 2, "parameter-then-general", 1, 3, {"max_steps": 30000})
        )
        assert len(cfg.warnings) == 1 and "Bertini setting MPType is ignored" in cfg.warnings[0]


@pytest.mark.parametrize("name", ["table_5_2", "table_5_3"])
def test_json_and_toml_forms_solve_alike(tmp_path, thesis, name):
    reference = solve_once(read_config(EXAMPLES / f"{name}.txt").robot)
    for path in (
        write(tmp_path, json.dumps(as_dict(thesis[name])), "r.json"),
        write(tmp_path, toml_text(as_dict(thesis[name])), "r.toml"),
    ):
        result = solve(read_config(path).robot, threads=2)  # a solve of its own, not the cached one
        assert [g.name for g in result.groups] == [g.name for g in reference.groups]
        for a, b in zip(result.groups, reference.groups):
            assert (a.found, a.complete, a.complex) == (b.found, b.complete, b.complex)
            assert [c.flag for c in a.configurations] == [c.flag for c in b.configurations]
            for ca, cb in zip(a.configurations, b.configurations):
                np.testing.assert_array_equal(ca.position, cb.position)
                np.testing.assert_array_equal(ca.tensions, cb.tensions)


@pytest.mark.parametrize(
    "text,suffix,message",
    [
        ('{"a": [1, 2,}', ".json", r"r\.json:1: not valid JSON"),
        ("a = [1, 2\n", ".toml", r"r\.toml:\d+: not valid TOML"),
        ("[1, 2]", ".json", r"r\.json: expected an object"),
        ('{"a": [[0, 0, 0]], "b": [[0, 0, 0]], "load": [0, 0, 1]}', ".json", r"r\.json: missing key 'lengths'"),
        (
            '{"a": [[0, 0, 0]], "b": [[0, 0, 0]], "load": [0, 0, 1], "lengths": [1], "colour": 1}',
            ".json",
            r"r\.json: unknown key 'colour'",
        ),
        ('{"a": [[0, 0, 0]], "b": [], "load": [0, 0, 1], "lengths": [1]}', ".json", r"0 points b for 1 points a"),
        (
            '{"a": [[0, 0, 0]], "b": [[0, 0, 0]], "load": [0, 0, "x"], "lengths": [1]}',
            ".json",
            r"load\[2\] is 'x', not a number",
        ),
        (
            '{"a": [[0, 0, 0]], "b": [[0, 0, 0]], "load": [0, 0, 1], "lengths": [1], "method": 5}',
            ".json",
            r"Method Type 5 is not one of",
        ),
        (
            '{"a": [[0, 0, 0]], "b": [[0, 0, 0]], "load": [0, 0, 1], "lengths": [1], "config": 3}',
            ".json",
            r"config must be a table",
        ),
    ],
)
def test_malformed_json_and_toml(tmp_path, text, suffix, message):
    with pytest.raises(ValueError, match=message) as info:
        read_config(write(tmp_path, text, "r" + suffix))
    assert "\n" not in str(info.value)
