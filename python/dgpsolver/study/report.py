"""Tables 5.5 and 5.6 of the thesis from a study's rows, with confidence intervals, and the
thesis' own figures side by side.

Table 5.5, for the n-cable robots: the feasible equilibria (admissible, nonnegative tensions,
stable) summed over the robots, and how many have m = 1..n taut cables, as a share of all
feasible equilibria. Table 5.6: the share of n-cable robots with 1, 2 or more than 2 feasible
equilibria (and, ours only, with none: a robot always has at least its lowest equilibrium,
so a nonzero count points at missed solutions).

Confidence intervals (95 %). The independent draws are the samples, not the robots or the
equilibria: the derived robots of one sample share cables, and the equilibria of one robot
are counted together. Each share p = sum_i X_i / sum_i Y_i sums per-sample counts X_i, Y_i;
its variance is the ratio estimator's, var = n/(n-1) sum_i (X_i - p Y_i)^2 / (sum_i Y_i)^2,
and the interval is Wilson's score interval with the effective size N / deff, where
deff = max(1, var / (p (1 - p) / N)) is the design effect (N = sum_i Y_i). Wilson's interval
stays inside [0, 1] and is not empty when p is 0 or 1.

Against the thesis. Its figures are themselves estimates from 500 samples, so beside "in CI"
(the thesis' share lies in our interval, which narrows as our study grows) each share gets
the z-score of the difference, z = (p - p_thesis) / sqrt(se^2 + se_thesis^2): se is our
standard error (the half-width of our interval over 1.96) and se_thesis = se sqrt(n / 500)
the error of the same estimator on the thesis' 500 samples. |z| <= 1.96: the two agree
within their sampling errors (a two-sided test at 5 %).
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from ..io.output import writing

Z95 = 1.959963984540054
THESIS_SAMPLES = 500

# Thesis Tables 5.5 and 5.6 (500 samples): per n, the counts as printed. Table 5.6 prints
# 4000 samples for n = 5 and divides by it, but 500 x C(6, 5) = 3000 and its counts add up to
# 3000; the comparison uses 3000 and shows the printed percentages too.
THESIS_TABLE_5_5: dict[int, dict[str, Any]] = {
    2: {"samples": 7500, "feasible": 7500, "active": {1: 785, 2: 6715}},
    3: {"samples": 10000, "feasible": 12048, "active": {1: 70, 2: 2424, 3: 9554}},
    4: {"samples": 7500, "feasible": 12006, "active": {1: 0, 2: 109, 3: 6987, 4: 4910}},
    5: {"samples": 3000, "feasible": 5912, "active": {1: 0, 2: 3, 3: 2362, 4: 2626, 5: 921}},
    6: {"samples": 500, "feasible": 1114, "active": {1: 0, 2: 0, 3: 380, 4: 420, 5: 312, 6: 2}},
}
THESIS_TABLE_5_5_PRINTED_PERCENT = {
    2: {1: 10.46, 2: 89.53},
    3: {1: 0.58, 2: 20.11, 3: 79.29},
    4: {1: 0.0, 2: 0.90, 3: 58.19, 4: 40.89},
    5: {1: 0.0, 2: 0.05, 3: 39.95, 4: 44.41, 5: 15.57},
    6: {1: 0.0, 2: 0.0, 3: 34.11, 4: 37.70, 5: 28.00, 6: 0.17},
}
THESIS_TABLE_5_6: dict[int, dict[str, Any]] = {
    2: {"samples": 7500, "printed_samples": 7500, "cases": {"1": 7500, "2": 0, ">2": 0}},
    3: {"samples": 10000, "printed_samples": 10000, "cases": {"1": 8320, "2": 1299, ">2": 381}},
    4: {"samples": 7500, "printed_samples": 7500, "cases": {"1": 3941, "2": 2754, ">2": 805}},
    5: {"samples": 3000, "printed_samples": 4000, "cases": {"1": 988, "2": 1276, ">2": 736}},
    6: {"samples": 500, "printed_samples": 500, "cases": {"1": 113, "2": 213, ">2": 174}},
}
THESIS_TABLE_5_6_PRINTED_PERCENT = {
    2: {"1": 100.0, "2": 0.0, ">2": 0.0},
    3: {"1": 83.20, "2": 12.99, ">2": 3.81},
    4: {"1": 52.54, "2": 36.72, ">2": 10.73},
    5: {"1": 24.70, "2": 31.90, ">2": 18.40},
    6: {"1": 22.60, "2": 42.60, ">2": 34.80},
}
CASES = ("0", "1", "2", ">2")


def share_interval(x: np.ndarray, y: np.ndarray, z: float = Z95) -> tuple[float, float, float]:
    """The share p = sum x / sum y of per-sample counts, and its confidence interval."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    total = y.sum()
    if total == 0:
        return math.nan, math.nan, math.nan
    p = x.sum() / total
    n = len(x)
    var = n / (n - 1) * np.sum((x - p * y) ** 2) / total**2 if n > 1 else 0.0
    binomial = p * (1 - p) / total
    deff = max(1.0, var / binomial) if binomial > 0 else 1.0
    m = total / deff
    centre = (p + z * z / (2 * m)) / (1 + z * z / m)
    half = z / (1 + z * z / m) * math.sqrt(p * (1 - p) / m + z * z / (4 * m * m))
    return p, max(0.0, centre - half), min(1.0, centre + half)


@dataclass(frozen=True)
class Share:
    count: int
    total: int
    percent: float
    low: float
    high: float
    thesis_count: int | None = None
    thesis_total: int | None = None
    thesis_printed: float | None = None
    samples: int = THESIS_SAMPLES

    @property
    def thesis_percent(self) -> float | None:
        if self.thesis_count is None or not self.thesis_total:
            return None
        return 100.0 * self.thesis_count / self.thesis_total

    @property
    def thesis_in_interval(self) -> bool | None:
        t = self.thesis_percent
        return None if t is None else bool(self.low - 5e-3 <= t <= self.high + 5e-3)

    @property
    def thesis_z(self) -> float | None:
        """z-score of our share against the thesis' (both with their sampling errors)."""
        t = self.thesis_percent
        if t is None or math.isnan(self.percent):
            return None
        se = (self.high - self.low) / (2 * Z95)
        se_both = se * math.sqrt(1.0 + self.samples / THESIS_SAMPLES)
        difference = self.percent - t
        if se_both == 0.0:
            return 0.0 if abs(difference) < 5e-3 else math.copysign(math.inf, difference)
        return difference / se_both


@dataclass(frozen=True, eq=False)
class StudyResult:
    """The rows of a study (a pyarrow Table, columns in docs/study.md) and its tables."""

    table: pa.Table
    samples: int
    sizes: tuple[int, ...]
    folder: str | None = None

    def column(self, name: str) -> np.ndarray:
        return np.asarray(self.table.column(name).to_numpy())

    @property
    def incomplete(self) -> int:
        """Number of derived robots for which some group's solution set was not found whole."""
        return int(np.sum(~self.column("complete")))

    def _proof_column(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """A proof-count column as (values, known): 0 and False in rows written before
        certificates (or in a table without the column)."""
        if name not in self.table.column_names:
            return np.zeros(self.table.num_rows, np.int64), np.zeros(self.table.num_rows, bool)
        column = self.table.column(name)
        known = np.asarray(pc.is_valid(column).to_numpy(zero_copy_only=False), dtype=bool)
        values = np.asarray(pc.fill_null(column, 0).to_numpy(), dtype=np.int64)
        return values, known

    def proven_rows(self) -> np.ndarray:
        """Per row: every group of the derived robot proven complete (False where unknown)."""
        unproven, known = self._proof_column("groups_unproven")
        incomplete, _ = self._proof_column("groups_incomplete")
        return np.asarray(known & (unproven == 0) & (incomplete == 0), dtype=bool)

    @property
    def not_proven(self) -> int:
        """Number of derived robots with a group not proven complete (rows written before
        certificates included: not known to be proven)."""
        return int(np.sum(~self.proven_rows()))

    def not_proven_samples(self) -> list[int]:
        """The samples with a derived robot that has a group not proven complete."""
        return sorted({int(i) for i in self.column("sample")[~self.proven_rows()]})

    def proof_table(self) -> dict[int, dict[str, int]]:
        """Per n: robots, and their groups of two or more taut cables by verdict (a group is
        counted once per n-cable robot that contains it); "unknown": the groups of robots
        whose rows were written before certificates."""
        out: dict[int, dict[str, int]] = {}
        n_col = self.column("n")
        columns = {k: self._proof_column(f"groups_{k}") for k in ("proven", "unproven", "incomplete")}
        known = columns["proven"][1]
        proven = self.proven_rows()
        groups_of = 2 ** n_col.astype(np.int64) - 1 - n_col.astype(np.int64)  # sizes 2..n of n cables
        for n in self.sizes:
            mask = n_col == n
            if not mask.any():
                continue
            out[n] = {
                "robots": int(mask.sum()),
                "proven complete": int(columns["proven"][0][mask].sum()),
                "complete, not proven": int(columns["unproven"][0][mask].sum()),
                "incomplete": int(columns["incomplete"][0][mask].sum()),
                "unknown": int(groups_of[mask & ~known].sum()),
                "robots proven": int(np.sum(proven[mask])),
            }
        return out

    def _per_sample(self, values: np.ndarray, mask: np.ndarray) -> np.ndarray:
        """Sum of values over the rows in mask, per sample (0..samples-1)."""
        return np.bincount(self.column("sample")[mask], weights=values[mask], minlength=self.samples)

    def table_5_5(self) -> dict[int, dict[str, Any]]:
        """Per n: robots, feasible equilibria, and the Share with m taut cables for m = 1..n."""
        out: dict[int, dict[str, Any]] = {}
        n_col, feasible = self.column("n"), self.column("feasible").astype(float)
        for n in self.sizes:
            mask = n_col == n
            if not mask.any():
                continue
            thesis = THESIS_TABLE_5_5.get(n)
            y = self._per_sample(feasible, mask)
            active = {}
            for m in range(1, n + 1):
                x = self._per_sample(self.column(f"feasible_{m}").astype(float), mask)
                p, lo, hi = share_interval(x, y)
                active[m] = Share(
                    int(x.sum()),
                    int(y.sum()),
                    100 * p,
                    100 * lo,
                    100 * hi,
                    thesis["active"].get(m) if thesis else None,
                    thesis["feasible"] if thesis else None,
                    THESIS_TABLE_5_5_PRINTED_PERCENT[n].get(m) if thesis else None,
                    self.samples,
                )
            out[n] = {
                "robots": int(mask.sum()),
                "feasible": int(y.sum()),
                "active": active,
                "thesis": thesis,
                "incomplete": int(np.sum(mask & ~self.column("complete"))),
            }
        return out

    def table_5_6(self) -> dict[int, dict[str, Any]]:
        """Per n: robots and the Share of robots with 0, 1, 2, more than 2 feasible equilibria."""
        out: dict[int, dict[str, Any]] = {}
        n_col, feasible = self.column("n"), self.column("feasible")
        for n in self.sizes:
            mask = n_col == n
            if not mask.any():
                continue
            thesis = THESIS_TABLE_5_6.get(n)
            y = self._per_sample(np.ones(len(n_col)), mask)
            cases = {}
            for case in CASES:
                hit = feasible > 2 if case == ">2" else feasible == int(case)
                x = self._per_sample(hit.astype(float), mask)
                p, lo, hi = share_interval(x, y)
                in_thesis = thesis is not None and case in thesis["cases"]
                cases[case] = Share(
                    int(x.sum()),
                    int(y.sum()),
                    100 * p,
                    100 * lo,
                    100 * hi,
                    thesis["cases"][case] if thesis is not None and in_thesis else None,
                    thesis["samples"] if thesis is not None and in_thesis else None,
                    THESIS_TABLE_5_6_PRINTED_PERCENT[n][case] if in_thesis else None,
                    self.samples,
                )
            out[n] = {"robots": int(mask.sum()), "cases": cases, "thesis": thesis}
        return out

    # ---- text, CSV, plots ------------------------------------------------------------

    def text(self) -> str:
        lines = [
            f"Design study: {self.samples} samples, derived robots with {', '.join(map(str, self.sizes))}"
            f" cables; shares with 95 % confidence intervals; 'in CI': the thesis' share lies in ours;"
            " z: the difference over both studies' sampling errors (|z| <= 1.96: they agree)."
        ]
        if self.incomplete:
            lines.append(
                f"{self.incomplete} derived robot(s) have a group whose solution set was not found whole"
                " (column complete); they are counted with the solutions found."
            )
        if self.not_proven:
            lines.append(f"{self.not_proven} derived robot(s) have a group not proven complete (columns groups_*).")
        lines += ["", "Table 5.5: feasible equilibria by number of taut cables"]
        for n, t in self.table_5_5().items():
            thesis = t["thesis"]
            lines.append(
                f"  {n}-{n} CDPRs: {t['robots']} robots, {t['feasible']} feasible equilibria"
                + (f"  (thesis: {thesis['samples']} robots, {thesis['feasible']})" if thesis else "")
            )
            for m, s in t["active"].items():
                lines.append(_share_line(f"{m} taut cable{'s' if m > 1 else ''}", s))
        lines += ["", "Table 5.6: robots by number of feasible equilibria"]
        for n, t in self.table_5_6().items():
            thesis = t["thesis"]
            note = ""
            if thesis and thesis["printed_samples"] != thesis["samples"]:
                note = (
                    f"; the thesis prints {thesis['printed_samples']} samples and divides by it, but"
                    f" {thesis['samples']} robots are derived and its counts add up to {thesis['samples']}"
                )
            lines.append(
                f"  {n}-{n} CDPRs: {t['robots']} robots" + (f"  (thesis: {thesis['samples']}{note})" if thesis else "")
            )
            for case, s in t["cases"].items():
                label = {
                    "0": "no feasible equilibrium",
                    "1": "1 feasible",
                    "2": "2 feasible",
                    ">2": "more than 2 feasible",
                }[case]
                lines.append(_share_line(label, s))
        lines += [
            "",
            "Proof of completeness: the groups of 2 or more taut cables of each robot (proven complete:"
            " every solution certified, as many as the generic count; one taut cable is closed form)",
        ]
        for n, t in self.proof_table().items():
            unknown = f", {t['unknown']} unknown (rows written before certificates)" if t["unknown"] else ""
            lines.append(
                f"  {n}-{n} CDPRs: {t['robots']} robots, {t['robots proven']} with every group proven"
                f" complete; groups: {t['proven complete']} proven complete, {t['complete, not proven']}"
                f" complete but not proven, {t['incomplete']} incomplete{unknown}"
            )
        return "\n".join(lines)

    def rows(self) -> list[dict[str, Any]]:
        """Both tables in long form (the CSV rows)."""
        out = []
        for table, data, key in (("5.5", self.table_5_5(), "active"), ("5.6", self.table_5_6(), "cases")):
            for n, t in data.items():
                for row, s in t[key].items():
                    out.append(
                        {
                            "table": table,
                            "n": n,
                            "row": f"{row} taut" if table == "5.5" else f"{row} feasible",
                            "count": s.count,
                            "total": s.total,
                            "percent": round(s.percent, 4),
                            "ci_low": round(s.low, 4),
                            "ci_high": round(s.high, 4),
                            "thesis_count": s.thesis_count,
                            "thesis_total": s.thesis_total,
                            "thesis_percent": None if s.thesis_percent is None else round(s.thesis_percent, 4),
                            "thesis_printed_percent": s.thesis_printed,
                            "thesis_in_ci": s.thesis_in_interval,
                            "thesis_z": None if s.thesis_z is None else round(s.thesis_z, 3),
                        }
                    )
        blank = {
            k: None
            for k in (
                "ci_low",
                "ci_high",
                "thesis_count",
                "thesis_total",
                "thesis_percent",
                "thesis_printed_percent",
                "thesis_in_ci",
                "thesis_z",
            )
        }
        for n, t in self.proof_table().items():
            total = sum(t[k] for k in ("proven complete", "complete, not proven", "incomplete", "unknown"))
            for row in ("proven complete", "complete, not proven", "incomplete", "unknown"):
                out.append(
                    {
                        "table": "proof",
                        "n": n,
                        "row": f"groups {row}",
                        "count": t[row],
                        "total": total,
                        "percent": round(100.0 * t[row] / total, 4) if total else None,
                        **blank,
                    }
                )
        return out

    def write_report(self, folder: str | None = None, plots: bool = True) -> list[str]:
        """tables.txt, tables.csv and (plots) table_5_5.png, table_5_6.png in `folder`
        (default the study folder); returns the paths written."""
        folder = folder or self.folder
        if folder is None:
            raise ValueError("no folder to write the report to")
        os.makedirs(folder, exist_ok=True)
        paths = [os.path.join(folder, "tables.txt"), os.path.join(folder, "tables.csv")]
        with writing(paths[0]), open(paths[0], "w", encoding="utf-8") as f:
            f.write(self.text() + "\n")
        rows = self.rows()
        with writing(paths[1]), open(paths[1], "w", encoding="utf-8", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]) if rows else ["table"])
            writer.writeheader()
            writer.writerows(rows)
        if plots:
            paths += self.plot(folder)
        return paths

    def plot(self, folder: str) -> list[str]:
        """Bar plots of both tables, ours with confidence intervals beside the thesis'."""
        from ..plotting import _pyplot

        plt = _pyplot()
        paths = []
        for name, data, key, title in (
            ("table_5_5.png", self.table_5_5(), "active", "feasible equilibria by number of taut cables (%)"),
            ("table_5_6.png", self.table_5_6(), "cases", "robots by number of feasible equilibria (%)"),
        ):
            if not data:
                continue
            fig, axes = plt.subplots(1, len(data), figsize=(3.2 * len(data), 3.2), squeeze=False, sharey=True)
            for ax, (n, t) in zip(axes[0], data.items()):
                labels = list(t[key])
                shares: Sequence[Share] = list(t[key].values())
                pos = np.arange(len(labels))
                ours = [s.percent for s in shares]
                err = [[max(0.0, s.percent - s.low) for s in shares], [max(0.0, s.high - s.percent) for s in shares]]
                ax.bar(pos - 0.2, ours, 0.4, yerr=err, capsize=2, label="this study", color="#3b6ea5")
                thesis = [s.thesis_percent if s.thesis_percent is not None else 0.0 for s in shares]
                ax.bar(pos + 0.2, thesis, 0.4, label="thesis", color="#d08c2c")
                ax.set_xticks(pos, labels)
                ax.set_title(f"{n}-{n} CDPRs ({t['robots']} robots)", fontsize=9)
                ax.set_xlabel("taut cables" if key == "active" else "feasible equilibria", fontsize=8)
            axes[0][0].set_ylim(0, 100)
            axes[0][0].legend(fontsize=7)
            fig.suptitle(f"{title}, {self.samples} samples", fontsize=10)
            fig.tight_layout()
            path = os.path.join(folder, name)
            with writing(path):
                fig.savefig(path, dpi=110)
            plt.close(fig)
            paths.append(path)
        return paths


def _share_line(label: str, s: Share) -> str:
    ours = f"{s.count:>7} ({s.percent:6.2f} %) [{s.low:6.2f}, {s.high:6.2f}]"
    if s.thesis_count is None:
        return f"    {label:<24}{ours}"
    printed = (
        ""
        if s.thesis_printed is None or s.thesis_percent is None or abs(s.thesis_printed - s.thesis_percent) < 0.015
        else f", printed {s.thesis_printed:.2f} %"
    )
    verdict = "in CI" if s.thesis_in_interval else "outside CI"
    z = s.thesis_z
    return (
        f"    {label:<24}{ours}   thesis {s.thesis_count:>6} ({s.thesis_percent:6.2f} %{printed})"
        f"  {verdict:<10}  z {z:+5.1f}"
    )
