"""Type stubs of the compiled engine binding."""

from typing import Any, Optional, Sequence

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
    group: Optional[Sequence[int]] = None,
    method: str = "parameter-then-general",
    threads: Optional[int] = None,
    seed: int = 1,
    starts: Optional[FamilyStarts] = None,
    progress: Optional[Progress] = None,
) -> dict[str, Any]: ...
def solve_group_equilibria(
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    g: npt.ArrayLike,
    load: npt.ArrayLike,
    lengths: npt.ArrayLike,
    group: Sequence[int],
    method: str = "parameter-then-general",
    threads: Optional[int] = None,
    seed: int = 1,
    tracker: Optional[dict[str, float]] = None,
    starts: Optional[FamilyStarts] = None,
    progress: Optional[Progress] = None,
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
    threads: Optional[int] = None,
    seed: int = 1,
    progress: Optional[Progress] = None,
) -> FamilyStarts: ...
def cable_groups(n: int, sizes: Optional[Sequence[int]] = None) -> list[list[int]]: ...
def solve_igp_json(
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    g: npt.ArrayLike,
    load: npt.ArrayLike,
    assignment: str,
    seed: int = 1,
    threads: Optional[int] = None,
    progress: Optional[Progress] = None,
) -> str: ...
def check_igp_json(
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    g: npt.ArrayLike,
    load: npt.ArrayLike,
    solution: str,
    seed: int = 1,
    threads: Optional[int] = None,
    progress: Optional[Progress] = None,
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
    threads: Optional[int] = None,
) -> str: ...
