"""A computed map: its table (one row per grid point), the summary line, the heat maps and
the output folder.

    DIR/map.parquet   one row per grid point, i along the first axis then j along the second
                      (columns: grid.py's docstring, and the two varied lengths by name)
    DIR/stable.png    the number of stable feasible equilibria (cells with an incomplete
                      group crossed)
    DIR/lowest.png    the taut cables of the lowest-potential feasible equilibrium
    DIR/margin.png    its smallest tension / |load|
    DIR/summary.txt   the summary line and the grid's definition
    DIR/map.json      the robot, the axes, seed, method and timings, to redo the map

The folder is written whole or not at all (io.output.staged_folder).
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..io.output import staged_folder
from ..robot import Robot
from .grid import Axis

MAP_FORMAT = "dgpsolver-map-1"
TEXT_COLUMNS = ("lowest_group", "incomplete_groups")
VALUE_COLUMNS = [
    "stable",
    "nonnegative",
    "lowest_group",
    "lowest_potential",
    "lowest_x",
    "lowest_y",
    "lowest_z",
    "tension_margin",
    "incomplete",
    "incomplete_groups",
    "proven",
]


@dataclass(frozen=True, eq=False)
class MapResult:
    """rows: one dict per grid point (i, j, the two lengths, VALUE_COLUMNS), i-major."""

    rows: tuple[dict[str, Any], ...]
    robot: Robot
    axes: tuple[Axis, Axis]
    seed: int
    method: str
    family_starts: bool
    seconds: float
    at: float | None = None  # over the position of G: the third coordinate

    @classmethod
    def from_rows(cls, rows: Sequence[dict[str, Any]], **kwargs: Any) -> MapResult:
        return cls(rows=tuple(rows), **kwargs)

    @property
    def by_position(self) -> bool:
        return not self.axes[0].is_length

    @property
    def columns(self) -> list[str]:
        if self.rows:
            return list(self.rows[0])
        return ["i", "j", self.axes[0].name, self.axes[1].name, *VALUE_COLUMNS]

    @property
    def shape(self) -> tuple[int, int]:
        return self.axes[0].count, self.axes[1].count

    def grid(self, column: str) -> np.ndarray:
        """The column as a (count of the first axis, count of the second) array; NaN for
        missing numbers, None for missing names."""
        numeric = column not in TEXT_COLUMNS
        out = np.full(self.shape, np.nan if numeric else None, dtype=float if numeric else object)
        for row in self.rows:
            value = row[column]
            out[row["i"], row["j"]] = (np.nan if value is None else value) if numeric else value
        return out

    def table(self) -> Any:
        """The rows as a pyarrow Table."""
        import pyarrow as pa

        types = {
            "i": pa.int32(),
            "j": pa.int32(),
            "stable": pa.int32(),
            "nonnegative": pa.int32(),
            "candidates": pa.int32(),
            "incomplete": pa.int32(),
            "lowest_group": pa.string(),
            "incomplete_groups": pa.string(),
            "proven": pa.bool_(),
            "assigned_lowest": pa.bool_(),
        }
        arrays = [pa.array([row[c] for row in self.rows], type=types.get(c, pa.float64())) for c in self.columns]
        return pa.Table.from_arrays(arrays, names=self.columns)

    @property
    def incomplete_points(self) -> int:
        return sum(1 for row in self.rows if row["incomplete"])

    @property
    def complete(self) -> bool:
        return self.incomplete_points == 0

    def summary(self) -> str:
        """One line: the grid, the range of counts, where the robot is ambiguous, where a
        group is incomplete, the taut sets met."""
        a, b = self.axes
        points = len(self.rows)
        rows = [row for row in self.rows if row["stable"] is not None]
        counts = np.array([row["stable"] for row in rows], dtype=int)
        several = int((counts >= 2).sum())
        sets = sorted({row["lowest_group"] for row in rows if row["lowest_group"]}, key=lambda s: (len(s), s))
        grid = f"{a.count} x {b.count} map of {a.name} {a.start:g}..{a.stop:g} by {b.name} {b.start:g}..{b.stop:g}"
        if self.by_position:
            third = ({"x", "y", "z"} - {a.name, b.name}).pop()
            held = len(rows)
            alone = sum(1 for row in rows if row["assigned_lowest"])
            text = (
                f"{grid} at {third} = {self.at:g}: G held stably at {held} of {points} points; at the most robust"
                f" candidate's lengths {_range(counts)} stable feasible equilibria, ambiguous (2 or more) at"
                f" {several}, G where wanted in the lowest-potential one at {alone};"
            )
        else:
            none = int((counts == 0).sum())
            text = (
                f"{grid}: {_range(counts)} stable feasible equilibria; ambiguous (2 or more) at {several} of"
                f" {points} points ({100 * several / max(points, 1):.1f} %), none at {none};"
            )
        text += f" lowest-potential taut cables {', '.join(sets) or 'none'};"
        incomplete = self.incomplete_points
        if incomplete:
            groups = sum(row["incomplete"] for row in self.rows)
            text += f" INCOMPLETE: {groups} group(s) at {incomplete} point(s);"
        else:
            text += " every group complete;"
        return text + f" {self.seconds:.1f} s"

    def write(self, folder: str) -> list[str]:
        """Write the output folder (see the module's docstring), all or nothing; returns the
        names of the files written."""
        import pyarrow.parquet as pq

        with staged_folder(folder) as staging:
            pq.write_table(self.table(), os.path.join(staging, "map.parquet"))
            pictures = write_heat_maps(self, staging)
            with open(os.path.join(staging, "summary.txt"), "w", encoding="utf-8") as f:
                f.write(self.summary() + "\n" + "".join(f"--vary {axis.spec()}\n" for axis in self.axes))
            with open(os.path.join(staging, "map.json"), "w", encoding="utf-8") as f:
                json.dump(self.definition(), f, indent=1)
                f.write("\n")
        return ["map.parquet", *pictures, "summary.txt", "map.json"]

    def definition(self) -> dict[str, Any]:
        return {
            "format": MAP_FORMAT,
            "robot": self.robot.to_dict(),
            "vary": [axis.spec() for axis in self.axes],
            "at": self.at,
            "seed": self.seed,
            "method": self.method,
            "family_starts": self.family_starts,
            "seconds": round(self.seconds, 3),
            "points": len(self.rows),
            "incomplete_points": self.incomplete_points,
        }


def _range(counts: np.ndarray) -> str:
    if not len(counts):
        return "no"
    low, high = int(counts.min()), int(counts.max())
    return f"{low}" if low == high else f"{low} to {high}"


def write_heat_maps(result: MapResult, folder: str) -> list[str]:
    """stable.png, lowest.png and margin.png in `folder` (and candidates.png over the position
    of G); the first axis across, the second up."""
    from ..plotting import _pyplot

    plt = _pyplot()
    from matplotlib.colors import BoundaryNorm, ListedColormap

    a, b = result.axes
    x, y = a.values, b.values

    def edges(v: np.ndarray) -> np.ndarray:
        mid = (v[1:] + v[:-1]) / 2
        return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])

    xe, ye = edges(x), edges(y)
    incomplete = result.grid("incomplete") > 0
    written = []

    def finish(fig: Any, ax: Any, name: str, title: str) -> None:
        if incomplete.any():
            ii, jj = np.nonzero(incomplete)
            ax.plot(x[ii], y[jj], "kx", ms=5, label="incomplete group")
            ax.legend(loc="upper right", fontsize=7)
        ax.set_xlabel(a.label)
        ax.set_ylabel(b.label)
        ax.set_title(title, fontsize=10)
        fig.tight_layout()
        fig.savefig(os.path.join(folder, name), dpi=100)
        plt.close(fig)
        written.append(name)

    def counts(column: str, name: str, label: str, title: str) -> None:
        values = result.grid(column)
        top = int(np.nanmax(values)) if np.isfinite(values).any() else 0
        fig, ax = plt.subplots(figsize=(7, 5.5))
        mesh = ax.pcolormesh(
            xe,
            ye,
            values.T,
            cmap=plt.get_cmap("viridis", top + 1),
            norm=BoundaryNorm(np.arange(-0.5, top + 1.5), top + 1),
        )
        fig.colorbar(mesh, ax=ax, ticks=range(top + 1), label=label)
        finish(fig, ax, name, title)

    if result.by_position:
        counts("candidates", "candidates.png", "length sets", "length sets holding G there, stable, all cables taut")
    counts(
        "stable",
        "stable.png",
        "stable feasible equilibria",
        "number of stable feasible equilibria (2 or more:"
        " ambiguous)" + ("\nat the most robust candidate's lengths (white: none)" if result.by_position else ""),
    )

    groups = result.grid("lowest_group")
    names = sorted({g for g in groups.ravel() if g}, key=lambda s: (len(s), s))
    codes = np.full(groups.shape, np.nan)
    for k, name in enumerate(names):
        codes[groups == name] = k
    fig, ax = plt.subplots(figsize=(7, 5.5))
    if names:
        palette = ListedColormap([plt.get_cmap("tab20")(k % 20) for k in range(len(names))])
        mesh = ax.pcolormesh(
            xe, ye, codes.T, cmap=palette, norm=BoundaryNorm(np.arange(-0.5, len(names) + 0.5), len(names))
        )
        bar = fig.colorbar(mesh, ax=ax, ticks=range(len(names)), label="taut cables")
        bar.ax.set_yticklabels(names)
    finish(fig, ax, "lowest.png", "taut cables of the lowest-potential feasible equilibrium (white: none)")

    fig, ax = plt.subplots(figsize=(7, 5.5))
    mesh = ax.pcolormesh(xe, ye, result.grid("tension_margin").T, cmap="magma")
    fig.colorbar(mesh, ax=ax, label="smallest taut tension / |load|")
    finish(fig, ax, "margin.png", "tension margin of the lowest-potential feasible equilibrium")
    return written
