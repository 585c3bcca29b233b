"""The linear programmes of a step, (2.38) and (2.39), solved by HiGHS (scipy's linprog)
within the box (2.35) and bounds that keep the robot of a reasonable size.
"""

from __future__ import annotations

import numpy as np

COORDINATE_BOUND = 5.0  # keeps the robot of a reasonable size (units of rho_1)
LENGTH_BOUNDS = (0.2, 5.0)


def parameter_bounds(m: int, p: np.ndarray, dp_max: float) -> list[tuple[float, float]]:
    """|dP_k| <= dp_max (2.35), intersected with bounds that keep the robot reasonable."""
    lo = np.full(len(p), -COORDINATE_BOUND)
    hi = np.full(len(p), COORDINATE_BOUND)
    lo[: m - 1], hi[: m - 1] = LENGTH_BOUNDS
    return [(max(-dp_max, lo[k] - p[k]), min(dp_max, hi[k] - p[k])) for k in range(len(p))]


def lp_step(objective: np.ndarray, keep_apart: np.ndarray, bounds: list[tuple[float, float]]) -> np.ndarray | None:
    """argmin objective . dP subject to keep_apart @ dP >= 0 and the bounds (HiGHS); None
    when infeasible or when no decrease is possible."""
    from scipy.optimize import linprog

    a_ub = -keep_apart if len(keep_apart) else None
    b_ub = np.zeros(len(keep_apart)) if len(keep_apart) else None
    res = linprog(objective, A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs")
    if res.status != 0 or not np.all(np.isfinite(res.x)):
        return None
    if objective @ res.x >= -1e-14 * (1.0 + np.abs(objective).sum()):
        return None
    return np.asarray(res.x)
