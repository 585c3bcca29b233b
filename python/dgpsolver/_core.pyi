"""Type stubs of the compiled engine binding."""

from collections.abc import Mapping, Sequence
from typing import Any, Protocol

import numpy.typing as npt

__version__: str

class _Geometry(Protocol):
    @property
    def a(self) -> npt.ArrayLike: ...
    @property
    def b(self) -> npt.ArrayLike: ...
    @property
    def g(self) -> npt.ArrayLike: ...
    @property
    def load(self) -> npt.ArrayLike: ...

class _Robot(_Geometry, Protocol):
    @property
    def lengths(self) -> npt.ArrayLike: ...

# A robot crosses as one object: a dgpsolver.Robot (or anything with its five fields a, b,
# g, load, lengths), or a mapping of them; an inverse problem's geometry without lengths.
RobotLike = _Robot | Mapping[str, npt.ArrayLike]
GeometryLike = _Geometry | Mapping[str, npt.ArrayLike]

def validate_robot(robot: RobotLike, distinct_anchors: bool = False) -> None: ...
def solve_taut(
    robot: RobotLike,
    group: Sequence[int] | None = None,
    method: str = "parameter-then-general",
    threads: int | None = None,
    seed: int = 1,
    starts: FamilyStarts | None = None,
    progress: Progress | None = None,
) -> dict[str, Any]: ...
def solve_group_equilibria(
    robot: RobotLike,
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
    robot: RobotLike,
    groups: Sequence[Sequence[int]],
    threads: int | None = None,
    seed: int = 1,
    progress: Progress | None = None,
) -> FamilyStarts: ...
def cable_groups(n: int, sizes: Sequence[int] | None = None) -> list[list[int]]: ...
def tracker_defaults() -> tuple[dict[str, int], dict[str, float]]: ...
def solve_igp(
    problem: GeometryLike,
    assignment: Mapping[str, Any],
    seed: int = 1,
    threads: int | None = None,
    progress: Progress | None = None,
) -> dict[str, Any]: ...
def check_igp(
    problem: GeometryLike,
    solution: Mapping[str, Any],
    seed: int = 1,
    threads: int | None = None,
    progress: Progress | None = None,
) -> dict[str, Any]: ...
def realsearch_parameter_count(m: int) -> int: ...
def realsearch_robot(m: int, p: npt.ArrayLike) -> dict[str, Any]: ...
def realsearch_sensitivities(m: int, p: npt.ArrayLike, z: npt.ArrayLike) -> Any: ...
def realsearch_newton(m: int, p: npt.ArrayLike, z: npt.ArrayLike) -> dict[str, Any]: ...
def realsearch_split(m: int, p: npt.ArrayLike, z: npt.ArrayLike) -> Any: ...
def track(
    robot: RobotLike,
    t: npt.ArrayLike,
    lengths: npt.ArrayLike,
    start: str | Mapping[str, Any] | None = None,
    stride: int = 0,
    seed: int = 1,
    threads: int | None = None,
) -> dict[str, Any]: ...
