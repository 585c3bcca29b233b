"""What `dgpsolver search -o DIR` writes of its best robot: the robot as DGP-Solver's
RobotConfig.txt, its real solutions, and the real count of every run against the iteration.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from ..taut import solve_taut
from .reduced import thesis_frame
from .run import SearchRun
from .solutions import EXPECTED


def config_text(m: int, p: npt.ArrayLike, comment: str = "") -> str:
    """The robot of p as DGP-Solver's RobotConfig.txt, in the frame of section 3.1."""
    r = thesis_frame(m, p)

    def pts(a: np.ndarray) -> str:
        return "; ".join(", ".join(f"{v:.12g}" for v in row) for row in a)

    lines = [f"# {line}" for line in comment.splitlines()]
    lines += [
        "# B is given relative to the load point G, so G is the platform-frame origin; z is along the load.",
        f"Coordinates Points A: {pts(r.a)}",
        f"Coordinates Points B: {pts(r.b)}",
        "Coordinates Point G: 0, 0, 0",
        f"Load: {pts(r.load[None, :])}",
        f"Cable Lengths: {', '.join(f'{v:.12g}' for v in r.lengths)}",
        f"Cable Groups: {m}",
        "NCPUs:",
        "Method Type: 1",
        "NSolMiss: 1",
        "CONFIG",
        "END",
    ]
    return "\n".join(lines) + "\n"


def real_table(m: int, p: npt.ArrayLike, seed: int = 7) -> str:
    """The real solutions of the robot of p (frame of section 3.1): G, Rodrigues parameters,
    tensions, with as many decimals (6 at least) as it takes for no two rows to read alike."""
    result = solve_taut(thesis_frame(m, p), seed=seed)
    real = result.solutions.real()
    header = ["conf", "x", "y", "z", "e1", "e2", "e3"] + [f"tau{i + 1}" for i in range(m)]
    values = [[*real.position[k], *real.rodrigues[k], *real.tensions[k]] for k in range(len(real))]
    for decimals in range(6, 16):
        cells = [[f"{v:.{decimals}f}" for v in row] for row in values]
        if len({tuple(c) for c in cells}) == len(cells):
            break
    rows = [[str(k + 1), *c] for k, c in enumerate(cells)] if values else []
    widths = [max([len(h)] + [len(r[c]) for r in rows]) for c, h in enumerate(header)]
    proven = f"{result.verdict}, {int(np.sum(real.real_certified))} proven real"
    lines = [f"real solutions: {len(real)} of {result.found} ({result.expected} expected; {proven})"]
    lines += ["  ".join(c.rjust(w) for c, w in zip(row, widths)) for row in [header] + rows]
    return "\n".join(lines) + "\n"


def plot_history(runs: Sequence[SearchRun], path: str) -> None:
    """The number of real solutions against the iteration, one line per run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for r in runs:
        ax.step(range(len(r.history)), r.history, where="post", label=f"seed {r.seed}")
    ax.set_xlabel("iteration")
    ax.set_ylabel("real solutions")
    m = runs[0].m if runs else 0
    ax.set_title(f"{m} cables: real solutions of {EXPECTED.get(m, '?')}")
    ax.grid(True, alpha=0.3)
    if len(runs) <= 10:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
