"""The study folder: parameters, incremental Parquet parts, the consolidated table.

    DIR/study.json            what defines the study (seed, sizes, method, robots); checked on resume
    DIR/parts/part-*.parquet  rows of completed samples, one file per flush, each written whole
    DIR/results.parquet       every row of samples 0..N-1, sorted; rewritten at the end of a run

A part is written under a temporary name and renamed, so it is complete or absent: a run
that stops loses at most the samples not yet flushed, and a resume solves exactly the
samples that no part holds. Parts are read with the current SCHEMA: a column that a part
written by an earlier version lacks (the proof counts) reads as null.
"""

from __future__ import annotations

import json
import os
import uuid
from collections.abc import Mapping
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from ..io.output import writing
from .derived import COLUMNS, MAX_CABLES, PROOF_COLUMNS

STUDY_FORMAT = "dgpsolver-study"
STUDY_VERSION = 1

SCHEMA = pa.schema(
    [("sample", pa.int64()), ("cables", pa.string()), ("n", pa.int8()), ("complete", pa.bool_())]
    + [(k, pa.int32()) for k in PROOF_COLUMNS]  # absent from parts written before certificates: null
    + [(k, pa.int32()) for k in ("real", "admissible", "nonnegative", "feasible")]
    + [(f"feasible_{m}", pa.int32()) for m in range(1, MAX_CABLES + 1)]
    + [("feasible_groups", pa.string()), ("robot", pa.string())]
)
assert SCHEMA.names == COLUMNS


class StudyFolder:
    def __init__(self, path: str):
        self.path = os.fspath(path)
        self.parts = os.path.join(self.path, "parts")

    def open(self, definition: Mapping[str, Any]) -> None:
        """Create the folder, or check that an existing one holds the same study."""
        meta = os.path.join(self.path, "study.json")
        if os.path.exists(meta):
            stored = _read_definition(meta)
            if stored.get("format") != STUDY_FORMAT:
                raise ValueError(f"{meta}: not a dgpsolver study (format {stored.get('format')!r})")
            for key, value in definition.items():
                if stored.get(key) != _plain(value):
                    raise ValueError(
                        f"{meta}: the folder holds a study with {key} = {json.dumps(stored.get(key))},"
                        f" not {json.dumps(_plain(value))}; use another folder"
                    )
        else:
            if os.path.exists(self.path) and os.listdir(self.path):
                raise ValueError(f"{self.path}: the folder exists and is not a study folder")
            os.makedirs(self.parts, exist_ok=True)
            doc = {"format": STUDY_FORMAT, "version": STUDY_VERSION, **_plain(dict(definition))}
            _write_atomic(meta, json.dumps(doc, indent=1) + "\n")
        os.makedirs(self.parts, exist_ok=True)

    def part_files(self) -> list[str]:
        if not os.path.isdir(self.parts):
            return []
        return sorted(os.path.join(self.parts, f) for f in os.listdir(self.parts) if f.endswith(".parquet"))

    def done_samples(self) -> set[int]:
        done: set[int] = set()
        for f in self.part_files():
            done.update(pq.read_table(f, columns=["sample"]).column("sample").to_pylist())
        return done

    def forget_incomplete(self, samples: int | None = None, unproven: bool = False) -> list[int]:
        """Remove the rows of every sample (below `samples`) that has a derived robot with an
        incomplete group (with unproven=True: a group not proven complete, or rows written
        before certificates), so that the next run solves those samples again (for instance
        with a newer engine). Each part is rewritten whole under a temporary name, or removed
        when nothing is left of it; an interrupted call leaves samples removed or kept, never
        half. Returns the samples forgotten."""
        forgotten: set[int] = set()
        for f in self.part_files():
            table = pq.read_table(f, schema=SCHEMA)
            incomplete = pc.invert(table.column("complete"))
            if unproven:
                incomplete = pc.or_(incomplete, pc.invert(proven(table)))
            if samples is not None:
                incomplete = pc.and_(incomplete, pc.less(table.column("sample"), samples))
            bad = set(table.filter(incomplete).column("sample").to_pylist())
            if not bad:
                continue
            keep = table.filter(pc.invert(pc.is_in(table.column("sample"), pa.array(sorted(bad), pa.int64()))))
            if keep.num_rows:
                _write_table_atomic(keep, f)
            else:
                os.remove(f)
            forgotten |= bad
        return sorted(forgotten)

    def write_part(self, columns: Mapping[str, list[Any]]) -> None:
        table = pa.Table.from_pydict(dict(columns), schema=SCHEMA)
        first = min(columns["sample"])
        name = os.path.join(self.parts, f"part-{first:09d}-{uuid.uuid4().hex[:8]}.parquet")
        _write_table_atomic(table, name)

    def table(self, samples: int | None = None) -> pa.Table:
        """Every stored row (of samples 0..samples-1), sorted by sample then derived robot."""
        files = self.part_files()
        table = pa.concat_tables([pq.read_table(f, schema=SCHEMA) for f in files]) if files else SCHEMA.empty_table()
        if samples is not None:
            table = table.filter(pc.less(table.column("sample"), samples))
        table = table.sort_by([("sample", "ascending"), ("n", "ascending"), ("cables", "ascending")])
        # A sample is never stored twice by a run; keep the first copy should a user copy parts.
        keys = [f"{s}/{c}" for s, c in zip(table.column("sample").to_pylist(), table.column("cables").to_pylist())]
        _, first = np.unique(np.array(keys, dtype=object), return_index=True)
        if len(first) < len(keys):
            table = table.take(pa.array(np.sort(first)))
        return table

    def write_results(self, table: pa.Table) -> str:
        path = os.path.join(self.path, "results.parquet")
        _write_table_atomic(table, path)
        return path


def proven(table: pa.Table) -> pa.ChunkedArray:
    """Per row: every group of the derived robot proven complete (False where unknown)."""
    unproven = pc.add(table.column("groups_unproven"), table.column("groups_incomplete"))
    return pc.fill_null(pc.equal(unproven, 0), False)


def _read_definition(meta: str) -> dict[str, Any]:
    """study.json of a folder being resumed; a damaged one is a ValueError naming it."""
    damaged = "the study folder cannot be resumed; repair the file or use another folder"
    try:
        with open(meta, encoding="utf-8") as f:
            stored = json.load(f)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{meta}:{exc.lineno}: not valid JSON ({exc.msg}): {damaged}") from None
    except UnicodeDecodeError:
        raise ValueError(f"{meta}: not a text file (invalid UTF-8): {damaged}") from None
    except RecursionError:
        raise ValueError(f"{meta}: not valid JSON here (nested too deeply): {damaged}") from None
    except OSError as exc:
        raise ValueError(f"{meta}: cannot read: {exc.strerror or exc}") from None
    if not isinstance(stored, dict):
        raise ValueError(f"{meta}: not a dgpsolver study (a JSON {type(stored).__name__}, not an object)")
    return stored


def _plain(value: Any) -> Any:
    """JSON-comparable form (tuples as lists)."""
    return json.loads(json.dumps(value))


def _write_table_atomic(table: pa.Table, path: str) -> None:
    """Write a Parquet file under a temporary name and rename it: whole or absent (the
    temporary file is removed on any error or interruption)."""
    try:
        with writing(path):
            pq.write_table(table, path + ".tmp")
            os.replace(path + ".tmp", path)
    except BaseException:
        _remove(path + ".tmp")
        raise


def _write_atomic(path: str, text: str) -> None:
    try:
        with writing(path), open(path + ".tmp", "w", encoding="utf-8") as f:
            f.write(text)
        with writing(path):
            os.replace(path + ".tmp", path)
    except BaseException:
        _remove(path + ".tmp")
        raise


def _remove(path: str) -> None:
    try:
        os.remove(path)
    except OSError:
        pass
