"""The best robots of the real-solution search (examples/best_*_cables.txt): each file's
claimed count of real solutions is confirmed by a full solve, by parameter homotopy and by
the general (from scratch) solve."""

import re
from pathlib import Path

import pytest

from dgpsolver import read_config, solve_taut

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("best_*_cables.txt")), ids=lambda p: p.stem)
@pytest.mark.parametrize("method", ["parameter", "general"])
def test_claimed_real_count(path, method):
    claimed = int(re.search(r"(\d+) real solutions of", path.read_text()).group(1))
    result = solve_taut(read_config(path).robot, method=method)
    assert result.complete
    assert len(result.solutions.real()) == claimed
