"""Cable-length trajectories of `dgpsolver track`: reading and checking them.

A trajectory file is CSV with a header `t,rho_1,...,rho_n` and one sample per line:

    # t, lengths of cables 1..n (the robot's units); `#` starts a comment
    t,rho_1,rho_2
    0.0, 10.29326, 11.09527
    0.5, 10.5, 11.0

t must increase strictly; every length must be positive, finite and at most 1e300 (as a
robot's). Between samples the lengths move linearly. A UTF-8 byte-order mark before the
header (spreadsheets write one) is allowed. Every problem is one ValueError
"<file>:<line>: <problem>".
"""

from __future__ import annotations

import math
import os
import stat
from array import array
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, BinaryIO, Union

import numpy as np
import numpy.typing as npt

from ..io.config import opened_input
from ..robot import MAX_MAGNITUDE

PathLike = Union[str, "os.PathLike[str]"]

# A trajectory file is read line by line into arrays; beyond this it is refused.
MAX_TRAJECTORY_BYTES = 200_000_000
# Longest line: a sample of six lengths is under 200 characters (and /dev/zero has no end of line).
MAX_LINE_BYTES = 1 << 16
# A UTF-8 byte-order mark, as spreadsheets write it before the header.
BOM = "\ufeff"


@dataclass(frozen=True)
class Trajectory:
    """t (K,) strictly increasing; lengths (K, n) positive; source names the file."""

    t: np.ndarray
    lengths: np.ndarray
    source: str = "<trajectory>"

    @property
    def samples(self) -> int:
        return int(self.t.shape[0])

    @property
    def cables(self) -> int:
        return int(self.lengths.shape[1])


def make_trajectory(t: Any, lengths: Any, source: str = "<trajectory>") -> Trajectory:
    """A checked Trajectory from arrays: t (K,), lengths (K, n)."""
    try:
        times = np.array(t, dtype=np.float64)
        rho = np.array(lengths, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{source}: not arrays of numbers ({exc})") from None
    if times.ndim != 1 or times.size == 0:
        raise ValueError(f"{source}: t must be a non-empty 1-D array, got shape {times.shape}")
    if rho.ndim != 2 or rho.shape[0] != times.size:
        raise ValueError(f"{source}: lengths must have shape ({times.size}, n), got shape {rho.shape}")
    # the first bad sample, found by numpy, is worded by _check_sample
    with np.errstate(invalid="ignore"):
        good = np.isfinite(times) & np.all(np.isfinite(rho) & (rho > 0) & (rho <= MAX_MAGNITUDE), axis=1)
        good[1:] &= times[1:] > times[:-1]
    bad = np.flatnonzero(~good)
    if bad.size:
        k = int(bad[0])
        _check_sample(times, rho, k, f"{source}: sample {k + 1}")
    times.flags.writeable = False
    rho.flags.writeable = False
    return Trajectory(times, rho, source)


def _check_sample(times: np.ndarray, rho: np.ndarray, k: int, where: str) -> None:
    if not math.isfinite(times[k]):
        raise ValueError(f"{where}: t is {times[k]}, not a finite number")
    if k > 0 and not times[k] > times[k - 1]:
        raise ValueError(f"{where}: t = {times[k]:g} does not increase (previous t = {times[k - 1]:g})")
    for i, r in enumerate(rho[k]):
        _check_length(float(r), i, where)


def _check_length(r: float, i: int, where: str) -> None:
    if not (math.isfinite(r) and r > 0):
        raise ValueError(f"{where}: rho_{i + 1} is {cell_text(r)}, it must be positive and finite")
    if r > MAX_MAGNITUDE:  # as a robot's lengths (dgpsolver.robot)
        raise ValueError(
            f"{where}: rho_{i + 1} (column {i + 2}) is {cell_text(r)}, larger than"
            f" {MAX_MAGNITUDE:.0e}: give the robot and its trajectory in a larger unit of length"
        )


def read_trajectory(path: PathLike, cables: int | None = None) -> Trajectory:
    """Read a trajectory CSV file ("-": standard input), line by line; `cables`, when given,
    is the robot's number of cables. A named pipe is given as long as a robot file to start."""
    with opened_input(path) as (name, f):
        if not stat.S_ISFIFO(os.fstat(f.fileno()).st_mode) and os.fstat(f.fileno()).st_size > MAX_TRAJECTORY_BYTES:
            raise ValueError(f"{name}: larger than {MAX_TRAJECTORY_BYTES} bytes")
        return parse_trajectory(_lines(f, name), name, cables)


def _lines(f: BinaryIO, name: str) -> Iterator[str]:
    """The lines of a binary file as text (UTF-8, a byte-order mark first allowed), each
    checked for its length and the total for MAX_TRAJECTORY_BYTES."""
    read = 0
    for number, raw in enumerate(iter(lambda: f.readline(MAX_LINE_BYTES + 1), b""), start=1):
        read += len(raw)
        if read > MAX_TRAJECTORY_BYTES:
            raise ValueError(f"{name}: larger than {MAX_TRAJECTORY_BYTES} bytes")
        if len(raw) > MAX_LINE_BYTES:
            raise ValueError(f"{name}:{number}: a line longer than {MAX_LINE_BYTES} bytes, not a trajectory")
        try:
            yield raw.decode("utf-8")
        except UnicodeDecodeError:
            raise ValueError(f"{name}:{number}: not a text file (invalid UTF-8)") from None


def parse_trajectory(text: str | Iterable[str], source: str, cables: int | None = None) -> Trajectory:
    """A trajectory from its text, or from its lines (read_trajectory streams them)."""
    lines = text.splitlines() if isinstance(text, str) else text
    header: Sequence[str] | None = None
    times = array("d")
    rows = array("d")  # the lengths, sample after sample
    last_t = -math.inf
    for number, raw in enumerate(lines, start=1):
        if number == 1 and raw.startswith(BOM):
            raw = raw[1:]
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c.strip() for c in line.split(",")]
        where = f"{source}:{number}"
        if header is None:
            header = cells
            n = len(cells) - 1
            expected = ["t"] + [f"rho_{i + 1}" for i in range(n)]
            if [c.lower() for c in cells] != expected or n < 1:
                raise ValueError(f"{where}: the header must be t,rho_1,...,rho_n, got {line[:80]!r}")
            if cables is not None and n != cables:
                raise ValueError(f"{where}: the header names {n} cable length(s), the robot has {cables} cables")
            continue
        if len(cells) != len(header):
            raise ValueError(f"{where}: {len(cells)} columns, the header has {len(header)}")
        values = []
        for name, cell in zip(header, cells):
            try:
                values.append(float(cell))
            except ValueError:
                raise ValueError(f"{where}: {name} is {cell[:40]!r}, not a number") from None
        t = values[0]
        if not math.isfinite(t):
            raise ValueError(f"{where}: t is {cell_text(t)}, not a finite number")
        if times and not t > last_t:
            raise ValueError(f"{where}: t = {t:g} does not increase (previous t = {last_t:g})")
        for i, r in enumerate(values[1:]):
            if not (0 < r <= MAX_MAGNITUDE):  # also NaN
                _check_length(r, i, where)
        times.append(t)
        rows.extend(values[1:])
        last_t = t
    if header is None:
        raise ValueError(f"{source}: empty trajectory (no header t,rho_1,...,rho_n)")
    if not times:
        raise ValueError(f"{source}: no samples after the header")
    lengths = np.frombuffer(rows, dtype=np.float64).reshape(len(times), len(header) - 1)
    return make_trajectory(np.frombuffer(times, dtype=np.float64), lengths, source)


def cell_text(v: float) -> str:
    return f"{v:g}"


def straight(start: npt.ArrayLike, end: npt.ArrayLike, steps: int, source: str = "--to") -> Trajectory:
    """From the lengths `start` to `end` in `steps` equal steps, t = 0..1 (steps + 1 samples)."""
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ValueError(f"{source}: the number of steps must be a positive integer, got {steps!r}")
    a, b = np.asarray(start, dtype=np.float64), np.asarray(end, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"{source}: {b.size} lengths given, the robot has {a.size} cables")
    s = np.linspace(0.0, 1.0, steps + 1)
    return make_trajectory(s, a[None, :] + (b - a)[None, :] * s[:, None], source)
