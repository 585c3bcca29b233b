"""--time-limit and progress during long groups: a run past its limit stops, writes what it
found, reports the groups not solved as INCOMPLETE and exits 3; the engine call running at
the limit is cancelled and returns (no core stays busy); a long engine call keeps the
progress display alive and shows the paths of its group."""

from __future__ import annotations

import json
import re
import subprocess
import threading
import time

import pytest
from conftest import EXAMPLES, ROOT, far_g_robot, program
from dgpsolver import DgpResult, _core, read_config, solve
from dgpsolver.cli import main
from dgpsolver.engine import DeadlineReached, abandoned, call


def test_a_long_group_is_stopped_at_the_time_limit(tmp_path):
    robot = far_g_robot(tmp_path)
    started = time.monotonic()
    proc = subprocess.run(
        program("solve", str(robot), "-o", str(tmp_path / "out"), "--time-limit", "2"),
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=60,
    )
    assert proc.returncode == 3 and time.monotonic() - started < 10, proc.stderr
    assert "INCOMPLETE: 1 group(s) short of the expected solutions: 2-12 (0 of 24)" in proc.stdout
    assert "time limit reached: 1 group(s) not solved: 2-12 (--time-limit 2 s)" in proc.stdout
    out = tmp_path / "out"
    assert "time limit reached: 1 group(s) not solved: 2-12" in (out / "Summary").read_text()
    assert "not solved: the time limit was reached" in (out / "2-12" / "Summary").read_text()
    assert (out / "2-12" / "RealSols").read_text() == ""
    assert (out / "1-1" / "RealSols").read_text().strip()  # the closed-form groups are solved
    doc = json.loads((out / "result.json").read_text())
    assert doc["unsolved"] == ["2-12"] and [g.get("solved", True) for g in doc["groups"]] == [True, True, False]
    assert DgpResult.from_json((out / "result.json").read_text()).unsolved == ("2-12",)


def test_the_group_running_at_the_limit_is_cancelled_and_shows_its_paths(tmp_path):
    robot = read_config(far_g_robot(tmp_path)).robot
    seen = []
    started = time.monotonic()
    result = solve(robot, time_limit=2.5, threads=1, progress=lambda done, total, current: seen.append(current))
    assert time.monotonic() - started < 6
    assert result.unsolved == ("2-12",) and not result.complete
    # the engine thread has returned: nothing runs on behind the result
    assert not abandoned()
    cpu = time.process_time()
    time.sleep(1.0)
    assert time.process_time() - cpu < 0.2, "a core is still busy after the solve returned"
    # the heartbeats while 2-12 ran gave its paths, done of planned (40 in the first round)
    beats = [re.fullmatch(r"2-12, (\d+)/(\d+) paths", c) for c in seen if c and c.startswith("2-12,")]
    assert beats and all(beats), seen
    done, total = (int(n) for n in beats[-1].groups())
    assert 0 < done <= total and total >= 40


def test_a_limit_in_another_thread_cancels_the_group(tmp_path):
    # outside the main thread the deadline cancels the engine through its handle
    robot = read_config(far_g_robot(tmp_path)).robot
    out = {}
    worker = threading.Thread(target=lambda: out.setdefault("result", solve(robot, time_limit=1.5, threads=1)))
    started = time.monotonic()
    worker.start()
    worker.join(timeout=30)
    assert not worker.is_alive() and time.monotonic() - started < 6
    assert out["result"].unsolved == ("2-12",)


def test_a_handle_changes_no_result():
    # the same engine call with and without a progress handle: the same solutions, bit for bit
    args = (read_config(EXAMPLES / "table_5_3.txt").robot, [0, 1, 2])
    handle = _core.Progress()
    plain = _core.solve_group_equilibria(*args, threads=1)
    watched = _core.solve_group_equilibria(*args, threads=1, progress=handle)
    assert plain["complete"] and not watched["taut"]["cancelled"]
    assert json.dumps(plain, sort_keys=True) == json.dumps(watched, sort_keys=True)
    assert handle.done == handle.total == plain["taut"]["paths_tracked"] > 0


def test_groups_not_started_by_the_limit_are_not_solved():
    robot = read_config(EXAMPLES / "table_5_3.txt").robot
    seen = []

    def slow_progress(done, total, current):
        seen.append(current)
        if len(seen) == 1:
            time.sleep(0.3)  # the limit passes before the first group of two cables

    result = solve(robot, time_limit=0.2, progress=slow_progress)
    names = [g.name for g in result.groups]
    assert result.unsolved == tuple(n for n in names if not n.startswith("1-")) and not result.complete
    for g in result.groups:
        assert g.solved == g.name.startswith("1-")
        assert g.solved or (g.found, g.expected, g.configurations) == (0, {2: 24, 3: 156, 4: 216}[len(g.group)], ())
    assert DgpResult.from_json(result.to_json()).unsolved == result.unsolved
    assert seen[-1] is None


def test_a_generous_limit_changes_nothing(capsys):
    assert main(["solve", str(EXAMPLES / "table_5_2.txt"), "--quiet", "--time-limit", "600"]) == 0
    assert "time limit" not in capsys.readouterr().out


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf", "soon"])
def test_a_bad_time_limit_is_refused(value, capsys):
    assert main(["solve", str(EXAMPLES / "table_5_2.txt"), "--quiet", "--time-limit", value]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--time-limit" in err


def test_an_engine_call_keeps_the_progress_alive_and_meets_its_deadline():
    beats = []
    assert call(time.sleep, 0.35, heartbeat=lambda: beats.append(time.monotonic()), heartbeat_seconds=0.1) is None
    assert len(beats) >= 2
    started = time.monotonic()
    with pytest.raises(DeadlineReached):
        call(time.sleep, 0.5, deadline=time.monotonic() + 0.1)
    assert time.monotonic() - started < 0.4
