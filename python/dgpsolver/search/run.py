"""Runs of the search: `search` drives one Search for a budget of iterations, with
checkpoints and a final polish; `search_many` runs independent starts on several processes,
`search_chain` one start after another, each from the best robot of the ones before.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from typing import Any, Callable

import numpy as np
import numpy.typing as npt

from .solutions import complete_solution_set, real_mask
from .state import SearchOptions, SearchState, _state_at, load_state, new_state, save_state
from .step import Search


@dataclass
class SearchRun:
    """A finished (or stopped) run: best count and robot, and the real count per iteration."""

    m: int
    seed: int
    best_real: int
    best_p: list[float]
    history: list[int]
    iterations: int
    fallbacks: int
    note: str


def search(
    m: int,
    budget: int,
    seed: int = 1,
    start: npt.ArrayLike | None = None,
    checkpoint: str | None = None,
    options: SearchOptions | None = None,
    progress: Callable[[str], None] | None = None,
    time_limit: float | None = None,
    polish: int = 150,
) -> SearchRun:
    """Run Dietmaier's algorithm for `budget` iterations (or `time_limit` seconds) from a random
    robot drawn with `seed` (or the reduced parameters `start`), then `polish` steps pushing the
    closest real pairs apart when the run ends on its best count. With `checkpoint`, the state
    is saved there now and then, and a run whose checkpoint exists resumes from it."""
    opts = options or SearchOptions()
    if budget < 0:
        raise ValueError(f"budget is {budget}, it must be nonnegative")
    if checkpoint and os.path.exists(checkpoint):
        state = load_state(checkpoint)
        if state.m != m or state.seed != seed:
            raise ValueError(f"{checkpoint}: checkpoint of another run (m={state.m}, seed={state.seed})")
    else:
        state = new_state(m, seed, start, opts)
    run = Search(state, opts)
    began, saved = time.monotonic(), time.monotonic()
    while state.iteration < budget and not state.done:
        if time_limit is not None and time.monotonic() - began > time_limit:
            state.note = "time limit"
            break
        run.step()
        now = time.monotonic()
        if checkpoint and now - saved > 10.0:
            save_state(state, checkpoint)
            saved = now
        if progress and (state.iteration % 20 == 0 or state.done):
            progress(run.progress_line())
    if checkpoint:
        save_state(state, checkpoint)
    best_p = state.best_p
    if polish:
        # on a copy: a resumed run goes on from the unpolished state, as an uninterrupted one
        copy = (
            Search(SearchState(**json.loads(json.dumps(asdict(state)))), opts)
            if run.real == state.best_real
            else _best_robot_search(m, seed, state, opts)
        )
        if copy is not None:
            copy.polish(polish)
            if copy.real >= state.best_real:
                best_p = copy.state.p
    return SearchRun(
        m=m,
        seed=seed,
        best_real=state.best_real,
        best_p=best_p,
        history=state.history,
        iterations=state.iteration,
        fallbacks=state.fallbacks,
        note=state.note,
    )


def _best_robot_search(m: int, seed: int, state: SearchState, opts: SearchOptions) -> Search | None:
    """A search at the best robot of a run that has left it, from a full solve that counts
    the run's best (its solutions were not kept): its newest real pairs are nearly double, and
    pushed apart they are what an independent solve counts. None when no solve counts it."""
    for method in ("parameter", "general"):
        z = complete_solution_set(m, state.best_p, method=method, seed=seed)
        if z is not None and int(real_mask(z).sum()) == state.best_real:
            return Search(_state_at(m, seed, np.asarray(state.best_p), z, opts), opts)
    return None


def _print_progress(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _search_job(args: tuple[Any, ...]) -> SearchRun:
    m, budget, seed, checkpoint, options, time_limit, verbose = args
    report = _print_progress if verbose else None
    return search(m, budget, seed=seed, checkpoint=checkpoint, options=options, progress=report, time_limit=time_limit)


def search_many(
    m: int,
    budget: int,
    seeds: Sequence[int],
    workers: int = 1,
    checkpoint_dir: str | None = None,
    options: SearchOptions | None = None,
    time_limit: float | None = None,
    verbose: bool = False,
) -> list[SearchRun]:
    """Independent runs, one per seed, on `workers` processes (each run is sequential)."""
    if checkpoint_dir:
        os.makedirs(checkpoint_dir, exist_ok=True)
    jobs = [
        (
            m,
            budget,
            seed,
            os.path.join(checkpoint_dir, f"m{m}_seed{seed}.json") if checkpoint_dir else None,
            options,
            time_limit,
            verbose,
        )
        for seed in seeds
    ]
    if workers <= 1:
        return [_search_job(j) for j in jobs]
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_ignores_ctrl_c)
    try:
        runs = list(pool.map(_search_job, jobs))
    except BaseException:
        # Ctrl-C, a termination signal or a failed run: the other runs stop now, not when
        # they end; a checkpoint being written when its process was stopped is left out.
        for process in list(getattr(pool, "_processes", {}).values()):
            process.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        for job in jobs:
            if job[3] and os.path.exists(f"{job[3]}.tmp"):
                os.remove(f"{job[3]}.tmp")
        raise
    pool.shutdown()
    return runs


def _worker_ignores_ctrl_c() -> None:
    # Ctrl-C reaches every process of the terminal; the parent alone handles it.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def search_chain(
    m: int,
    budget: int,
    seeds: Sequence[int],
    start: npt.ArrayLike | None = None,
    checkpoint_dir: str | None = None,
    options: SearchOptions | None = None,
    time_limit: float | None = None,
    verbose: bool = False,
) -> list[SearchRun]:
    """Runs one after another, one per seed, each from the best robot of the runs before it
    (the first from `start`, or its seed's random robot). A robot with many real solutions
    is a better start than a random one: a new seed takes other pairs in another order, and
    the records of m = 4 and 5 grew this way after a first run had levelled off."""
    if checkpoint_dir:
        os.makedirs(checkpoint_dir, exist_ok=True)
    report = _print_progress if verbose else None
    runs: list[SearchRun] = []
    best_real = -1
    best_p: list[float] | None = None if start is None else [float(v) for v in np.asarray(start, dtype=float)]
    for seed in seeds:
        ck = os.path.join(checkpoint_dir, f"m{m}_chain_seed{seed}.json") if checkpoint_dir else None
        run = search(
            m, budget, seed=seed, start=best_p, checkpoint=ck, options=options, progress=report, time_limit=time_limit
        )
        runs.append(run)
        if run.best_real >= best_real:
            # ties go to the newer robot: its real pairs have been pushed apart again
            best_real, best_p = run.best_real, run.best_p
    return runs
