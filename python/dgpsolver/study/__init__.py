"""Design studies: the Monte-Carlo analysis of thesis section 5.2 at any scale.

    >>> from dgpsolver.study import run_study
    >>> result = run_study("study_out", samples=500, seed=1)   # all local cores; resumable
    >>> print(result.text())                                  # Tables 5.5 and 5.6 beside the thesis'
    >>> result.write_report()                                 # tables.txt, tables.csv, bar plots

Samples are random 6-cable robots (`HexagonSampler`, or your own sampler or list of robots);
every robot derived from a sample by keeping 2..6 of its cables is analysed from one solve
of the sample. `scheduler="tcp://host:8786"` runs the samples on a dask.distributed cluster.
The study folder's layout is in store.py, the table's columns in docs/study.md.
"""

import importlib
from typing import TYPE_CHECKING, Any, Optional

if TYPE_CHECKING:
    from .report import StudyResult

# Loaded on first use, so that `dgpsolver solve` does not pay for pyarrow.
_EXPORTS = {
    "COLUMNS": "derived",
    "DEFAULT_SIZES": "derived",
    "derived_robots": "derived",
    "solve_sample": "derived",
    "sub_robot": "derived",
    "THESIS_TABLE_5_5": "report",
    "THESIS_TABLE_5_6": "report",
    "Share": "report",
    "StudyResult": "report",
    "share_interval": "report",
    "ProgressBar": "run",
    "run_study": "run",
    "HexagonSampler": "sampling",
    "RobotSource": "sampling",
    "in_hexagon_support": "sampling",
    "robots_from_json": "sampling",
    "sample_rng": "sampling",
    "StudyFolder": "store",
}


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "COLUMNS",
    "DEFAULT_SIZES",
    "THESIS_TABLE_5_5",
    "THESIS_TABLE_5_6",
    "HexagonSampler",
    "ProgressBar",
    "RobotSource",
    "Share",
    "StudyFolder",
    "StudyResult",
    "derived_robots",
    "in_hexagon_support",
    "load_study",
    "robots_from_json",
    "run_study",
    "sample_rng",
    "share_interval",
    "solve_sample",
    "sub_robot",
]


def load_study(folder: str, samples: "int | None" = None) -> "StudyResult":
    """The result of the samples stored in a study folder (all, or the first `samples`),
    without solving anything; e.g. the 500-sample tables of a 10,000-sample run."""
    import json
    import os

    from .report import StudyResult
    from .store import StudyFolder

    store = StudyFolder(folder)
    meta = os.path.join(store.path, "study.json")
    try:
        with open(meta, encoding="utf-8") as f:
            sizes = tuple(json.load(f)["sizes"])
    except (OSError, ValueError, KeyError) as exc:
        raise ValueError(f"{meta}: not a readable study folder ({exc})") from None
    table = store.table(samples)
    done = table.column("sample").to_numpy()
    count = samples if samples is not None else (int(done.max()) + 1 if len(done) else 0)
    missing = sorted(set(range(count)) - set(done.tolist()))
    if missing:
        raise ValueError(f"{folder}: samples {_ranges(missing)} are not solved yet; run the study to complete them")
    return StudyResult(table=table, samples=count, sizes=sizes, folder=store.path)


def _ranges(values: list[int]) -> str:
    parts: list[str] = []
    start = values[0]
    following: list[Optional[int]] = [*values[1:], None]
    for prev, cur in zip(values, following):
        if cur is None or cur != prev + 1:
            parts.append(f"{start}" if start == prev else f"{start}-{prev}")
            if cur is not None:
                start = cur
    return ", ".join(parts[:5]) + (", ..." if len(parts) > 5 else "")
