"""Signals, through the real command: Ctrl-C (SIGINT) ends any subcommand with exit code 130
and the one line `dgpsolver: interrupted`, SIGTERM (timeout, batch schedulers) with 143 and
`dgpsolver: terminated`, within a second or two even in the middle of a long engine call,
and nothing half-written is left behind (no `.NAME.xxxx.partial` folder, no `.tmp` file)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable

import pytest
from conftest import ENV, EXAMPLES, far_g_robot, program, started

SIGNALS = [(signal.SIGINT, "interrupted"), (signal.SIGTERM, "terminated")]


def signalled(
    args: list[str], signum: int, cwd: Path, after: float = 1.0, ready: Callable[[], bool] | None = None
) -> tuple[int, str, float]:
    """Run `dgpsolver ARGS`, send `signum` `after` seconds after the command has started (or,
    with `ready`, as soon as ready() holds); (exit code, stderr, seconds from the signal to
    the end)."""
    proc = started(program(*args), cwd, pause=0.02)
    begun = time.monotonic()
    if ready is None:
        time.sleep(after)
    else:
        while not ready() and proc.poll() is None and time.monotonic() - begun < 60:
            time.sleep(0.01)
    assert proc.poll() is None, f"ended before the signal: {proc.communicate()}"
    sent = time.monotonic()
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, err, time.monotonic() - sent


def leftovers(folder: Path) -> list[str]:
    return sorted(
        str(p.relative_to(folder))
        for p in folder.rglob("*")
        if ".partial" in p.name or p.name.endswith(".tmp") or ".old" in p.name
    )


@pytest.mark.parametrize("signum,word", SIGNALS)
def test_solve_stops_at_once_inside_a_long_group(tmp_path, signum, word):
    robot = far_g_robot(tmp_path)
    code, err, seconds = signalled(["solve", str(robot), "-o", str(tmp_path / "out"), "--quiet"], signum, tmp_path)
    assert (code, err) == (128 + signum, f"dgpsolver: {word}\n")
    assert seconds < 5
    assert sorted(p.name for p in tmp_path.iterdir()) == ["far_g.txt"]


@pytest.mark.parametrize("signum,word", SIGNALS)
def test_solve_interrupted_while_writing_leaves_no_partial_folder(tmp_path, signum, word):
    # the plots of Table 5.4's thirteen configurations take seconds to draw into the staging
    # folder: the signal comes as soon as that folder exists, however fast the solve was
    def writing() -> bool:
        return any(".partial" in p.name for p in tmp_path.iterdir())

    code, err, _ = signalled(
        ["solve", str(EXAMPLES / "table_5_4.txt"), "-o", str(tmp_path / "out"), "--plot", "--quiet"],
        signum,
        tmp_path,
        ready=writing,
    )
    assert (code, err) == (128 + signum, f"dgpsolver: {word}\n")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("signum,word", SIGNALS)
def test_igp(tmp_path, signum, word):
    code, err, seconds = signalled(["igp", str(EXAMPLES / "igp_table_4_2.toml"), "--check"], signum, tmp_path)
    assert (code, err) == (128 + signum, f"dgpsolver: {word}\n") and seconds < 5


# a search that runs for minutes
LONG_SEARCH = ["search", "--cables", "3", "--budget", "100000", "--patience", "0", "--quiet"]


@pytest.mark.parametrize("signum,word", SIGNALS)
def test_search(tmp_path, signum, word):
    args = [
        *LONG_SEARCH,
        "--checkpoint",
        str(tmp_path / "ck"),
        "-o",
        str(tmp_path / "out"),
    ]
    code, err, seconds = signalled(args, signum, tmp_path)
    assert (code, err) == (128 + signum, f"dgpsolver: {word}\n") and seconds < 5
    assert not (tmp_path / "out").exists() and leftovers(tmp_path) == []


@pytest.mark.parametrize("signum,word", SIGNALS)
def test_search_on_several_processes(tmp_path, signum, word):
    args = [
        *LONG_SEARCH,
        "--starts",
        "2",
        "--workers",
        "2",
        "--checkpoint",
        str(tmp_path / "ck"),
    ]
    code, err, seconds = signalled(args, signum, tmp_path, after=1.5)
    assert (code, err) == (128 + signum, f"dgpsolver: {word}\n") and seconds < 5
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("signum,word", SIGNALS)
def test_study_keeps_its_samples_and_says_how_to_resume(tmp_path, signum, word):
    folder = tmp_path / "s"
    code, err, seconds = signalled(
        ["study", str(folder), "--samples", "5000", "--quiet", "--sizes", "2,3"],
        signum,
        tmp_path,
        ready=lambda: (folder / "study.json").exists(),
    )
    assert code == 128 + signum and seconds < 5, err
    assert err == (
        f"dgpsolver: {word}: the completed samples are kept in {folder}, run the same command again to resume\n"
    )
    assert (folder / "study.json").exists() and leftovers(tmp_path) == []


def python_output(code: str) -> str:
    """The standard output of `python -c code`, run in ENV, which must exit with 0."""
    return subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env=ENV,
    ).stdout


def mapped(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return ""


# The compiled module imported last of those the command line needs (motion.result's csv):
# while it is not mapped, the program is still importing.
LAST_IMPORT = "/_csv."


# What pip writes as the console script `dgpsolver`.
CONSOLE_SCRIPT = """import sys
from dgpsolver.cli import main
if __name__ == '__main__':
    sys.exit(main())
"""


@pytest.mark.skipif(not Path("/proc/self/maps").exists(), reason="reads /proc")
@pytest.mark.parametrize("signum,word", SIGNALS)
@pytest.mark.parametrize("how", ["-m", "console script"])
def test_a_signal_during_the_imports_gives_the_usual_line(tmp_path, signum, word, how):
    # the handlers are there from the package's first line, long before the imports end; the
    # signal is sent three times, as an impatient user or a scheduler does
    script = tmp_path / "bin" / "dgpsolver"
    script.parent.mkdir()
    script.write_text(CONSOLE_SCRIPT)
    command = ["-m", "dgpsolver"] if how == "-m" else [str(script)]
    out_dir = tmp_path / "out"
    proc = started([sys.executable, *command, "solve", str(EXAMPLES / "table_5_2.txt"), "-o", str(out_dir)], tmp_path)
    importing = LAST_IMPORT not in mapped(proc.pid)
    for _ in range(3):
        if proc.poll() is None:
            proc.send_signal(signum)
            time.sleep(0.005)
    out, err = proc.communicate(timeout=60)
    assert importing, "the handlers came only after the imports"
    assert (proc.returncode, err, out) == (128 + signum, f"dgpsolver: {word}\n", "")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bin"]


def test_the_handlers_of_the_start_are_the_programs_only():
    # a program that imports the package keeps Python's own handlers
    code = (
        "import signal, dgpsolver; print(signal.getsignal(signal.SIGINT) is signal.default_int_handler,"
        " signal.getsignal(signal.SIGTERM) is signal.SIG_DFL)"
    )
    assert python_output(code) == "True True\n"


def test_a_signal_while_the_engine_thread_starts_is_raised_after_the_start(monkeypatch):
    # Thread.start waits on an Event: an exception raised by a signal handler inside that
    # wait can leave the Event's lock taken ("release unlocked lock", or a start that never
    # returns). The handler of the command line raises through raise_unless_held, which
    # holds the exception until the start is over.
    import os
    import threading
    import traceback

    from dgpsolver import engine

    start = threading.Thread.start

    def start_with_a_signal(thread: threading.Thread) -> None:
        os.kill(os.getpid(), signal.SIGINT)  # its handler runs at the next Python step, inside start
        start(thread)

    previous = signal.signal(signal.SIGINT, lambda *_: engine.raise_unless_held(KeyboardInterrupt()))
    monkeypatch.setattr(threading.Thread, "start", start_with_a_signal)
    try:
        with pytest.raises(KeyboardInterrupt) as caught:
            engine.call(time.sleep, 0.2)
    finally:
        signal.signal(signal.SIGINT, previous)
    files = [frame.filename for frame in traceback.extract_tb(caught.value.__traceback__)]
    assert files[-1].endswith("engine.py") and not any(f.endswith("threading.py") for f in files)
    # the thread was started and the call was left to run, as after any signal
    assert engine.abandoned()
    time.sleep(0.3)
    assert not engine.abandoned()


def test_raise_unless_held_raises_at_once_outside_a_held_block():
    from dgpsolver import engine

    with pytest.raises(KeyboardInterrupt):
        engine.raise_unless_held(KeyboardInterrupt())
    with pytest.raises(KeyboardInterrupt), engine.signals_held():
        with engine.signals_held():
            engine.raise_unless_held(KeyboardInterrupt())
            reached = True  # nested blocks: the exception waits for the outermost end
        assert reached


def test_a_signal_just_before_the_engine_thread_starts_leaves_no_thread_to_join(monkeypatch):
    # the exit joins the engine threads still listed: one that never started cannot be
    # joined ("Exception ignored in atexit callback ... cannot join thread before it is started")
    import contextlib

    from dgpsolver import engine

    @contextlib.contextmanager
    def signal_first():
        raise KeyboardInterrupt()
        yield

    monkeypatch.setattr(engine, "signals_held", signal_first)
    with pytest.raises(KeyboardInterrupt):
        engine.call(time.sleep, 0.0)
    assert all(worker.ident is not None for worker in engine._workers)


def test_the_engine_has_looked_at_numpy_once_the_package_is_imported():
    # the engine's first numpy array runs numpy's Python code (its version, its array API):
    # a signal's KeyboardInterrupt in there made the engine panic with a traceback. Done by
    # the import, where the program's start-up handlers end it cleanly.
    code = (
        "import sys, numpy as np, dgpsolver\n"
        "from dgpsolver import _core\n"
        "calls = []\n"
        "sys.setprofile(lambda frame, event, arg:"
        " calls.append(frame.f_code.co_filename) if event == 'call' else None)\n"
        "_core.validate_robot(dict(a=np.array([[0.0, 0, 1]]), b=np.zeros((1, 3)), g=np.zeros(3),"
        " load=np.array([0.0, 0, 1]), lengths=np.array([1.0])))\n"
        "sys.setprofile(None)\n"
        "print(calls)\n"
    )
    assert python_output(code) == "[]\n"
