"""The engine's local tools at reduced parameters p: the sensitivities dz/dP of every
solution, Newton's method from given points, and the split of a merged pair into two real
solutions.
"""

from __future__ import annotations

import numpy as np

from .. import _core


def sensitivities(m: int, p: np.ndarray, z: np.ndarray) -> np.ndarray:
    """dz/dP at every solution: (k, 7 + m, len(p))."""
    return np.asarray(_core.realsearch_sensitivities(m, p, z))


def newton(m: int, p: np.ndarray, z: np.ndarray) -> dict[str, np.ndarray]:
    return dict(_core.realsearch_newton(m, p, z))


def split_pair(m: int, p: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Up to two distinct real solutions near an (almost) merged complex pair (j, 7 + m)."""
    return np.asarray(_core.realsearch_split(m, p, z))
