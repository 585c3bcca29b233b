"""The generic numbers of solutions of a group of m taut cables, m = 2 to 6 (thesis
chapter 3): those with every tension nonzero, and the isolated ones with a zero tension
(two taut cables only). The engine's stored start systems have as many paths, and each of
its solves reports the same counts (`expected`, `expected_zero_tension`); Python needs them
for a group it has not solved (a time limit) and for the search's targets."""

from __future__ import annotations

# m -> (solutions with every tension nonzero, isolated solutions with a zero tension)
GENERIC_COUNTS: dict[int, tuple[int, int]] = {2: (24, 16), 3: (156, 0), 4: (216, 0), 5: (140, 0), 6: (40, 0)}

# m -> the solutions with every tension nonzero
NONZERO_TENSION_COUNTS: dict[int, int] = {m: counts[0] for m, counts in GENERIC_COUNTS.items()}
