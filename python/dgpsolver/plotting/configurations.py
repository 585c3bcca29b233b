"""3-D drawings of equilibrium configurations (matplotlib, Agg backend: no display needed).

Each drawing shows the base anchors A_i, the cables (taut solid, slack dashed), the platform
polygon through the B_i, G and the load arrow; the axis along the load points down the page.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

import numpy as np

from ..robot import column_format
from .geometry import cube, load_points_down, polygon_order

if TYPE_CHECKING:
    from ..protocols import ConfigurationLike, ResultLike
    from ..robot import Robot

TAUT_COLOR = "tab:blue"
SLACK_COLOR = "tab:gray"
PLATFORM_COLOR = "tab:orange"
LOAD_COLOR = "tab:red"


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")  # files only, whatever display the user has
    import matplotlib.pyplot as plt

    return plt


def platform_anchors(robot: Robot, conf: ConfigurationLike) -> np.ndarray:
    """B_i in the fixed frame; for one taut cable, only B_h is known (the rest turn freely)."""
    if conf.rotation is None:
        (h,) = conf.group
        down = robot.load / robot.force_unit
        return np.array([robot.a[h] + robot.lengths[h] * down])
    return np.asarray(conf.position + (robot.b - robot.g) @ conf.rotation.T)


def draw(ax: Any, robot: Robot, conf: ConfigurationLike, title: str, labels: bool = True) -> None:
    """Draw one configuration on a 3-D axes."""
    a = robot.a
    b = platform_anchors(robot, conf)
    taut = set(conf.group)
    ax.scatter(*a.T, color="black", marker="s", s=18)
    if robot.cables >= 3:  # the base polygon gives the eye a level to read depth against
        ring = polygon_order(a)
        ax.plot(*a[np.concatenate([ring, ring[:1]])].T, color="black", lw=0.6, alpha=0.4)
    cables = conf.group if conf.rotation is None else range(robot.cables)
    for k, i in enumerate(cables):
        end = b[k] if conf.rotation is None else b[i]
        style = dict(color=TAUT_COLOR, lw=1.8) if i in taut else dict(color=SLACK_COLOR, lw=1.0, ls="--")
        ax.plot(*np.stack([a[i], end]).T, **style)
    for i in range(robot.cables):
        if labels:
            ax.text(*a[i], f" A{i + 1}", fontsize=7)
    if conf.rotation is not None:
        ring = polygon_order(b)
        loop = np.concatenate([ring, ring[:1]])
        ax.plot(*b[loop].T, color=PLATFORM_COLOR, lw=1.5)
        for i in ring:  # spokes from G make the platform readable in any view
            ax.plot(*np.stack([conf.position, b[i]]).T, color=PLATFORM_COLOR, lw=0.6, alpha=0.6)
        if labels:
            for i in range(robot.cables):
                ax.text(*b[i], f" B{i + 1}", fontsize=7)
    else:
        ax.plot(*np.stack([b[0], conf.position]).T, color=PLATFORM_COLOR, lw=1.5)
    ax.scatter(*conf.position, color=LOAD_COLOR, s=25)
    scale = robot.length_unit
    arrow = robot.load / robot.force_unit * 0.25 * scale
    ax.quiver(*conf.position, *arrow, color=LOAD_COLOR, lw=1.5, arrow_length_ratio=0.25)
    if labels:
        ax.text(*conf.position, " G", fontsize=8, color=LOAD_COLOR)
    _frame(ax, np.vstack([a, b, conf.position, conf.position + arrow]), robot.load)
    if not labels:  # small panels: ticks would overlap
        ax.set_xticklabels([])
        ax.set_yticklabels([])
        ax.set_zticklabels([])
    ax.set_title(title, fontsize=9)


def _frame(ax: Any, points: np.ndarray, load: np.ndarray) -> None:
    """Equal scales on the three axes, the load's main axis pointing down the page."""
    centre, half = cube(points)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=12, azim=-60)
    if load_points_down(load):
        ax.invert_zaxis()
    ax.set_xlabel("x", fontsize=7)
    ax.set_ylabel("y", fontsize=7)
    ax.set_zlabel("z", fontsize=7)
    ax.tick_params(labelsize=6)


def caption(number: int, conf: ConfigurationLike, force_unit: float = 1.0) -> str:
    verdict = "stable" if conf.stable else "unstable"
    if conf.rotation is None:
        verdict += ", platform free to turn about the cable"
    shown = column_format(force_unit, 2)
    tensions = ", ".join(shown(t) for t in conf.tensions)
    return f"conf {number}: group {conf.name}, {verdict}\ntensions ({tensions})"


def write_plots(result: ResultLike, folder: str) -> list[str]:
    """PNG files in `folder`: conf<k>_<group>.png for each admissible nonnegative-tension
    configuration (feasible ones included), numbered as in the CLI table, and overview.png."""
    plt = _pyplot()
    os.makedirs(folder, exist_ok=True)
    confs = result.configurations(min_flag=0)
    written = []
    for k, conf in enumerate(confs, start=1):
        fig = plt.figure(figsize=(6, 6))
        draw(fig.add_subplot(projection="3d"), result.robot, conf, caption(k, conf, result.robot.force_unit))
        path = os.path.join(folder, f"conf{k:02d}_{conf.name}.png")
        fig.savefig(path, dpi=110, bbox_inches="tight")
        plt.close(fig)
        written.append(path)
    columns = min(4, max(1, len(confs)))
    rows = max(1, -(-len(confs) // columns))
    fig = plt.figure(figsize=(3.6 * columns, 4.0 * rows))
    for k, conf in enumerate(confs, start=1):
        ax = fig.add_subplot(rows, columns, k, projection="3d")
        draw(ax, result.robot, conf, caption(k, conf, result.robot.force_unit), labels=False)
    if not confs:
        fig.text(0.5, 0.5, "no admissible configuration with nonnegative tensions", ha="center")
    fig.suptitle(
        f"{result.robot.cables}-cable robot: equilibria with nonnegative tensions (taut cables solid, slack dashed)",
        fontsize=10,
    )
    path = os.path.join(folder, "overview.png")
    fig.savefig(path, dpi=90, bbox_inches="tight")
    plt.close(fig)
    written.append(path)
    return written
