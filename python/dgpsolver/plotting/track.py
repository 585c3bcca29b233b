"""Pictures of an equilibrium followed along a cable-length trajectory (dgpsolver.track's
TrackResult, read through protocols.TrackLike): a timeline (PNG) and an animation (GIF,
or MP4 where ffmpeg is installed).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .configurations import LOAD_COLOR, PLATFORM_COLOR, SLACK_COLOR, TAUT_COLOR, _pyplot
from .geometry import anchors_at, cube, load_points_down, orientation_angles, polygon_order, rotations

if TYPE_CHECKING:
    from ..protocols import TrackEventLike, TrackLike

# The events worth a mark; "start" and "end" are the ends of the axis.
MARKED_EVENTS = ("slack", "taut", "jump", "lost")
# Legends beside the panels, where they hide no curve.
_LEGEND: dict[str, Any] = dict(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
EVENT_COLORS = {"slack": "tab:orange", "taut": "tab:green", "jump": "tab:red", "lost": "black"}


def _arrays(track: TrackLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """t, positions, quaternions, tensions, taut and margin as arrays, their shapes checked
    against one another, so that a malformed result fails with a message, not deep in matplotlib."""
    t = np.asarray(track.t, dtype=np.float64).reshape(-1)
    k, n = len(t), track.robot.cables
    shapes = {"positions": (k, 3), "quaternions": (k, 4), "tensions": (k, n), "taut": (k, n), "margin": (k,)}
    arrays = {}
    for name, shape in shapes.items():
        value = np.asarray(getattr(track, name))
        if value.shape != shape:
            raise ValueError(
                f"track.{name} has shape {value.shape}, expected {shape} (K = {k} instants, n = {n} cables)"
            )
        arrays[name] = value
    if k == 0:
        raise ValueError("the track has no instant to draw")
    return (
        t,
        arrays["positions"].astype(np.float64),
        arrays["quaternions"].astype(np.float64),
        arrays["tensions"].astype(np.float64),
        arrays["taut"].astype(bool),
        arrays["margin"].astype(np.float64),
    )


def other_stable(track: TrackLike) -> np.ndarray:
    """(K,) the number of other stable equilibria at each instant, -1 where not computed (or
    where the track does not say)."""
    k = len(np.asarray(track.t).reshape(-1))
    value = getattr(track, "other_stable", None)
    counts = np.full(k, -1) if value is None else np.asarray(value).reshape(-1)
    return counts.astype(int) if counts.shape == (k,) else np.full(k, -1)


def others_text(counts: np.ndarray, k: int) -> str:
    """ ", 2 other stable equilibria" at instant k, or nothing where not computed."""
    n = int(counts[k])
    return "" if n < 0 else f", {n} other stable equilibri{'um' if n == 1 else 'a'}"


def marked_events(track: TrackLike) -> list[TrackEventLike]:
    """The events drawn on the timeline, in time order."""
    return sorted((e for e in track.events if e.kind in MARKED_EVENTS), key=lambda e: e.t)


def event_label(event: TrackEventLike) -> str:
    """A short label: "cable 3 slack", "jump", ... (cables 1-based, as everywhere the user reads)."""
    if event.cable is not None:
        return f"cable {event.cable + 1} {event.kind}"
    return event.kind


def plot_timeline(track: TrackLike, path: str, title: str | None = None) -> str:
    """A PNG of the trajectory against t: the tensions, the stability margin, the position
    of G and the orientation angles (roll, pitch, yaw), each event a vertical line labelled
    on the top panel. Returns the path."""
    t, positions, quaternions, tensions, taut, margin = _arrays(track)
    plt = _pyplot()
    fig, axes = plt.subplots(4, 1, figsize=(10, 10), sharex=True)
    ax_tau, ax_margin, ax_pos, ax_rot = axes
    for i in range(tensions.shape[1]):
        (line,) = ax_tau.plot(t, tensions[:, i], lw=1.4, label=f"cable {i + 1}")
        # slack stretches drawn dashed at zero, in the cable's colour
        slack = np.where(~taut[:, i], 0.0, np.nan)
        ax_tau.plot(t, slack, lw=1.0, ls="--", color=line.get_color())
    ax_tau.set_ylabel("tension")
    ax_tau.legend(**_LEGEND)
    ax_margin.plot(t, margin, color="tab:purple", lw=1.4)
    ax_margin.axhline(0.0, color="black", lw=0.6)
    ax_margin.set_ylabel("stability margin\n(smallest eigenvalue)")
    others = other_stable(track)
    if (others >= 0).any():  # where the track counted them: the other stable equilibria, a step line
        twin = ax_margin.twinx()
        twin.step(t, np.where(others >= 0, others, np.nan), where="mid", color="tab:gray", lw=1.0)
        twin.set_ylabel("other stable\nequilibria", color="tab:gray")
        twin.set_ylim(-0.5, int(others.max()) + 0.5)
        twin.yaxis.set_major_locator(_integer_ticks())
    for j, name in enumerate("xyz"):
        ax_pos.plot(t, positions[:, j], lw=1.4, label=name)
    ax_pos.set_ylabel("position of G")
    ax_pos.legend(**_LEGEND)
    angles = orientation_angles(quaternions)
    for j, name in enumerate(("roll (x)", "pitch (y)", "yaw (z)")):
        ax_rot.plot(t, angles[:, j], lw=1.4, label=name)
    ax_rot.set_ylabel("orientation, degrees")
    ax_rot.legend(**_LEGEND)
    ax_rot.set_xlabel("t")
    events = marked_events(track)
    for event in events:
        color = EVENT_COLORS.get(event.kind, "black")
        for ax in axes:
            ax.axvline(event.t, color=color, lw=0.9, ls=":")
        ax_tau.annotate(
            event_label(event),
            xy=(event.t, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(2, 2),
            textcoords="offset points",
            rotation=90,
            fontsize=7,
            color=color,
            va="bottom",
            ha="left",
        )
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(
        title
        or f"{track.robot.cables}-cable robot along its trajectory"
        f" ({len(events)} event{'s' if len(events) != 1 else ''})",
        fontsize=11,
    )
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _integer_ticks() -> Any:
    from matplotlib.ticker import MaxNLocator

    return MaxNLocator(integer=True)


def frame_indices(t: np.ndarray, events: Sequence[TrackEventLike], frames: int) -> np.ndarray:
    """About `frames` instants evenly spread over the track, always with the first and last
    ones and the instant nearest each event, in time order."""
    k = len(t)
    chosen = set(np.linspace(0, k - 1, num=min(frames, k)).round().astype(int).tolist())
    for event in events:
        chosen.add(int(np.argmin(np.abs(t - event.t))))
    return np.array(sorted(chosen), dtype=int)


def latest_event(events: Sequence[TrackEventLike], time: float) -> TrackEventLike | None:
    """The last event at or before `time` (events in time order)."""
    found = None
    for event in events:
        if event.t <= time:
            found = event
    return found


def frame_title(track: TrackLike, events: Sequence[TrackEventLike], time: float) -> str:
    """ "t = ..." and the last marked event (slack, taut, jump, lost) so far, if any."""
    event = latest_event([e for e in events if e.kind in MARKED_EVENTS], time)
    shown = f"   last event: {event.description or event_label(event)} (t = {event.t:.4g})" if event else ""
    return f"t = {time:.4g}{shown}"


def animate(track: TrackLike, path: str, frames: int = 80, fps: int = 10) -> str:
    """An animation of the robot along the track: taut cables solid, slack ones dashed, the
    platform, G and its path so far; the title gives t and the last event. A .gif path is
    written with Pillow, a .mp4 one with ffmpeg (ValueError when ffmpeg is not installed).
    About `frames` frames (every event's instant among them). Returns the path."""
    t, positions, quaternions, _tensions, taut, margin = _arrays(track)
    plt = _pyplot()
    from matplotlib import animation

    suffix = os.path.splitext(path)[1].lower()
    if suffix == ".gif":
        writer: Any = animation.PillowWriter(fps=fps)
    elif suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise ValueError(f"{path}: an MP4 needs ffmpeg, which is not installed; write a .gif instead")
        writer = animation.FFMpegWriter(fps=fps)
    else:
        raise ValueError(f"{path}: the animation is written as .gif (or .mp4 with ffmpeg), not {suffix or 'no suffix'}")
    robot = track.robot
    others = other_stable(track)
    events = sorted(track.events, key=lambda e: e.t)
    shown = frame_indices(t, marked_events(track), frames)
    rots = rotations(quaternions)
    b = np.array([anchors_at(robot, positions[k], rots[k]) for k in range(len(t))])
    a = robot.a
    arrow = robot.load / robot.force_unit * 0.25 * robot.length_unit

    fig = plt.figure(figsize=(6.4, 6.4))
    ax = fig.add_subplot(projection="3d")
    centre, half = cube(np.vstack([a, b.reshape(-1, 3), positions, positions + arrow]))
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=12, azim=-60)
    if load_points_down(robot.load):
        ax.invert_zaxis()
    for name, setter in (("x", ax.set_xlabel), ("y", ax.set_ylabel), ("z", ax.set_zlabel)):
        setter(name, fontsize=8)
    ax.tick_params(labelsize=6)
    ax.scatter(*a.T, color="black", marker="s", s=18)
    for i in range(robot.cables):
        ax.text(*a[i], f" A{i + 1}", fontsize=7)
    if robot.cables >= 3:
        ring = polygon_order(a)
        ax.plot(*a[np.concatenate([ring, ring[:1]])].T, color="black", lw=0.6, alpha=0.4)
    ax.plot(*positions.T, color=LOAD_COLOR, lw=0.5, alpha=0.3)  # the whole path, faint
    cables = [ax.plot([], [], [])[0] for _ in range(robot.cables)]
    posed = np.flatnonzero(np.all(np.isfinite(b.reshape(len(t), -1)), axis=1))
    ring = polygon_order(b[posed[0]] if len(posed) else b[0])
    loop = np.concatenate([ring, ring[:1]])
    (platform,) = ax.plot([], [], [], color=PLATFORM_COLOR, lw=1.5)
    spokes = [ax.plot([], [], [], color=PLATFORM_COLOR, lw=0.6, alpha=0.6)[0] for _ in ring]
    (trail,) = ax.plot([], [], [], color=LOAD_COLOR, lw=1.2)
    (point,) = ax.plot([], [], [], color=LOAD_COLOR, marker="o", ms=5, ls="")
    (load_line,) = ax.plot([], [], [], color=LOAD_COLOR, lw=1.5)
    title = ax.set_title("", fontsize=9)

    def update(k: int) -> None:
        for i, line in enumerate(cables):
            line.set_data_3d(*np.stack([a[i], b[k, i]]).T)
            if taut[k, i]:
                line.set(color=TAUT_COLOR, lw=1.8, ls="-")
            else:
                line.set(color=SLACK_COLOR, lw=1.0, ls="--")
        platform.set_data_3d(*b[k, loop].T)
        for spoke, i in zip(spokes, ring):
            spoke.set_data_3d(*np.stack([positions[k], b[k, i]]).T)
        trail.set_data_3d(*positions[: k + 1].T)
        point.set_data_3d(*positions[k : k + 1].T)
        load_line.set_data_3d(*np.stack([positions[k], positions[k] + arrow]).T)
        taut_names = ",".join(str(i + 1) for i in np.flatnonzero(taut[k])) or "none"
        title.set_text(
            f"{frame_title(track, events, float(t[k]))}\ntaut cables: {taut_names},"
            f" margin {margin[k]:.3g}{others_text(others, k)}"
        )

    movie = animation.FuncAnimation(fig, update, frames=[int(k) for k in shown], blit=False)
    movie.save(path, writer=writer, dpi=80)
    plt.close(fig)
    return path
