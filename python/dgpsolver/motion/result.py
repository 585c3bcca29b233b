"""The result of `dgpsolver track`: TrackResult, its events, its JSON document and its
output folder (timeline.csv, events.csv, track.json; formats in io/schema.md)."""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any, TextIO

import numpy as np

from ..igp.problem import rotation_from_quaternion
from ..io.output import dumps, staged_folder
from ..robot import Robot

TRACK_FORMAT = "dgpsolver-track"
TRACK_VERSION = 1
EVENT_KINDS = ("start", "slack", "taut", "jump", "end", "lost")
# Rows converted to Python values at a time when the documents are written: a million rows
# are never a million Python dicts at once.
BLOCK = 10_000
# The first columns of timeline.csv; then tau_1..tau_n, taut, margin, event, other_stable, before_jump.
TIMELINE_HEADER = ["t", "x", "y", "z", "q0", "q1", "q2", "q3"]


@dataclass(frozen=True)
class Fold:
    """Where a jump left its branch and how it landed (user units; direction dimensionless)."""

    position: np.ndarray
    quaternion: np.ndarray
    direction: np.ndarray
    descent_position: np.ndarray
    descent_quaternion: np.ndarray
    landing_distance: float


@dataclass(frozen=True)
class Event:
    """t; kind in EVENT_KINDS; cable (0-based) for slack and taut; taut sets before and
    after (0-based); fold for a jump."""

    t: float
    kind: str
    cable: int | None
    description: str
    taut_before: tuple[int, ...] = ()
    taut_after: tuple[int, ...] = ()
    fold: Fold | None = None

    def label(self) -> str:
        """The event column of timeline.csv: the kind, and the cable (1-based) if any."""
        return self.kind if self.cable is None else f"{self.kind} {self.cable + 1}"


def _taut_text(cables: Any) -> str:
    return ",".join(str(int(i) + 1) for i in cables)


# The timeline's columns, one entry per row, as the engine returns them (`_core.track`).
_COLUMNS = ("t", "positions", "quaternions", "tensions", "taut", "margin", "other_stable", "sample", "event")


@dataclass(frozen=True)
class TrackResult:
    """One row per sample and per event, in time order (K rows).

    t (K,), positions (K, 3) of G, quaternions (K, 4) (q0 >= 0), tensions (K, n), taut (K, n)
    bool, margin (K,) smallest reduced-Hessian eigenvalue (dimensionless; NaN for a fully
    constrained pose), other_stable (K,) count of the other stable feasible equilibria (-1
    where not computed), sample (K,) sample index (-1 for an event row), event (K,) index into
    events (-1 for none); events; robot; trajectory source; stable_at_start; complete (False
    after a "lost" event).
    """

    t: np.ndarray
    positions: np.ndarray
    quaternions: np.ndarray
    tensions: np.ndarray
    taut: np.ndarray
    margin: np.ndarray
    other_stable: np.ndarray
    sample: np.ndarray
    event: np.ndarray
    events: list[Event]
    robot: Robot
    stable_at_start: int
    complete: bool
    source: str | None = None
    options: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def _from_core(
        cls, d: dict[str, Any], robot: Robot, source: str | None = None, options: dict[str, Any] | None = None
    ) -> TrackResult:
        """From the engine's timeline: its rows as columns (numpy arrays), its events as dicts."""
        return TrackResult(
            **{name: d[name] for name in _COLUMNS},
            events=[_event(e) for e in d["events"]],
            robot=robot,
            stable_at_start=int(d["stable_at_start"]),
            complete=bool(d["complete"]),
            source=source,
            options=dict(options or {}),
        )

    @property
    def samples(self) -> np.ndarray:
        """Row indices of the samples (not the events between them)."""
        return np.flatnonzero(self.sample >= 0)

    @property
    def lost(self) -> bool:
        return not self.complete

    def summary(self) -> str:
        kinds = [e.kind for e in self.events if e.kind not in ("start", "end")]
        counts = ", ".join(f"{kinds.count(k)} {k}" for k in ("slack", "taut", "jump") if kinds.count(k))
        tail = "" if self.complete else f"; stopped at t = {self.events[-1].t:.10g}: no feasible equilibrium to follow"
        return (
            f"{len(self.samples)} samples, {len(kinds)} event(s){' (' + counts + ')' if counts else ''},"
            f" final taut set {_taut_text(np.flatnonzero(self.taut[-1]))}{tail}"
        )

    # ---- documents ---------------------------------------------------------------

    def _rows(
        self,
    ) -> Iterator[
        tuple[
            float,
            int | None,
            list[float],
            list[float],
            list[float],
            list[int],
            float | None,
            int | None,
            int | None,
        ]
    ]:
        """Each row's values as Python numbers, as track.json gives them: t, sample, position,
        quaternion, tensions, taut (1-based), margin, event, other_stable (None for none)."""
        for a in range(0, len(self.t), BLOCK):
            b = a + BLOCK
            columns = zip(
                self.t[a:b].tolist(),
                self.sample[a:b].tolist(),
                self.positions[a:b].tolist(),
                self.quaternions[a:b].tolist(),
                self.tensions[a:b].tolist(),
                self.taut[a:b].tolist(),
                self.margin[a:b].tolist(),
                self.event[a:b].tolist(),
                self.other_stable[a:b].tolist(),
            )
            for t, sample, position, quaternion, tensions, taut, margin, event, others in columns:
                yield (
                    t,
                    sample if sample >= 0 else None,
                    position,
                    quaternion,
                    tensions,
                    [i + 1 for i, on in enumerate(taut) if on],
                    margin if math.isfinite(margin) else None,
                    event if event >= 0 else None,
                    others if others >= 0 else None,
                )

    def _header(self) -> dict[str, Any]:
        return {
            "format": TRACK_FORMAT,
            "version": TRACK_VERSION,
            "source": self.source,
            "robot": self.robot.to_dict(),
            "options": self.options,
            "complete": self.complete,
            "stable_at_start": self.stable_at_start,
        }

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of track.json (io/schema.md)."""
        keys = ("t", "sample", "position", "quaternion", "tensions", "taut", "margin", "event", "other_stable")
        return {
            **self._header(),
            "rows": [dict(zip(keys, row)) for row in self._rows()],
            "events": [_event_document(e) for e in self.events],
        }

    def to_json(self) -> str:
        out = io.StringIO()
        self.write_json(out)
        return out.getvalue()

    def write_json(self, out: TextIO) -> None:
        """to_json's text, dumps(to_dict()), written a row at a time."""
        marker = "\x00rows"  # no other string of the document holds a NUL
        before, _, after = dumps(
            {**self._header(), "rows": marker, "events": [_event_document(e) for e in self.events]}
        ).partition(json.dumps(marker))
        for name in ("t", "positions", "quaternions", "tensions"):
            if not np.all(np.isfinite(getattr(self, name))):  # as json.dumps(allow_nan=False) says
                raise ValueError(f"Out of range float values are not JSON compliant (track {name})")

        def listed(values: list[Any]) -> str:  # json.dumps of a list of numbers
            return "[" + ", ".join(map(repr, values)) + "]"

        def optional(value: Any) -> str:
            return "null" if value is None else repr(value)

        out.write(before)
        first = True
        for t, sample, position, quaternion, tensions, taut, margin, event, others in self._rows():
            out.write(
                f'{"[" if first else ","}\n  {{\n   "t": {t!r},\n   "sample": {optional(sample)},\n'
                f'   "position": {listed(position)},\n   "quaternion": {listed(quaternion)},\n'
                f'   "tensions": {listed(tensions)},\n   "taut": {listed(taut)},\n'
                f'   "margin": {optional(margin)},\n   "event": {optional(event)},\n'
                f'   "other_stable": {optional(others)}\n  }}'
            )
            first = False
        out.write("[]" if first else "\n ]")
        out.write(after)

    def timeline_csv(self) -> str:
        out = io.StringIO()
        self.write_timeline(out)
        return out.getvalue()

    def write_timeline(self, out: TextIO) -> None:
        """timeline.csv: a row per sample and per event, and before each jump a row for the
        pose where the branch ended (column before_jump 1; io/schema.md)."""
        n = self.robot.cables
        w = csv.writer(out, lineterminator="\n")
        w.writerow(
            TIMELINE_HEADER
            + [f"tau_{i + 1}" for i in range(n)]
            + ["taut", "margin", "event", "other_stable", "before_jump"]
        )

        def numbers(values: list[float]) -> list[str]:
            return [f"{v:.15g}" for v in values]

        for t, _, position, quaternion, tensions, taut, margin, event, others in self._rows():
            if event is not None and self.events[event].fold is not None:
                w.writerow(self._before_jump(self.events[event]))
            w.writerow(
                [repr(t)]
                + numbers(position)
                + numbers(quaternion)
                + numbers(tensions)
                + [
                    ",".join(map(str, taut)),
                    "" if margin is None else f"{margin:.15g}",
                    "" if event is None else self.events[event].label(),
                    "" if others is None else str(others),
                    "",
                ]
            )

    def _before_jump(self, jump: Event) -> list[str]:
        """The timeline row of the pose where a jump's branch ended (its fold): the tensions
        from the statics of that pose and the taut cables before the jump (blank where they
        do not balance the load), no margin (it vanishes at a fold)."""
        assert jump.fold is not None
        position, quaternion = jump.fold.position, jump.fold.quaternion
        tensions = fold_tensions(self.robot, position, quaternion, jump.taut_before)
        cells = [""] * self.robot.cables if tensions is None else [f"{v:.15g}" for v in tensions.tolist()]
        return (
            [repr(float(jump.t))]
            + [f"{v:.15g}" for v in position.tolist()]
            + [f"{v:.15g}" for v in quaternion.tolist()]
            + cells
            + [_taut_text(jump.taut_before), "", "", "", "1"]
        )

    def events_csv(self) -> str:
        out = io.StringIO()
        w = csv.writer(out, lineterminator="\n")
        w.writerow(["t", "kind", "cable", "taut_before", "taut_after", "description"])
        for e in self.events:
            w.writerow(
                [
                    repr(float(e.t)),
                    e.kind,
                    "" if e.cable is None else e.cable + 1,
                    _taut_text(e.taut_before),
                    _taut_text(e.taut_after),
                    e.description,
                ]
            )
        return out.getvalue()

    def event_table(self) -> list[str]:
        """The printed table of events."""
        header = ["t", "event", "taut before", "taut after", "description"]
        rows = [
            [f"{e.t:.10g}", e.label(), _taut_text(e.taut_before), _taut_text(e.taut_after), e.description]
            for e in self.events
        ]
        widths = [max([len(h)] + [len(r[c]) for r in rows]) for c, h in enumerate(header)]

        def line(cells: list[str]) -> str:
            return "  ".join(c.ljust(w) for c, w in zip(cells, widths)).rstrip()

        return [line(header)] + [line(r) for r in rows]

    def write(self, folder: str, plots: bool = False) -> None:
        """The output folder: timeline.csv, events.csv, track.json, written whole or not at all;
        with plots, the pictures too (timeline.png, track.gif, track.html)."""
        with staged_folder(os.fspath(folder)) as staging:
            with open(os.path.join(staging, "timeline.csv"), "w", encoding="utf-8") as f:
                self.write_timeline(f)
            with open(os.path.join(staging, "events.csv"), "w", encoding="utf-8") as f:
                f.write(self.events_csv())
            with open(os.path.join(staging, "track.json"), "w", encoding="utf-8") as f:
                self.write_json(f)
                f.write("\n")
            if plots:
                from ..plotting import animate, html_view, plot_timeline

                plot_timeline(self, os.path.join(staging, "timeline.png"))
                animate(self, os.path.join(staging, "track.gif"))
                html_view(self, os.path.join(staging, "track.html"))


def fold_tensions(
    robot: Robot, position: np.ndarray, quaternion: np.ndarray, taut: tuple[int, ...]
) -> np.ndarray | None:
    """(n,) the tensions that hold the platform at a pose with the cables `taut` (0-based)
    taut and the others slack (0), by least squares on the force and moment balance about G;
    None where they do not balance the load (a pose that is not an equilibrium of them)."""
    cables = list(taut)
    if not cables:
        return None
    rotation = rotation_from_quaternion(quaternion)
    arms = (robot.b[cables] - robot.g) @ rotation.T  # B_i - G in the fixed frame
    along = robot.a[cables] - (np.asarray(position) + arms)  # towards A_i
    units = along / np.linalg.norm(along, axis=1)[:, None]
    wrench = np.vstack([units.T, np.cross(arms, units).T])
    load = -np.concatenate([robot.load, np.zeros(3)])
    tau = np.linalg.lstsq(wrench, load, rcond=None)[0]
    scale = np.linalg.norm(robot.load) + float(np.abs(tau).sum())
    if not np.linalg.norm(wrench @ tau - load) <= 1e-8 * scale:
        return None
    full = np.zeros(robot.cables)
    full[cables] = tau
    return full


def _event(e: dict[str, Any]) -> Event:
    fold = None
    if e.get("fold"):
        f = e["fold"]
        fold = Fold(
            np.array(f["position"]),
            np.array(f["quaternion"]),
            np.array(f["direction"]),
            np.array(f["descent_position"]),
            np.array(f["descent_quaternion"]),
            float(f["landing_distance"]),
        )
    kind = str(e["kind"])
    return Event(
        float(e["t"]), kind, e["cable"], str(e["description"]), tuple(e["taut_before"]), tuple(e["taut_after"]), fold
    )


def _event_document(e: Event) -> dict[str, Any]:
    doc: dict[str, Any] = {
        "t": e.t,
        "kind": e.kind,
        "cable": None if e.cable is None else e.cable + 1,
        "taut_before": [i + 1 for i in e.taut_before],
        "taut_after": [i + 1 for i in e.taut_after],
        "description": e.description,
    }
    if e.fold is not None:
        f = e.fold
        doc["fold"] = {
            "position": f.position.tolist(),
            "quaternion": f.quaternion.tolist(),
            "direction": f.direction.tolist(),
            "descent_position": f.descent_position.tolist(),
            "descent_quaternion": f.descent_quaternion.tolist(),
            "landing_distance": f.landing_distance,
        }
    return doc


def from_json(text: str) -> dict[str, Any]:
    """track.json read back as a plain document."""
    doc: dict[str, Any] = json.loads(text)
    return doc
