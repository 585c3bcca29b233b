"""`dgpsolver track`: the quasi-static motion of a robot along a cable-length trajectory,
with its slack, taut and jump events (engine: dgp_core::motion).

    trajectory  reading and checking trajectory files (format in its docstring)
    result      TrackResult, its events, JSON document and output folder
    solver      track
    cli         the command line (not imported here)
"""

from .result import EVENT_KINDS, Event, Fold, TrackResult
from .solver import track
from .trajectory import Trajectory, make_trajectory, parse_trajectory, read_trajectory, straight

__all__ = [
    "EVENT_KINDS",
    "Event",
    "Fold",
    "TrackResult",
    "Trajectory",
    "make_trajectory",
    "parse_trajectory",
    "read_trajectory",
    "straight",
    "track",
]
