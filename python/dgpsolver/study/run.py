"""Running a study: on local threads by default, on a dask.distributed cluster on request.

The engine releases the GIL, so local samples run on a pool of threads, each solving one
sample with one engine thread (no inter-thread synchronisation inside a solve, and no
process start-up). On a cluster each sample is one task; dask re-runs the tasks of a worker
that is lost. In both cases the client collects the rows and writes them to the study
folder, so workers need no shared file system.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator, Sequence
from typing import Any, Callable, Optional, TextIO

from ..dgp import FamilyStarts
from ..dgp import family_starts as adapted_starts
from ..engine import available_cores, shown
from ..pools import Pool, pool_for
from ..taut import METHODS
from .derived import DEFAULT_SIZES, MAX_CABLES, solve_sample
from .report import StudyResult
from .sampling import RobotSource, Sampler
from .store import StudyFolder

# progress(done, total, rate, seconds_left): after each completed sample; rate in samples
# per second over this run, seconds_left None until a rate is known.
StudyProgress = Callable[[int, int, float, Optional[float]], None]

MAX_SAMPLES = 2**53  # sample indices stay exact wherever they go (float columns, JSON)


def run_study(
    folder: str,
    samples: int = 500,
    seed: int = 1,
    sizes: Sequence[int] = DEFAULT_SIZES,
    sampler: Sampler | None = None,
    robots: Sequence[Any] | None = None,
    method: str = "parameter-then-general",
    workers: int | None = None,
    scheduler: Any | None = None,
    progress: StudyProgress | None = None,
    flush_samples: int = 16,
    flush_seconds: float = 60.0,
    family_starts: bool | FamilyStarts = True,
    resolve_incomplete: bool = False,
    resolve_unproven: bool = False,
    starts_progress: Callable[[int, int], None] | None = None,
) -> StudyResult:
    """Solve samples 0..samples-1 not yet in `folder` and return the study's result.

    Each sample is a robot (drawn by `sampler`, default HexagonSampler(), from
    default_rng([seed, i]), or robots[i]); each of its derived robots with a number of cables
    in `sizes` gets one row. `seed` also seeds the engine. workers: local threads (default
    all cores); scheduler: a dask.distributed scheduler address ("tcp://host:8786") or a
    distributed.Client, to run the samples on that cluster instead. Rows are flushed to the
    folder every `flush_samples` samples or `flush_seconds`, and whatever was completed is
    flushed when the run stops early (an exception, Ctrl-C); running again resumes.
    family_starts: first adapt the engine's start systems to the family's centre robot (the
    sampler's centre(), or the first robot of a list): it costs about one sample and makes
    every sample several times faster, with the same solutions. A FamilyStarts object
    (dgpsolver.family_starts) is used as it is. resolve_incomplete: first forget the stored
    samples that have a derived robot with an incomplete group, and solve them again (after
    an engine upgrade, say); resolve_unproven: the same for every sample with a group not
    proven complete (rows written before certificates included). starts_progress(done,
    total): the paths of the family start systems' computation, every second or so.
    """
    sizes = _check_sizes(sizes)
    if method not in METHODS:
        raise ValueError(f"invalid option: unknown method {method!r} (use {', '.join(METHODS)})")
    if isinstance(samples, bool) or not isinstance(samples, int) or not 1 <= samples <= MAX_SAMPLES:
        raise ValueError(f"invalid option: samples must be a positive integer, at most 2**53, got {shown(samples)}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise ValueError(f"invalid option: seed must be a nonnegative integer below 2**63, got {shown(seed)}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"invalid option: workers must be a positive integer, got {shown(workers)}")
    if workers is not None:
        workers = min(workers, available_cores())  # more threads than cores only queue
    source = RobotSource(sampler=sampler, robots=robots, seed=seed)
    if source.available is not None and samples > source.available:
        raise ValueError(f"invalid option: {samples} samples asked for, the list holds {source.available} robots")

    store = StudyFolder(folder)
    store.open({"seed": seed, "sizes": sizes, "method": method, "source": source.describe()})
    if resolve_incomplete or resolve_unproven:
        store.forget_incomplete(samples, unproven=resolve_unproven)
    done = store.done_samples()
    remaining = samples - sum(1 for i in done if i < samples)
    todo = (i for i in range(samples) if i not in done)  # lazily: a study may ask for millions
    if remaining:
        pool = pool_for(scheduler, workers)
        try:
            starts = family_starts if isinstance(family_starts, FamilyStarts) else None
            centre = source.centre() if family_starts is True else None
            if centre is not None and max(sizes) >= 2:
                starts = adapted_starts(centre, sizes=range(2, max(sizes) + 1), seed=seed, progress=starts_progress)
            if starts is not None:
                starts = pool.share(starts)
            _run(
                store,
                source,
                todo,
                remaining,
                samples,
                sizes,
                method,
                seed,
                pool,
                progress,
                flush_samples,
                flush_seconds,
                starts,
            )
        finally:
            pool.close()
    table = store.table(samples)
    store.write_results(table)
    return StudyResult(table=table, samples=samples, sizes=sizes, folder=store.path)


def _check_sizes(sizes: Sequence[int]) -> tuple[int, ...]:
    out = sorted({int(s) for s in sizes})
    if not out or any(not 1 <= s <= MAX_CABLES for s in out):
        raise ValueError(
            f"invalid option: robot sizes must be numbers of cables between 1 and {MAX_CABLES}, got {list(sizes)}"
        )
    return tuple(out)


def _run(
    store: StudyFolder,
    source: RobotSource,
    todo: Iterator[int],
    remaining: int,
    total: int,
    sizes: tuple[int, ...],
    method: str,
    seed: int,
    pool: Pool,
    progress: StudyProgress | None,
    flush_samples: int,
    flush_seconds: float,
    starts: Any,
) -> None:
    start = time.monotonic()
    pending: dict[Any, int] = {}
    queue = iter(todo)
    buffer: dict[str, list[Any]] = {}
    last_flush = start
    done = total - remaining

    def flush() -> None:
        nonlocal buffer, last_flush
        if buffer:
            store.write_part(buffer)
        buffer, last_flush = {}, time.monotonic()

    def submit_more() -> None:
        for index in queue:
            robot = source.robot(index)  # drawn here, so a sampler need not travel to workers
            pending[pool.submit(solve_sample, robot, index, sizes, method, seed, 1, starts)] = index
            if len(pending) >= pool.window:
                return

    try:
        submit_more()
        solved = 0
        while pending:
            finished = pool.wait_first(list(pending))
            for future in finished:
                index = pending.pop(future)
                try:
                    rows = future.result()
                except ValueError as exc:
                    raise ValueError(f"sample {index}: {exc}") from None
                for key, values in rows.items():
                    buffer.setdefault(key, []).extend(values)
                solved += 1
                done += 1
                if progress:
                    rate = solved / max(time.monotonic() - start, 1e-9)
                    progress(done, total, rate, (total - done) / rate if rate > 0 else None)
            if len(set(buffer.get("sample", ()))) >= flush_samples or time.monotonic() - last_flush >= flush_seconds:
                flush()
            submit_more()
    finally:
        flush()  # whatever is complete is kept, however the run ends


class ProgressBar:
    """Samples done, rate and time left on a stream: redrawn in place on a terminal, a line
    every `every` seconds otherwise (logs)."""

    WIDTH = 30

    def __init__(self, stream: TextIO = sys.stderr, every: float = 30.0):
        self.stream = stream
        self.tty = stream.isatty()
        self.every = every
        self.last = -float("inf")

    def __call__(self, done: int, total: int, rate: float, left: float | None) -> None:
        now = time.monotonic()
        text = (
            f"{done}/{total} samples, {rate:.3g} samples/s, "
            f"{_duration(left) + ' left' if left is not None else 'time left unknown'}"
        )
        if self.tty:
            filled = self.WIDTH * done // max(total, 1)
            self.stream.write(f"\r[{'#' * filled}{'.' * (self.WIDTH - filled)}] {text}\033[K")
            if done == total:
                self.stream.write("\n")
            self.stream.flush()
        elif now - self.last >= self.every or done == total:
            print(f"dgpsolver study: {text}", file=self.stream, flush=True)
            self.last = now


def _duration(seconds: float) -> str:
    seconds = round(seconds)
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"
