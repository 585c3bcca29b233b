"""Input that once ended in a traceback, an internal error, a hang or a silent surprise: each
now ends in one line `dgpsolver: error: ...` and exit code 2 (or does what it says)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading

import numpy as np
import pytest
from conftest import EXAMPLES, ROOT, one_line_error, program, solve_once
from dgpsolver import IgpProblem, Robot, read_config, read_igp, solve, solve_igp, solve_taut
from dgpsolver.cli import main
from dgpsolver.engine import available_cores

TABLE_5_2 = (EXAMPLES / "table_5_2.json").read_text()


def write(tmp_path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


# ---- 2. integers beyond any float or C long -----------------------------------------------


@pytest.mark.parametrize(
    "name,text,fragment",
    [
        ("huge.json", TABLE_5_2.replace("10.29326", "1" + "0" * 400), "lengths[0] is an integer too large"),
        (
            "huge.toml",
            "a = [[0, 0, 0], [9, 0, 0]]\nb = [[1, 0, 0], [0, 1, 0]]\nload = [0, 0, %s]\nlengths = [10, 11]\n"
            % ("9" * 500),
            "load[2] is an integer too large",
        ),
        ("digits.json", TABLE_5_2.replace("10.29326", "1" * 5000), "not valid JSON here"),
        ("ncpus.txt", (EXAMPLES / "table_5_2.txt").read_text().replace("NCPUs:", "NCPUs: 99999999999999999999"), None),
    ],
)
def test_huge_integer_literals_are_refused_in_one_line(tmp_path, capsys, name, text, fragment):
    path = write(tmp_path, name, text)
    code = main(["solve", path, "--quiet"])
    if fragment is None:  # NCPUs too large for a thread count: cut to the cores, with a warning
        _out, err = capsys.readouterr()
        assert code == 0 and "warning" in err and "NCPUs" in err and f"using {available_cores()}" in err
        return
    assert code == 2
    one_line_error(capsys, path, fragment)


@pytest.mark.parametrize(
    "args,fragment",
    [
        (["solve", "T52", "--threads", "99999999999999999999"], None),
        (["solve", "T52", "--groups=-1"], "--groups: '-1' is not a group size"),
        (["solve", "T52", "--groups", "99999999999999999999"], "cable group size"),
        (["solve", "T52", "--seed", "-1"], "seed must be an integer between 0 and 2**64 - 1"),
        (["solve", "T52", "--threads", "1_0"], "--threads: invalid integer value: '1_0'"),
        (["solve", "T52", "--threads", "\u0661\u0662"], "--threads: invalid integer value"),
        (["taut", "T52", "--threads", "99999999999999999999"], None),
        (["taut", "T52", "--group", "99999999999999999999"], "does not exist"),
        (["igp", "IGP", "--threads", "99999999999999999999"], None),
        (["igp", "IGP", "--seed", "-1"], "seed must be an integer between 0 and 2**64 - 1"),
        (["igp", "IGP", "--seed", "99999999999999999999999"], "seed must be an integer between 0 and 2**64 - 1"),
        (["search", "--cables", "3", "--seed", "-4", "--budget", "0"], "--seed"),
        (["study", "{tmp}/s", "--samples", "99999999999999999999", "--quiet"], "samples must be a positive integer"),
        (["study", "{tmp}/s", "--workers", "0", "--quiet"], "workers must be a positive integer"),
    ],
)
def test_out_of_range_options_are_one_line_errors(tmp_path, capsys, args, fragment):
    args = [
        str(EXAMPLES / "table_5_2.txt")
        if a == "T52"
        else str(EXAMPLES / "igp_2_cables.toml")
        if a == "IGP"
        else a.format(tmp=tmp_path)
        for a in args
    ]
    code = main(args + (["--quiet"] if args[0] == "solve" else []))
    if fragment is None:  # a thread count past the cores: cut to them, with a warning
        out, err = capsys.readouterr()
        assert code == 0 and err.startswith("dgpsolver: warning: --threads") and out
        return
    assert code == 2
    one_line_error(capsys, fragment)


def test_python_api_promises_value_errors():
    robot = read_config(EXAMPLES / "table_5_2.txt").robot
    problem = read_igp(EXAMPLES / "igp_2_cables.toml")
    calls = [
        lambda: solve(robot, sizes=[-1]),
        lambda: solve(robot, sizes=[2.7]),
        lambda: solve(robot, sizes=[10**30]),
        lambda: solve(robot, seed=2**64),
        lambda: solve(robot, nsolmiss=1.5),
        lambda: solve(robot, threads=0),
        lambda: solve(robot, tracker={"min_step": 1e300}),
        lambda: solve(robot, time_limit=0),
        lambda: solve_taut(robot, group=[0, 10**30]),
        lambda: solve_taut(robot, threads=2.0),
        lambda: solve_igp(problem, seed=-1),
        lambda: solve_igp(problem, threads=-(10**30)),
        lambda: Robot(a=[[10**400, 0, 0]], b=[[0, 0, 0]], g=[0, 0, 0], load=[0, 0, 1], lengths=[1]),
    ]
    for k, call in enumerate(calls):
        with pytest.raises(ValueError) as info:
            call()
        assert "\n" not in str(info.value) and len(str(info.value)) < 300, (k, str(info.value))
    # a thread count past the cores is cut to them
    assert solve(robot, threads=10**20).complete and solve_igp(problem, threads=10**20).complete


def test_sizes_are_not_truncated():
    robot = read_config(EXAMPLES / "table_5_2.txt").robot
    with pytest.raises(ValueError, match=r"each group size must be an integer, got 2.7"):
        solve(robot, sizes=[2.7])


def test_a_step_size_message_has_readable_numbers_and_the_file_names(tmp_path, capsys):
    text = (EXAMPLES / "table_5_2.txt").read_text().replace("CONFIG\n", "CONFIG\nMinStepSizeBeforeEG: 1e300;\n")
    path = write(tmp_path, "steps.txt", text)
    assert main(["solve", path, "--quiet"]) == 2
    err = one_line_error(capsys, f"{path}:", "MinStepSizeBeforeEG (1e+300) is larger than MaxStepSize (0.5 by default)")
    assert "min_step" not in err and "0000000000" not in err
    with pytest.raises(ValueError, match=r"tracker min_step 1e\+300 is larger than max_step 0.5 \(the default\)"):
        solve(read_config(EXAMPLES / "table_5_2.txt").robot, tracker={"min_step": 1e300})


# ---- 3. nesting ---------------------------------------------------------------------------


@pytest.mark.parametrize("command", ["solve", "taut", "igp"])
@pytest.mark.parametrize(
    "suffix,text",
    [
        (".json", "[" * 100000 + "]" * 100000),
        (".toml", "a = " + "[" * 100000 + "]" * 100000 + "\n"),
        (".json", '{"a": ' + "[" * 500 + "]" * 500 + "}"),
    ],
)
def test_deeply_nested_files_are_bad_input(tmp_path, capsys, command, suffix, text):
    path = write(tmp_path, "nested" + suffix, text)
    assert main([command, path] + (["--quiet"] if command == "solve" else [])) == 2
    one_line_error(capsys, path)


def test_deep_lists_in_the_api_are_value_errors():
    deep: list = [0.0]
    for _ in range(50):
        deep = [deep]
    with pytest.raises(ValueError, match="nested more than 8 deep"):
        Robot(a=deep, b=[[0, 0, 0]], g=[0, 0, 0], load=[0, 0, 1], lengths=[1])


# ---- 6. the output folder -----------------------------------------------------------------


def test_unwritable_output_folder_is_found_before_solving(tmp_path, capsys, monkeypatch):
    import dgpsolver.dgp.cli as solve_cli

    def must_not_solve(*args, **kwargs):
        raise AssertionError("solved although the output folder cannot be written")

    monkeypatch.setattr(solve_cli, "solve", must_not_solve)
    assert main(["solve", str(EXAMPLES / "table_5_2.txt"), "-o", "/proc/out", "--quiet"]) == 2
    err = one_line_error(capsys, "/proc/out: cannot create the output folder there")
    assert ".partial" not in err and ".check" not in err


def test_a_write_error_names_the_users_folder(tmp_path, capsys, monkeypatch):
    import dgpsolver.dgp.cli as solve_cli
    import dgpsolver.io.output as output

    def full(path, text):
        raise OSError(28, "No space left on device", path)

    monkeypatch.setattr(solve_cli, "solve", solve_once)
    monkeypatch.setattr(output, "_write_text", full)
    folder = str(tmp_path / "out")
    assert main(["solve", str(EXAMPLES / "table_5_2.txt"), "-o", folder, "--quiet"]) == 2
    err = one_line_error(capsys, f"{folder}: cannot write the output folder: No space left on device")
    assert ".partial" not in err and list(tmp_path.iterdir()) == []


def test_an_empty_output_name_is_refused(capsys):
    assert main(["solve", str(EXAMPLES / "table_5_2.txt"), "-o", "", "--quiet"]) == 2
    one_line_error(capsys, "-o: the output folder's name is empty")


def test_result_write_twice_with_overwrite(tmp_path):
    result = solve_once(read_config(EXAMPLES / "table_5_2.txt").robot)
    folder = str(tmp_path / "out")
    result.write(folder)
    with pytest.raises(ValueError, match="the output folder exists"):
        result.write(folder)
    (tmp_path / "out" / "stale").write_text("from the first run")
    result.write(folder, overwrite=True)
    assert not (tmp_path / "out" / "stale").exists() and (tmp_path / "out" / "result.json").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    (tmp_path / "mine").mkdir()
    with pytest.raises(ValueError, match="not an output folder of dgpsolver"):
        result.write(str(tmp_path / "mine"), overwrite=True)


def test_search_refuses_an_existing_output_folder_before_searching(tmp_path, capsys):
    (tmp_path / "out").mkdir()
    assert main(["search", "--cables", "2", "--budget", "1", "--quiet", "-o", str(tmp_path / "out")]) == 2
    one_line_error(capsys, "the output folder exists")


# ---- 7. igp --check -----------------------------------------------------------------------


def test_igp_check_does_not_call_an_unfeasible_pose_feasible(capsys):
    assert main(["igp", str(EXAMPLES / "igp_table_4_1.toml"), "--check"]) == 0
    out = capsys.readouterr().out
    verdicts = [line for line in out.splitlines() if line.startswith("  sol ")]
    assert len(verdicts) == 5
    # no real solution of Table 4.1 has nonnegative tensions and stability (flag 1)
    assert all("assigned pose an equilibrium found by the DGP, but not a feasible one" in v for v in verdicts)
    assert main(["igp", str(EXAMPLES / "igp_3_cables_position.toml"), "--check"]) == 0
    verdicts = [line for line in capsys.readouterr().out.splitlines() if line.startswith("  sol ")]
    assert "the only feasible equilibrium" in verdicts[0] and "feasible, with other feasible equilibria" in verdicts[1]
    assert all("not a feasible one" in v for v in verdicts[2:])


def test_igp_check_agrees_with_the_flags():
    result = solve_igp(read_igp(EXAMPLES / "igp_3_cables_position.toml"))
    for k, s in enumerate(result.solutions):
        if s.is_real:
            check = result.check(k)
            assert check.assigned_feasible == (s.flag == 1)
            assert not check.unique or check.assigned_feasible


# ---- 8. small ones ------------------------------------------------------------------------


def test_a_closed_pipe_ends_quietly():
    proc = subprocess.run(
        f"{sys.executable} -m dgpsolver solve examples/table_5_3.txt --quiet | head -1",
        shell=True,
        capture_output=True,
        text=True,
        cwd=ROOT,
        executable="/bin/bash",
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    assert proc.stdout.startswith("admissible configurations") and proc.stderr == ""
    proc = subprocess.run(
        ["bash", "-o", "pipefail", "-c", f"{sys.executable} -m dgpsolver solve examples/table_5_3.txt --quiet | true"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert proc.returncode in (0, 141) and proc.stderr == ""


@pytest.mark.parametrize("token", ["1_0", "\u0661\u0660", "0x10", "1e", "--5"])
def test_numbers_are_ascii_decimals(tmp_path, capsys, token):
    text = (EXAMPLES / "table_5_2.txt").read_text().replace("Load: 0, 0, 10", f"Load: 0, 0, {token}")
    path = write(tmp_path, "r.txt", text)
    assert main(["solve", path, "--quiet"]) == 2
    one_line_error(capsys, f"{path}:6:", "is not a number")


def test_integers_are_ascii_digits(tmp_path, capsys):
    text = (EXAMPLES / "table_5_2.txt").read_text().replace("NCPUs:", "NCPUs: \u0662")
    assert main(["solve", write(tmp_path, "r.txt", text), "--quiet"]) == 2
    one_line_error(capsys, "NCPUs must be an integer")


def test_a_fifo_with_no_writer_does_not_hang(tmp_path, capsys, monkeypatch):
    import dgpsolver.io.config as config

    monkeypatch.setattr(config, "FIFO_WAIT", 0.5)
    fifo = tmp_path / "robot.txt"
    os.mkfifo(fifo)
    codes: list[int] = []
    thread = threading.Thread(target=lambda: codes.append(main(["solve", str(fifo), "--quiet"])), daemon=True)
    thread.start()
    thread.join(20)
    assert codes == [2]
    one_line_error(capsys, f"{fifo}: a named pipe with nothing written to it (waited 0.5 s)")


def test_a_fifo_with_a_writer_is_read(tmp_path):
    fifo = tmp_path / "robot.json"
    os.mkfifo(fifo)
    proc = subprocess.Popen(["bash", "-c", f"cat examples/table_5_2.json > {fifo}"], cwd=ROOT)
    try:
        assert read_config(fifo).robot == read_config(EXAMPLES / "table_5_2.json").robot
    finally:
        proc.wait(20)


@pytest.mark.parametrize("name", ["table_5_2.txt", "table_5_2.json"])
def test_standard_input_in_any_form(name):
    proc = subprocess.run(
        program("solve", "-", "--quiet"),
        cwd=ROOT,
        capture_output=True,
        text=True,
        input=(EXAMPLES / name).read_text(),
    )
    assert proc.returncode == 0, proc.stderr
    assert "admissible configurations with nonnegative tensions: 6" in proc.stdout


def test_standard_input_toml_and_igp():
    robot = json.loads(TABLE_5_2)
    toml = "".join(f"{k} = {json.dumps(v)}\n" for k, v in robot.items())
    proc = subprocess.run(program("taut", "-"), cwd=ROOT, capture_output=True, text=True, input=toml)
    assert proc.returncode == 0 and "solutions with every tension nonzero: 24 found" in proc.stdout, proc.stderr
    proc = subprocess.run(
        program("igp", "-"),
        cwd=ROOT,
        capture_output=True,
        text=True,
        input=(EXAMPLES / "igp_2_cables.toml").read_text(),
    )
    assert proc.returncode == 0, proc.stderr


def test_endless_files_are_refused(capsys):
    assert main(["solve", "/dev/zero", "--quiet"]) == 2
    one_line_error(capsys, "/dev/zero: larger than 16 MB")


def test_taut_reads_every_input_form(capsys):
    outputs = []
    for name in ("table_5_2.json", "table_5_2.txt"):
        assert main(["taut", str(EXAMPLES / name)]) == 0
        outputs.append(capsys.readouterr().out)
    assert outputs[0] == outputs[1]


def test_many_threads_are_cut_to_the_cores_with_a_warning(capsys):
    assert main(["solve", str(EXAMPLES / "table_5_2.txt"), "--threads", "2000", "--quiet"]) == 0
    err = capsys.readouterr().err
    cores = available_cores()
    assert (
        err == f"dgpsolver: warning: --threads 2000: this machine has {cores} core{'s' if cores > 1 else ''},"
        f" using {cores}\n"
    )


def test_igp_engine_errors_name_the_file(tmp_path, capsys):
    text = (EXAMPLES / "igp_3_cables_position.toml").read_text()
    problem = read_igp(EXAMPLES / "igp_3_cables_position.toml")
    # coinciding base anchors: found by the engine, named with the file
    a = np.array(problem.a)
    a[1] = a[0]
    lines = [f"a = {json.dumps(a.tolist())}" if line.startswith("a = ") else line for line in text.splitlines()]
    path = write(tmp_path, "same_anchors.toml", "\n".join(lines) + "\n")
    assert main(["igp", path]) == 2
    one_line_error(capsys, f"{path}: ", "coincide")
    assert isinstance(problem, IgpProblem)


def test_study_method_has_help(capsys):
    with pytest.raises(SystemExit):
        main(["study", "--help"])
    out = capsys.readouterr().out
    assert "--method {parameter,parameter-then-general,general}" in out and "general solve only" in out


def test_a_program_error_is_still_one_line(monkeypatch, capsys):
    import dgpsolver.taut.cli as taut_cli

    def broken(*args, **kwargs):
        raise TypeError("a bug")

    monkeypatch.setattr(taut_cli, "solve_taut", broken)
    assert main(["taut", str(EXAMPLES / "table_5_2.json")]) == 1
    assert capsys.readouterr().err == "dgpsolver: internal error: TypeError: a bug\n"
