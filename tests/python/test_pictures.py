"""Pictures: the timeline and animation of a tracked trajectory, the interactive HTML views
(rendered in a headless Chromium), `solve --html`.

The trajectory is a stand-in for dgpsolver.track's TrackResult with exactly its attributes,
made of real solves of the Table 5.3 robot as cable 4 is paid out: at each length the
feasible equilibrium of lowest potential (U = -F . x_G). Cable 1 goes slack on the way.

The browser tests need Chromium (Debian's `chromium`, installed by scripts/install.sh); they
fail without it.
"""

from __future__ import annotations

import collections
import shutil
import subprocess
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path

import dgpsolver
import numpy as np
import pytest
from conftest import EXAMPLES
from dgpsolver.cli import main
from dgpsolver.plotting import animate, html_view, plot_timeline
from dgpsolver.plotting.geometry import orientation_angles, rotations
from dgpsolver.plotting.html import solve_figure, track_figure
from dgpsolver.plotting.track import frame_indices

LENGTHS_4 = np.linspace(13.0, 14.2, 7)  # cable 4 of Table 5.3, paid out


@dataclass
class Event:
    t: float
    kind: str
    cable: int | None
    description: str


@dataclass
class FakeTrack:
    t: np.ndarray
    positions: np.ndarray
    quaternions: np.ndarray
    tensions: np.ndarray
    taut: np.ndarray
    margin: np.ndarray
    events: list = field(default_factory=list)
    robot: dgpsolver.Robot = None  # type: ignore[assignment]
    other_stable: np.ndarray = None  # type: ignore[assignment]


def lowest(result):
    feasible = [c for c in result.configurations(min_flag=1) if c.quaternion is not None]
    return min(feasible, key=lambda c: -float(np.dot(result.robot.load, c.position)))


@pytest.fixture(scope="module")
def table_5_3():
    return dgpsolver.solve(dgpsolver.read_config(EXAMPLES / "table_5_3.txt").robot, threads=2)


@pytest.fixture(scope="module")
def track(table_5_3):
    return make_track(table_5_3)


def make_track(table_5_3):
    robot = table_5_3.robot
    starts = None
    rows = []
    for rho4 in LENGTHS_4:
        lengths = robot.lengths.copy()
        lengths[3] = rho4
        moved = dgpsolver.Robot(a=robot.a, b=robot.b, g=robot.g, load=robot.load, lengths=lengths)
        result = dgpsolver.solve(moved, threads=2, starts=starts)
        conf = lowest(result)
        others = sum(1 for c in result.configurations(min_flag=1) if c is not conf)
        rows.append((conf, others))
    t = (LENGTHS_4 - LENGTHS_4[0]) / (LENGTHS_4[-1] - LENGTHS_4[0])
    taut = np.array([[i in c.group for i in range(4)] for c, _ in rows])
    events = [Event(0.0, "start", None, "start")]
    for k in range(1, len(t)):
        for i in range(4):
            if taut[k - 1, i] != taut[k, i]:
                kind = "taut" if taut[k, i] else "slack"
                events.append(Event(float(t[k]), kind, i, f"cable {i + 1} goes {kind}"))
    events.append(Event(1.0, "end", None, "end"))
    return FakeTrack(
        t=t,
        positions=np.array([c.position for c, _ in rows]),
        quaternions=np.array([c.quaternion for c, _ in rows]),
        tensions=np.array([c.tensions for c, _ in rows]),
        taut=taut,
        margin=np.array([min(c.hessian_eigenvalues) for c, _ in rows]),
        events=events,
        robot=robot,
        other_stable=np.array([n for _, n in rows]),
    )


def test_the_trajectory_has_an_event(track):
    # what the pictures below are about: cable 1 taut at the start, slack at the end
    assert track.taut[0].all() and not track.taut[-1, 0] and track.taut[-1, 1:].all()
    assert [e.kind for e in track.events if e.kind not in ("start", "end")] == ["slack"]


def test_rotations_from_quaternions_are_the_engines(table_5_3):
    confs = [c for c in table_5_3.configurations(min_flag=-2) if c.quaternion is not None]
    q = np.array([c.quaternion for c in confs])
    got = rotations(q * 3.0)  # not unit: normalised first
    assert np.abs(got - np.array([c.rotation for c in confs])).max() < 1e-12


def test_orientation_angles_rebuild_the_rotation():
    rng = np.random.default_rng(5)
    q = rng.normal(size=(50, 4))
    r = rotations(q)
    roll, pitch, yaw = np.radians(orientation_angles(q)).T
    for k in range(len(q)):
        cx, sx, cy, sy, cz, sz = (
            np.cos(roll[k]),
            np.sin(roll[k]),
            np.cos(pitch[k]),
            np.sin(pitch[k]),
            np.cos(yaw[k]),
            np.sin(yaw[k]),
        )
        rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
        assert np.abs(rz @ ry @ rx - r[k]).max() < 1e-12


def test_orientation_angles_are_unwrapped():
    # a turn about z through 180 degrees and on: yaw keeps increasing
    angles = np.radians(np.arange(0, 400, 10))
    q = np.stack([np.cos(angles / 2), 0 * angles, 0 * angles, np.sin(angles / 2)], axis=1)
    yaw = orientation_angles(q)[:, 2]
    assert np.allclose(yaw, np.degrees(angles))
    # an instant without a pose stays unknown, and the others keep their values
    q[5] = np.nan
    yaw = orientation_angles(q)[:, 2]
    assert np.isnan(yaw[5]) and np.allclose(np.delete(yaw, 5), np.delete(np.degrees(angles), 5))


def _ink(path):
    from matplotlib.image import imread

    image = imread(path)
    return image.shape, float((image[..., :3].min(axis=2) < 0.9).mean())


def test_timeline_png(track, tmp_path):
    path = plot_timeline(track, str(tmp_path / "timeline.png"))
    shape, ink = _ink(path)
    assert shape[:2] == (1000, 1000) and 0.02 < ink < 0.6


def test_timeline_refuses_a_malformed_track(track, tmp_path):
    bad = FakeTrack(**{**track.__dict__, "tensions": track.tensions[:, :3]})
    with pytest.raises(ValueError, match=r"track.tensions has shape \(7, 3\), expected \(7, 4\)"):
        plot_timeline(bad, str(tmp_path / "x.png"))
    assert not (tmp_path / "x.png").exists()


def test_animation_gif(track, tmp_path):
    from PIL import Image

    path = animate(track, str(tmp_path / "track.gif"), frames=4)
    with Image.open(path) as gif:
        frames = []
        for k in range(gif.n_frames):
            gif.seek(k)
            frames.append(np.asarray(gif.convert("L"), dtype=float))
    # 4 evenly spread instants (0, 2, 4, 6) and the one nearest the slack event (5)
    assert list(frame_indices(track.t, track.events[1:2], 4)) == [0, 2, 4, 5, 6]
    assert len(frames) == 5
    assert all(np.abs(a - b).mean() > 0.1 for a, b in zip(frames, frames[1:]))  # the robot moves


def test_animation_formats(track, tmp_path, monkeypatch):
    from matplotlib import animation

    with pytest.raises(ValueError, match=r"not .png"):
        animate(track, str(tmp_path / "track.png"))
    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    with pytest.raises(ValueError, match="needs ffmpeg"):
        animate(track, str(tmp_path / "track.mp4"))


# ---- the HTML views, in a browser ---------------------------------------------------------


class _Dom(HTMLParser):
    """Counts of elements by tag and class, the visible text, attributes of the plot's div."""

    def __init__(self) -> None:
        super().__init__()
        self.classes: collections.Counter[str] = collections.Counter()
        self.tags: collections.Counter[str] = collections.Counter()
        self.text: list[str] = []
        self.plot: dict[str, str] = {}
        self._hidden = 0

    def handle_starttag(self, tag, attrs):
        d = dict(attrs)
        self.tags[tag] += 1
        if tag in ("script", "style"):
            self._hidden += 1
        for name in (d.get("class") or "").split():
            self.classes[f"{tag}.{name}"] += 1
        if "data-dgpsolver-rendered" in d:
            self.plot = {k: v for k, v in d.items() if k.startswith("data-dgpsolver-")}

    def handle_endtag(self, tag):
        if tag in ("script", "style"):
            self._hidden -= 1

    def handle_data(self, data):
        if not self._hidden and data.strip():
            self.text.append(data.strip())


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    pytest.fail("Chromium not found (apt-get install chromium, or bash scripts/install.sh as root)")


def rendered(path: Path) -> _Dom:
    """The DOM after plotly has drawn the page in a headless Chromium (software WebGL)."""
    command = [
        chromium(),
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--virtual-time-budget=8000",
        "--window-size=1000,800",
        "--dump-dom",
        path.resolve().as_uri(),
    ]
    done = subprocess.run(command, capture_output=True, text=True, timeout=90)
    assert done.returncode == 0, done.stderr[-2000:]
    dom = _Dom()
    dom.feed(done.stdout)
    return dom


def self_contained(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    assert "<script src=" not in text and "<link" not in text  # nothing fetched when it opens


def test_solve_view_in_a_browser(table_5_3, tmp_path):
    path = tmp_path / "view.html"
    html_view(table_5_3, str(path))
    self_contained(path)
    dom = rendered(path)
    confs = table_5_3.configurations(min_flag=0)
    assert len(confs) == 6  # Table 5.3: six admissible configurations with nonnegative tensions
    assert dom.plot["data-dgpsolver-rendered"] == "1"
    assert int(dom.plot["data-dgpsolver-configurations"]) == 6
    # the base anchors, then for each configuration: taut cables, slack ones, platform, G
    assert int(dom.plot["data-dgpsolver-traces"]) == 1 + 4 * 6
    assert dom.classes["div.gl-container"] == 1 and dom.classes["svg.main-svg"] >= 2
    assert dom.tags["canvas"] >= 1 and not any("WebGL is not supported" in t for t in dom.text)
    # one legend entry per configuration, named as in the table of `dgpsolver solve`
    assert dom.classes["g.traces"] == 6
    for k, conf in enumerate(confs, start=1):
        assert f"conf {k}: {conf.name}, {'stable' if conf.stable else 'unstable'}" in dom.text
    assert dom.classes["g.updatemenu-container"] == 1


def test_track_view_in_a_browser(track, tmp_path):
    path = tmp_path / "track.html"
    html_view(track, str(path), title="cable 4 paid out")
    self_contained(path)
    dom = rendered(path)
    assert dom.plot["data-dgpsolver-rendered"] == "1"
    assert int(dom.plot["data-dgpsolver-frames"]) == len(track.t)  # seven instants, a frame each
    assert dom.classes["rect.slider-tick-rect"] == len(track.t)
    assert dom.tags["canvas"] >= 1 and not any("WebGL is not supported" in t for t in dom.text)
    assert any(t.startswith("t = 0") for t in dom.text)
    # the title of the first frame: its taut cables and the other stable equilibrium there
    assert track.other_stable[0] == 1
    assert any(t.startswith("taut cables: 1,2,3,4,") and t.endswith("1 other stable equilibrium") for t in dom.text)


def test_views_figures_without_a_browser(table_5_3, track):
    fig, count = solve_figure(table_5_3)
    assert count == 6 and len(fig.data) == 25
    # the menu: "all", then each configuration alone (its four traces and the anchors visible)
    buttons = fig.layout.updatemenus[0].buttons
    assert [b.label for b in buttons][:2] == ["all", "conf 1: 2-13, unstable"]
    visible = buttons[3].args[0]["visible"]
    assert [k for k, v in enumerate(visible) if v is True] == [0, 9, 10, 11, 12]
    fig, frames = track_figure(track)
    assert frames == 7 and len(fig.frames) == 7
    # the last frame: cable 1 slack, drawn in the dashed trace
    last = fig.frames[-1]
    assert last.data[1].line.dash == "dash" and len([x for x in last.data[1].x if x is not None]) == 2


def test_solve_html_writes_the_view(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["solve", str(EXAMPLES / "table_5_2.txt"), "-o", str(out), "--html", "--quiet"]) == 0
    assert (out / "view.html").stat().st_size > 1_000_000  # plotly.js inlined
    assert "<script src=" not in (out / "view.html").read_text(encoding="utf-8")
    capsys.readouterr()
    assert main(["solve", str(EXAMPLES / "table_5_2.txt"), "--html", "--quiet"]) == 2
    assert "--html needs an output folder" in capsys.readouterr().err
