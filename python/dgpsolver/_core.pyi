"""Type stubs of the compiled engine binding."""

from collections.abc import Sequence
from typing import Any

import numpy.typing as npt

__version__: str

def validate_robot(
    a: npt.ArrayLike, b: npt.ArrayLike, g: npt.ArrayLike, load: npt.ArrayLike, lengths: npt.ArrayLike
) -> None: ...
def solve_taut(
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    g: npt.ArrayLike,
    load: npt.ArrayLike,
    lengths: npt.ArrayLike,
    group: Sequence[int] | None = None,
    method: str = "parameter-then-general",
    threads: int | None = None,
    seed: int = 1,
    starts: FamilyStarts | None = None,
    progress: Progress | None = None,
) -> dict[str, Any]: ...
def solve_group_equilibria(
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    g: npt.ArrayLike,
    load: npt.ArrayLike,
    lengths: npt.ArrayLike,
    group: Sequence[int],
    method: str = "parameter-then-general",
    threads: int | None = None,
    seed: int = 1,
    tracker: dict[str, float] | None = None,
    starts: FamilyStarts | None = None,
    progress: Progress | None = None,
    certify: bool = True,
) -> dict[str, Any]: ...

class Progress:
    """Paths done and planned by an engine call, and its cancel flag."""
    def __init__(self) -> None: ...
    def cancel(self) -> None: ...
    @property
    def cancelled(self) -> bool: ...
    @property
    def done(self) -> int: ...
    @property
    def total(self) -> int: ...

class FamilyStarts:
    @property
    def groups(self) -> list[list[int]]: ...
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> FamilyStarts: ...

def family_starts_for(
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    g: npt.ArrayLike,
    load: npt.ArrayLike,
    lengths: npt.ArrayLike,
    groups: Sequence[Sequence[int]],
    threads: int | None = None,
    seed: int = 1,
    progress: Progress | None = None,
) -> FamilyStarts: ...
def cable_groups(n: int, sizes: Sequence[int] | None = None) -> list[list[int]]: ...
def solve_igp_json(
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    g: npt.ArrayLike,
    load: npt.ArrayLike,
    assignment: str,
    seed: int = 1,
    threads: int | None = None,
    progress: Progress | None = None,
) -> str: ...
def check_igp_json(
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    g: npt.ArrayLike,
    load: npt.ArrayLike,
    solution: str,
    seed: int = 1,
    threads: int | None = None,
    progress: Progress | None = None,
) -> str: ...
def realsearch_parameter_count(m: int) -> int: ...
def realsearch_robot(m: int, p: npt.ArrayLike) -> dict[str, Any]: ...
def realsearch_sensitivities(m: int, p: npt.ArrayLike, z: npt.ArrayLike) -> Any: ...
def realsearch_newton(m: int, p: npt.ArrayLike, z: npt.ArrayLike) -> dict[str, Any]: ...
def realsearch_split(m: int, p: npt.ArrayLike, z: npt.ArrayLike) -> Any: ...
def track_json(
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    g: npt.ArrayLike,
    load: npt.ArrayLike,
    lengths: npt.ArrayLike,
    trajectory: str,
    start: str = '"LowestEnergy"',
    stride: int = 0,
    seed: int = 1,
    threads: int | None = None,
) -> str: ...
