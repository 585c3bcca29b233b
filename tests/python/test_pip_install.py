"""A user with pip and without the repository: `pip install <repository>` into a fresh virtual
environment builds the wheel (maturin, the engine compiled in a target folder of its own under
the repository's target/, PIP_TARGET, kept from one run to the next so that a second build is
warm, while the environment is new each time and reached through a link of fixed path), then,
from a folder outside the repository, the installed `dgpsolver` lists its bundled examples,
copies one and solves it; the package's py.typed and the examples are installed files, not
links into the repository."""

from __future__ import annotations

import os
import subprocess
import sys
import time
import venv

import pytest
from conftest import ROOT

# Longest the build and the install may take (the engine compiled from nothing, the
# dependencies downloaded, on a busy machine).
INSTALL_SECONDS = 3600
# The cargo target folder of the wheel's build: apart from target/release, which the
# development builds (other features and flags) would otherwise rebuild in turn.
PIP_TARGET = ROOT / "target" / "pip-install"
PIP_LINK = PIP_TARGET / "venv"


def clean_env(**extra: str) -> dict[str, str]:
    """This environment without what would point Python at the repository or another venv."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    return {**env, **extra}


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(the fresh environment's bin folder, the seconds `pip install` took)."""
    env_dir = tmp_path_factory.mktemp("venv")
    venv.EnvBuilder(with_pip=True, clear=True).create(env_dir)
    bin_dir = env_dir / ("Scripts" if os.name == "nt" else "bin")
    # The build's interpreter is a build input (maturin gives its path to pyo3, whose build
    # scripts run again when it changes, and with them the engine's extension): pip runs
    # through a link of fixed path to the new environment, PIP_LINK.
    python = bin_dir / "python"
    if os.name != "nt":
        PIP_TARGET.mkdir(parents=True, exist_ok=True)
        PIP_LINK.unlink(missing_ok=True)
        PIP_LINK.symlink_to(env_dir, target_is_directory=True)
        python = PIP_LINK / "bin" / "python"
    started = time.monotonic()
    try:
        proc = subprocess.run(
            [str(python), "-m", "pip", "install", "--disable-pip-version-check", str(ROOT)],
            capture_output=True,
            text=True,
            cwd=env_dir,
            env=clean_env(CARGO_TARGET_DIR=str(PIP_TARGET)),
            timeout=INSTALL_SECONDS,
        )
        seconds = time.monotonic() - started
        where = f"pip install failed after {seconds:.0f} s\n{proc.stdout[-3000:]}\n{proc.stderr[-5000:]}"
        assert proc.returncode == 0, where
        print(f"\npip install {ROOT}: {seconds:.0f} s", file=sys.stderr)
        yield bin_dir, seconds  # the installed scripts start through the link: kept until the end
    finally:
        PIP_LINK.unlink(missing_ok=True)


def dgpsolver(bin_dir, *args: str, cwd) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(bin_dir / "dgpsolver"), *args], capture_output=True, text=True, cwd=cwd, env=clean_env(), timeout=600
    )


def test_the_installed_command_lists_copies_and_solves_an_example(installed, tmp_path):
    bin_dir, _ = installed
    work = tmp_path / "work"  # outside the repository
    work.mkdir()
    listed = dgpsolver(bin_dir, "examples", cwd=work)
    assert listed.returncode == 0, listed.stderr
    names = [line.split()[0] for line in listed.stdout.splitlines() if line and not line.startswith("copy ")]
    assert "table_5_2.txt" in names and "special/square_frame.txt" in names and len(names) >= 20
    copied = dgpsolver(bin_dir, "examples", "table_5_2.txt", cwd=work)
    assert (copied.returncode, copied.stdout) == (0, "table_5_2.txt\n"), copied.stderr
    solved = dgpsolver(bin_dir, "solve", "table_5_2.txt", "-o", "out", "--quiet", cwd=work)
    assert solved.returncode == 0, solved.stderr
    assert (work / "out" / "result.json").is_file() and "proven complete" in solved.stdout
    everything = dgpsolver(bin_dir, "examples", "--all", "-o", "all", cwd=work)
    assert everything.returncode == 0 and len(everything.stdout.splitlines()) == len(names), everything.stderr


def test_the_package_files_are_installed_not_linked(installed, tmp_path):
    bin_dir, _ = installed
    code = (
        "import pathlib, dgpsolver, dgpsolver.examples as e\n"
        "package = pathlib.Path(dgpsolver.__file__).parent\n"
        "print(package)\n"
        "print((package / 'py.typed').is_file(), (package / '_core.pyi').is_file())\n"
        "print(e.FOLDER.is_dir() and not (package / 'examples' / 'bundled').is_symlink())\n"
    )
    proc = subprocess.run(
        [str(bin_dir / "python"), "-c", code], capture_output=True, text=True, cwd=tmp_path, env=clean_env()
    )
    assert proc.returncode == 0, proc.stderr
    package, typed, bundled = proc.stdout.splitlines()
    assert "site-packages" in package and not package.startswith(str(ROOT / "python")), package
    assert typed == "True True" and bundled == "True"
