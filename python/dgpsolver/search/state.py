"""The options of a search and its state: a run begins with new_state, and its state, a plain
dataclass, is the checkpoint file (save_state, load_state) from which a stopped run resumes.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict, dataclass, field

import numpy as np
import numpy.typing as npt

from ..io.output import writing
from .distances import real_separation
from .solutions import EXPECTED, real_mask, solution_vectors
from .starts import PARALLEL_HEIGHT, near_parallel_start, random_start


@dataclass
class SearchOptions:
    """Auxiliary parameters of section 4.3.2.1. dp_max: initial bound on each parameter
    change, adapted between dp_min and dp_grow_to; eps: S_h below which a pair counts as
    merging; d_min_fraction: D_min as a fraction of the mean distance between real solutions;
    separate_steps: most steps of (2.39) pushing a new real pair apart; a pair whose S_h
    falls by less than 20% in stall_iterations has D_min relaxed, twice, then is given up; a
    real pair with D_rs below max(crowded, D_min / 10) is pushed apart before anything else;
    when every pair has been given up they are all retried, skip_resets times; trust: largest
    predicted move of a solution in one step, relative to its size; patience: a start stops
    when its best count has not grown for this many iterations (0: never). The longest wait
    before a new best in our runs was 1,100 iterations; one m = 4 start spent its last 29,000
    cycling between two pairs. pair_pool: a new pair is drawn (with the run's seed) among this
    many pairs of shortest S_h, and kept until it is given up or made real; 1 is the thesis'
    rule, the shortest pair at every iteration, under which runs from the same start robot
    differ only by the seeds of their full solves and end alike. sacrifices: when every
    complex pair has been given up (a plateau: none can be made real without losing real
    ones), or when the real count has not changed for `plateau` iterations (two pairs of
    huge solutions may take turns for ever, each resetting the other's stall count), the
    closest real pair is brought together until it merges into a complex pair, and the
    search goes on from there, at most this many times per start (0: the thesis' algorithm,
    which stops there). parallel_samples: a start without a given robot is the best of this
    many robots near the degenerate parallel-cable robot (near_parallel_start) instead of a
    robot of section 5.2 (0); parallel_height: the range of their platform anchors' spread
    out of plane (near_parallel_robot)."""

    dp_max: float = 0.01
    dp_min: float = 1e-6
    dp_grow_to: float = 0.05
    eps: float = math.exp(-4)
    d_min_fraction: float = 1.0 / 6.0
    trust: float = 0.3
    separate_steps: int = 5
    skip_after: int = 12
    stall_iterations: int = 30
    crowded: float = 1e-4
    skip_resets: int = 5
    fallback_method: str = "parameter"
    patience: int = 3000
    pair_pool: int = 1
    sacrifices: int = 0
    plateau: int = 300
    parallel_samples: int = 0
    parallel_height: tuple[float, float] = PARALLEL_HEIGHT


@dataclass
class SearchState:
    """Everything a run needs to continue: written to the checkpoint file."""

    m: int
    seed: int
    p: list[float]
    z_re: list[list[float]]
    z_im: list[list[float]]
    iteration: int = 0
    history: list[int] = field(default_factory=list)
    best_real: int = 0
    best_p: list[float] = field(default_factory=list)
    best_iteration: int = 0  # when best_real was reached
    best_separation: float = 0.0  # D of the closest real pair at best_p
    dp_max: float = 0.01
    trust: float = 0.05
    d_min: float = 0.0
    pair_failures: int = 0
    skipped: list[list[float]] = field(default_factory=list)  # centres Re(X_h) of given-up pairs
    separating: list[int] | None = None
    separate_left: int = 0
    separate_target: float = 0.0
    unseparable: list[list[int]] = field(default_factory=list)
    skip_resets: int = 0
    fallbacks: int = 0
    newton_steps: int = 0
    rejected: int = 0
    reasons: dict[str, int] = field(default_factory=dict)  # rejected steps by cause
    smooth: bool = False
    pair_centre: list[float] | None = None  # Re X_h of the pair, to know it after a full solve
    relaxed: int = 0  # D_min relaxations on the current pair
    pair_since: int = 0  # iteration and S_h when progress on the pair was last checked
    pair_s_since: float = 0.0
    pair_key: list[int] | None = None  # the pair being worked on (indices), and its S_h
    pair_s: float | None = None
    sacrificing: list[int] | None = None  # the real pair being merged, and the tally
    sacrifices: int = 0
    sacrifice_failures: int = 0
    unmergeable: list[list[int]] = field(default_factory=list)
    level_since: int = 0  # iteration when the real count last changed
    done: bool = False
    note: str = ""

    @property
    def z(self) -> np.ndarray:
        return np.asarray(np.array(self.z_re) + 1j * np.array(self.z_im))

    def set_z(self, z: np.ndarray) -> None:
        self.z_re, self.z_im = z.real.tolist(), z.imag.tolist()


def new_state(m: int, seed: int, p: npt.ArrayLike | None = None, options: SearchOptions | None = None) -> SearchState:
    """A search from reduced parameters p (default: a random robot drawn with `seed`)."""
    opts = options or SearchOptions()
    if m not in EXPECTED:
        raise ValueError(f"{m} cables: the search handles 2 to 6")
    rng = np.random.default_rng(seed)
    if p is None and opts.parallel_samples:
        low, high = opts.parallel_height
        start, z = near_parallel_start(m, rng, opts.parallel_samples, (low, high))
        return _state_at(m, seed, start, z, opts)
    for attempt in range(20):
        # a random start is drawn again; a given one (often nearly singular: the best robot of
        # an earlier run) is solved again with other engine seeds
        start = np.asarray(p, dtype=float) if p is not None else random_start(m, rng)
        z, complete = solution_vectors(m, start, seed=seed + (attempt if p is not None else 0))
        if complete or (p is not None and attempt >= 4):
            break
    if not complete:
        raise ValueError("the start robot's solution set is incomplete: choose another start")
    return _state_at(m, seed, start, z, opts)


def _state_at(m: int, seed: int, start: np.ndarray, z: np.ndarray, opts: SearchOptions) -> SearchState:
    mask = real_mask(z)
    real = int(mask.sum())
    state = SearchState(
        m=m,
        seed=seed,
        p=start.tolist(),
        z_re=[],
        z_im=[],
        history=[real],
        best_real=real,
        best_p=start.tolist(),
        dp_max=opts.dp_max,
    )
    state.set_z(z)
    state.best_separation = real_separation(z, mask)
    return state


def save_state(state: SearchState, path: str) -> None:
    """Write the checkpoint atomically, so a run stopped at any moment resumes."""
    tmp = f"{path}.tmp"
    try:
        with writing(path):
            with open(tmp, "w", encoding="utf-8") as f:
                json.dump(asdict(state), f)
            os.replace(tmp, path)
    except BaseException:  # an error or an interruption: the previous checkpoint stays, alone
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def load_state(path: str) -> SearchState:
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
        if "best_iteration" not in data and data.get("history"):
            # a checkpoint from before the stop rule: when its best was first reached
            data["best_iteration"] = data["history"].index(max(data["history"]))
        return SearchState(**data)
    except (OSError, json.JSONDecodeError, TypeError) as exc:
        raise ValueError(f"{path}: not a search checkpoint ({exc})") from None
