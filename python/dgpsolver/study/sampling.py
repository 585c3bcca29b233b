"""Random robots drawn as in thesis section 5.2, and the robots a study runs on.

The thesis' sampler (`HexagonSampler`, the same parameters as dgp-core's
`sampling::HexagonSampler`):

* base anchors A_i uniform in cubes of side 4 centred on the vertices of a regular hexagon
  of circumradius 10 (horizontal, vertex 0 on the x axis, at z = 0);
* platform anchors B_i uniform in cubes of side 1 centred on the vertices of a hexagon of
  circumradius 3.5 whose plane lies 1.5 from G along the load: in the platform frame G is
  the origin and the hexagon's centre is (0, 0, 1.5), as in the thesis' Tables 5.2-5.4
  (z along the load, b_z close to +1.5);
* cable lengths uniform in [10, 16]; load [0, 0, 10].

Cable i joins the cubes of vertex i of both hexagons. Sample i of a study with seed s is
drawn from numpy's `default_rng([s, i])`: it depends on s and i only, so a study can be
extended, split or resumed in any order and gives the same robots.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any, Callable, Union

import numpy as np

from ..robot import Robot, read_json


@dataclass(frozen=True)
class HexagonSampler:
    """The random 6-cable robots of thesis section 5.2 (defaults); every size can be changed."""

    base_radius: float = 10.0
    base_cube: float = 4.0
    platform_radius: float = 3.5
    platform_cube: float = 1.0
    platform_offset: float = 1.5  # of the platform hexagon's plane from G, along the load
    min_length: float = 10.0
    max_length: float = 16.0
    load: float = 10.0
    cables: int = 6

    def __post_init__(self) -> None:
        if not 1 <= self.cables <= 6:
            raise ValueError(f"invalid sampler: cables is {self.cables}, it must be between 1 and 6")
        if not 0 < self.min_length <= self.max_length:
            raise ValueError(
                f"invalid sampler: lengths must satisfy 0 < min_length <= max_length,"
                f" got [{self.min_length}, {self.max_length}]"
            )

    def vertices(self, radius: float, z: float) -> np.ndarray:
        """(cables, 3) vertices of the horizontal hexagon, vertex 0 on the x axis."""
        angle = np.arange(self.cables) * np.pi / 3
        return np.stack([radius * np.cos(angle), radius * np.sin(angle), np.full(self.cables, z)], axis=1)

    def sample(self, rng: np.random.Generator) -> Robot:
        """One robot; draws A (row by row), then B, then the lengths, as dgp-core does."""
        n = self.cables
        a = self.vertices(self.base_radius, 0.0) + self.base_cube * (rng.random((n, 3)) - 0.5)
        b = self.vertices(self.platform_radius, self.platform_offset) + self.platform_cube * (rng.random((n, 3)) - 0.5)
        lengths = rng.uniform(self.min_length, self.max_length, n)
        return Robot(a=a, b=b, g=[0.0, 0.0, 0.0], load=[0.0, 0.0, self.load], lengths=lengths)

    def centre(self) -> Robot:
        """The centre of the distribution: anchors at the cube centres, lengths at mid-range."""
        n = self.cables
        return Robot(
            a=self.vertices(self.base_radius, 0.0),
            b=self.vertices(self.platform_radius, self.platform_offset),
            g=[0.0, 0.0, 0.0],
            load=[0.0, 0.0, self.load],
            lengths=np.full(n, 0.5 * (self.min_length + self.max_length)),
        )

    def describe(self) -> dict[str, Any]:
        return {"name": "HexagonSampler", **asdict(self)}


# A sampler is an object with sample(rng) -> Robot, or a function rng -> Robot.
Sampler = Union[HexagonSampler, Callable[[np.random.Generator], Robot], Any]


def sample_rng(seed: int, index: int) -> np.random.Generator:
    """The random generator of sample `index` of a study with this seed."""
    return np.random.default_rng([int(seed), int(index)])


class RobotSource:
    """Sample i of a study: drawn by a sampler, or the i-th robot of a list."""

    def __init__(self, sampler: Sampler | None = None, robots: Sequence[Robot] | None = None, seed: int = 1):
        if sampler is not None and robots is not None:
            raise ValueError("invalid option: give a sampler or a list of robots, not both")
        self.robots = None if robots is None else list(robots)
        if self.robots is not None:
            for i, r in enumerate(self.robots):
                if not isinstance(r, Robot):
                    raise ValueError(f"robots[{i}] is a {type(r).__name__}, not a dgpsolver.Robot")
        self.sampler = HexagonSampler() if sampler is None and robots is None else sampler
        self.seed = int(seed)

    @property
    def available(self) -> int | None:
        """Number of robots a list offers (None: a sampler draws as many as wanted)."""
        return None if self.robots is None else len(self.robots)

    def robot(self, index: int) -> Robot:
        if self.robots is not None:
            return self.robots[index]
        rng = sample_rng(self.seed, index)
        draw: Any = getattr(self.sampler, "sample", self.sampler)
        robot = draw(rng)
        if not isinstance(robot, Robot):
            raise ValueError(f"the sampler returned a {type(robot).__name__} for sample {index}, not a dgpsolver.Robot")
        return robot

    def centre(self) -> Robot | None:
        """The robot the study's start systems are adapted to: the sampler's centre() when it
        has one, else the first robot of a list; None for a sampler without a centre."""
        if self.robots is not None:
            return self.robots[0] if self.robots else None
        centre = getattr(self.sampler, "centre", None)
        robot = centre() if callable(centre) else None
        return robot if isinstance(robot, Robot) else None

    def describe(self) -> dict[str, Any]:
        """What identifies the robots, recorded with the study so a resume uses the same ones."""
        if self.robots is not None:
            text = json.dumps([r.to_dict() for r in self.robots], sort_keys=True)
            return {"robots": len(self.robots), "sha256": hashlib.sha256(text.encode()).hexdigest()}
        describe = getattr(self.sampler, "describe", None)
        if callable(describe):
            return {"sampler": describe()}
        name = getattr(self.sampler, "__qualname__", type(self.sampler).__qualname__)
        return {"sampler": {"name": f"{getattr(self.sampler, '__module__', '?')}.{name}"}}


def in_hexagon_support(
    robot: Robot, sampler: HexagonSampler = HexagonSampler(), vertices: Sequence[int] | None = None
) -> bool:
    """Whether the robot could have been drawn by the sampler, its cable i sitting at hexagon
    vertex vertices[i] (default 0, 1, 2, ...): each anchor in its cube, lengths in range."""
    idx = list(range(robot.cables)) if vertices is None else list(vertices)
    full = HexagonSampler(**{**asdict(sampler), "cables": 6})
    a_centres = full.vertices(full.base_radius, 0.0)[idx]
    b_centres = full.vertices(full.platform_radius, full.platform_offset)[idx]
    b = robot.b - robot.g
    return bool(
        np.all(np.abs(robot.a - a_centres) <= full.base_cube / 2)
        and np.all(np.abs(b - b_centres) <= full.platform_cube / 2)
        and np.all((robot.lengths >= full.min_length) & (robot.lengths <= full.max_length))
    )


def robots_from_json(path: str) -> list[Robot]:
    """A JSON file holding a list of robots (each as in `dgpsolver taut`'s robot file)."""
    data = read_json(path)
    if isinstance(data, Mapping) and "robots" in data:
        data = data["robots"]
    if not isinstance(data, list) or not data:
        raise ValueError(f'{path}: expected a non-empty list of robots (or {{"robots": [...]}})')
    robots = []
    for i, d in enumerate(data):
        try:
            robots.append(Robot.from_dict(d))
        except ValueError as exc:
            raise ValueError(f"{path}: robot {i}: {exc}") from None
    return robots
