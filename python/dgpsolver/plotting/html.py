"""Interactive 3-D views in one self-contained HTML file (plotly; its JavaScript is inlined,
so the page needs no network when it is opened).

For a solve's result every admissible configuration with nonnegative tensions is one entry
of the legend and of a menu that shows it alone (or all); for a tracked trajectory a slider
(and a play button) moves through time. Taut cables are solid, slack ones dashed; G is the
red point with the load's direction; hovering a cable gives its tension.

Once plotly has drawn the page, the plot's <div> carries data-dgpsolver-traces (the traces
plotly holds), data-dgpsolver-frames (the slider's frames) and data-dgpsolver-configurations
(the configurations listed), which tests read back from the browser's DOM.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from .configurations import platform_anchors
from .geometry import anchors_at, cube, load_points_down, polygon_order, rotations

if TYPE_CHECKING:
    from ..protocols import ConfigurationLike, ResultLike, TrackLike
    from ..robot import Robot

TAUT = "#1f77b4"
SLACK = "#7f7f7f"
PLATFORM = "#ff7f0e"
LOAD = "#d62728"
MAX_FRAMES = 200

# Runs in the page once plotly has drawn the plot and added its frames.
_POST_SCRIPT = """
var gd = document.getElementById('{plot_id}');
gd.setAttribute('data-dgpsolver-traces', String(gd.data.length));
gd.setAttribute('data-dgpsolver-frames', String((gd._transitionData && gd._transitionData._frames || []).length));
gd.setAttribute('data-dgpsolver-rendered', '1');
"""


def _go() -> Any:
    try:
        import plotly.graph_objects as go
    except ImportError:  # a dependency of the package; a clear line if it was removed
        raise ValueError("the HTML view needs plotly (pip install plotly)") from None
    return go


def _segments(pairs: Sequence[tuple[np.ndarray, np.ndarray]]) -> tuple[list[float | None], ...]:
    """x, y, z lists drawing each (start, end) pair as one segment (None breaks the line)."""
    xs: list[float | None] = []
    ys: list[float | None] = []
    zs: list[float | None] = []
    for p, q in pairs:
        xs += [float(p[0]), float(q[0]), None]
        ys += [float(p[1]), float(q[1]), None]
        zs += [float(p[2]), float(q[2]), None]
    return xs, ys, zs


def _pose_traces(
    go: Any,
    robot: Robot,
    position: np.ndarray,
    b: np.ndarray,
    taut: Sequence[bool],
    tensions: np.ndarray,
    cables: Sequence[int],
    name: str,
    group: str,
    visible: Any,
) -> list[Any]:
    """Taut cables, slack cables, the platform and G with the load, for one pose; the first
    trace carries the legend entry of the whole group."""
    a = robot.a
    common = dict(legendgroup=group, visible=visible)
    traces = []
    for want_taut, style in ((True, dict(color=TAUT, width=5)), (False, dict(color=SLACK, width=2, dash="dash"))):
        chosen = [(k, i) for k, i in enumerate(cables) if bool(taut[k]) == want_taut]
        xs, ys, zs = _segments([(a[i], b[k]) for k, i in chosen])
        hover = []
        for _, i in chosen:
            text = f"cable {i + 1}: {'taut' if want_taut else 'slack'}, tension {tensions[i]:.6g}"
            hover += [text, text, None]
        traces.append(
            go.Scatter3d(
                x=xs,
                y=ys,
                z=zs,
                mode="lines",
                line=style,
                name=name if want_taut else f"{name} (slack)",
                showlegend=want_taut,
                hovertext=hover,
                hoverinfo="text",
                **common,
            )
        )
    if len(b) >= 3:
        ring = polygon_order(b)
        loop = np.concatenate([ring, ring[:1]])
        pairs = [(b[loop[j]], b[loop[j + 1]]) for j in range(len(ring))] + [(position, b[i]) for i in ring]
    else:
        pairs = [(position, p) for p in b]
    xs, ys, zs = _segments(pairs)
    traces.append(
        go.Scatter3d(
            x=xs,
            y=ys,
            z=zs,
            mode="lines",
            line=dict(color=PLATFORM, width=4),
            showlegend=False,
            hoverinfo="skip",
            name=f"{name} platform",
            **common,
        )
    )
    arrow = robot.load / robot.force_unit * 0.25 * robot.length_unit
    tip = position + arrow
    traces.append(
        go.Scatter3d(
            x=[position[0], tip[0]],
            y=[position[1], tip[1]],
            z=[position[2], tip[2]],
            mode="lines+markers",
            line=dict(color=LOAD, width=4),
            marker=dict(size=[5, 0], color=LOAD),
            showlegend=False,
            hovertext=[f"G ({position[0]:.6g}, {position[1]:.6g}, {position[2]:.6g})", "load"],
            hoverinfo="text",
            name=f"{name} G",
            **common,
        )
    )
    return traces


def _anchor_trace(go: Any, robot: Robot) -> Any:
    a = robot.a
    return go.Scatter3d(
        x=a[:, 0],
        y=a[:, 1],
        z=a[:, 2],
        mode="markers+text",
        marker=dict(size=4, color="black", symbol="square"),
        text=[f"A{i + 1}" for i in range(robot.cables)],
        textposition="middle right",
        name="base anchors",
        showlegend=False,
        hoverinfo="text",
    )


def _scene(points: np.ndarray, load: np.ndarray) -> dict[str, Any]:
    """Equal scales, the load's main axis pointing down the screen; room around the points
    for the anchors' labels, which the scene's walls would otherwise cut."""
    centre, half = cube(points, margin=1.2)
    axes = {}
    for j, name in enumerate("xyz"):
        span = [float(centre[j] - half), float(centre[j] + half)]
        if name == "z" and load_points_down(load):
            span = span[::-1]
        axes[f"{name}axis"] = dict(range=span, title=name)
    return dict(aspectmode="cube", camera=dict(up=dict(x=0, y=0, z=-1 if load_points_down(load) else 1)), **axes)


def configuration_label(number: int, conf: ConfigurationLike) -> str:
    verdict = "stable" if conf.stable else "unstable"
    return f"conf {number}: {conf.name}, {verdict}"


def solve_figure(result: ResultLike, title: str | None = None) -> tuple[Any, int]:
    """The figure of a solve's result and the number of configurations in it: each admissible
    configuration with nonnegative tensions, the first shown, the others a click (legend)
    or a menu choice away."""
    go = _go()
    robot = result.robot
    confs = result.configurations(min_flag=0)
    fig = go.Figure()
    fig.add_trace(_anchor_trace(go, robot))
    counts = []
    points = [robot.a]
    for k, conf in enumerate(confs, start=1):
        b = platform_anchors(robot, conf)  # one taut cable: only B_h, the platform turns freely about it
        cables: Sequence[int] = conf.group if conf.rotation is None else range(robot.cables)
        taut = [i in conf.group for i in cables]
        traces = _pose_traces(
            go,
            robot,
            np.asarray(conf.position),
            b,
            taut,
            np.asarray(conf.tensions),
            cables,
            configuration_label(k, conf),
            f"conf{k}",
            True if k == 1 else "legendonly",
        )
        fig.add_traces(traces)
        counts.append(len(traces))
        points += [b, np.asarray(conf.position)[None, :]]
    buttons = [dict(label="all", method="restyle", args=[{"visible": [True] * (1 + sum(counts))}])]
    for k, conf in enumerate(confs):
        visible: list[Any] = [True]
        for j, count in enumerate(counts):
            visible += [True if j == k else "legendonly"] * count
        buttons.append(dict(label=configuration_label(k + 1, conf), method="restyle", args=[{"visible": visible}]))
    heading = title or (
        f"{robot.cables}-cable robot: {len(confs)} equilibri{'um' if len(confs) == 1 else 'a'}"
        " with nonnegative tensions (taut cables solid, slack dashed)"
    )
    if not confs:
        heading += "<br>none: no admissible configuration with nonnegative tensions"
    fig.update_layout(
        title=dict(text=heading, font=dict(size=14)),
        scene=_scene(np.vstack(points), robot.load),
        legend=dict(title=dict(text="configurations (click to show or hide)")),
        margin=dict(l=0, r=0, t=60, b=0),
        updatemenus=[
            dict(
                buttons=buttons,
                direction="down",
                x=0.0,
                xanchor="left",
                y=1.0,
                yanchor="top",
                showactive=True,
                active=1 if confs else 0,
            )
        ]
        if confs
        else [],
    )
    return fig, len(confs)


def track_figure(track: TrackLike, title: str | None = None, max_frames: int = MAX_FRAMES) -> tuple[Any, int]:
    """The figure of a tracked trajectory and its number of frames: the robot at about
    `max_frames` instants evenly spread (and at every event's), a slider and a play button;
    G's whole path is drawn faint."""
    from .track import _arrays, frame_indices, frame_title, marked_events, other_stable, others_text

    go = _go()
    robot = track.robot
    t, positions, quaternions, tensions, taut, margin = _arrays(track)
    events = sorted(track.events, key=lambda e: e.t)
    others = other_stable(track)
    chosen = frame_indices(t, marked_events(track), max_frames)
    rots = rotations(quaternions)
    b_all = np.array([anchors_at(robot, positions[k], rots[k]) for k in range(len(t))])
    cables = range(robot.cables)

    def pose(k: int) -> list[Any]:
        return _pose_traces(go, robot, positions[k], b_all[k], taut[k], tensions[k], cables, "robot", "robot", True)

    def heading(k: int) -> str:
        names = ",".join(str(i + 1) for i in np.flatnonzero(taut[k])) or "none"
        return (
            f"{frame_title(track, events, float(t[k]))}<br>taut cables: {names}, stability margin {margin[k]:.4g}"
            f"{others_text(others, k)}"
        )

    path = go.Scatter3d(
        x=positions[:, 0],
        y=positions[:, 1],
        z=positions[:, 2],
        mode="lines",
        line=dict(color=LOAD, width=2),
        opacity=0.35,
        name="path of G",
        showlegend=True,
        hoverinfo="skip",
    )
    first = int(chosen[0])
    fig = go.Figure(data=[_anchor_trace(go, robot), path, *pose(first)])
    moving = list(range(2, len(fig.data)))
    fig.frames = [
        go.Frame(name=str(j), data=pose(int(k)), traces=moving, layout=dict(title=dict(text=heading(int(k)))))
        for j, k in enumerate(chosen)
    ]
    steps = [
        dict(
            method="animate",
            label=f"{t[k]:.3g}",
            args=[[str(j)], dict(mode="immediate", frame=dict(duration=0, redraw=True), transition=dict(duration=0))],
        )
        for j, k in enumerate(chosen)
    ]
    # the layout of plotly's own slider examples: buttons left of the slider, both under the plot
    play = dict(
        type="buttons",
        showactive=False,
        x=0.1,
        y=0,
        xanchor="right",
        yanchor="top",
        direction="left",
        pad=dict(r=10, t=60),
        buttons=[
            dict(
                label="play",
                method="animate",
                args=[None, dict(frame=dict(duration=80, redraw=True), fromcurrent=True, transition=dict(duration=0))],
            ),
            dict(
                label="pause",
                method="animate",
                args=[[None], dict(mode="immediate", frame=dict(duration=0, redraw=False))],
            ),
        ],
    )
    fig.update_layout(
        title=dict(text=(title + "<br>" if title else "") + heading(first), font=dict(size=13)),
        scene=_scene(np.vstack([robot.a, b_all.reshape(-1, 3), positions]), robot.load),
        margin=dict(l=0, r=0, t=70, b=110),
        updatemenus=[play],
        sliders=[
            dict(
                active=0,
                steps=steps,
                x=0.1,
                len=0.9,
                y=0,
                xanchor="left",
                yanchor="top",
                pad=dict(b=10, t=30),
                currentvalue=dict(prefix="t = "),
            )
        ],
    )
    return fig, len(chosen)


def html_view(result: ResultLike | TrackLike, path: str, title: str | None = None) -> str:
    """Write the interactive view of a solve's result (dgpsolver.DgpResult) or of a tracked
    trajectory (dgpsolver.track's TrackResult) to `path`, one HTML file with everything
    inlined. Returns the path."""
    configurations = 0
    if hasattr(result, "quaternions"):  # a track's poses, not a solve's configurations
        fig, _ = track_figure(cast("TrackLike", result), title)
    else:
        fig, configurations = solve_figure(result, title)
    post = _POST_SCRIPT + f"gd.setAttribute('data-dgpsolver-configurations', '{configurations}');\n"
    fig.write_html(
        path,
        include_plotlyjs=True,
        full_html=True,
        include_mathjax=False,
        auto_open=False,
        auto_play=False,
        post_script=post,
        config=dict(displaylogo=False, responsive=True),
    )
    return path
