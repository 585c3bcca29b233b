"""`dgpsolver track`: the tracked path against independent full solves and closed forms,
the trajectory files, the command line and the output folder."""

from __future__ import annotations

import csv
import io
import json
import os

import dgpsolver
import numpy as np
import pytest
from conftest import BAR_HEADER, EXAMPLES, bar_robot, bar_samples, write_bar
from dgpsolver import Robot
from dgpsolver.cli import main
from dgpsolver.motion import parse_trajectory, straight


def slack_length(b: float, c: float, rho2: float) -> float:
    """Length of cable 1 when the bar hangs from cable 2 alone (B2 = A2 + rho2 e_z, G on the
    vertical below it): B1 = B2 + R (b1 - b2), R the turn in the plane taking b2 onto -e_z."""
    b2 = np.array([b, -c])
    u = b2 / np.linalg.norm(b2)
    w = np.array([-2 * b, 0.0])
    turned = np.array([-u[1] * w[0] + u[0] * w[1], -(u @ w)])
    b1 = np.array([1.0, rho2]) + turned
    return float(np.hypot(b1[0] + 1.0, b1[1]))


def test_slack_event_at_its_closed_form_time():
    b, c, rho2 = 0.2, 0.3, 1.2
    t = np.linspace(0, 2, 9)
    lengths = np.stack([1.2 + 0.9 * t, np.full_like(t, rho2)], axis=1)
    result = dgpsolver.track(bar_robot(b, c, rho2), (t, lengths))
    expected = (slack_length(b, c, rho2) - 1.2) / 0.9
    slack = [e for e in result.events if e.kind == "slack"]
    assert len(slack) == 1 and slack[0].cable == 0
    assert abs(slack[0].t - expected) < 1e-8
    # the row of the event sits in time order between the samples, with cable 1 slack
    k = int(np.flatnonzero(result.event == result.events.index(slack[0]))[0])
    assert result.t[k - 1] < result.t[k] < result.t[k + 1] and result.sample[k] == -1
    assert list(result.taut[k]) == [False, True] and result.tensions[k, 0] == 0
    assert abs(result.tensions[k, 1] - 10.0) < 1e-9
    assert len(result.samples) == 9 and result.complete
    assert [e.kind for e in result.events] == ["start", "slack", "end"]


def _same_pose(conf, position, quaternion, scale):
    if np.max(np.abs(conf.position - position)) > 1e-8 * scale:
        return False
    if conf.quaternion is None:  # one taut cable: the rotation about the cable is free
        return True
    q = np.asarray(conf.quaternion)
    return min(np.max(np.abs(q - quaternion)), np.max(np.abs(q + quaternion))) < 1e-8


def test_tracked_configurations_are_stable_feasible_equilibria_of_full_solves():
    robot = dgpsolver.read_config(EXAMPLES / "table_5_3.txt").robot
    to = np.array([16.0, 14.5, 12.0, 13.5])
    path = straight(robot.lengths, to, 8)
    result = dgpsolver.track(robot, path, stride=4)
    assert result.complete
    scale = float(np.mean(robot.lengths))
    for k in (0, 4, 8):
        row = int(result.samples[k])
        at = Robot(a=robot.a, b=robot.b, g=robot.g, load=robot.load, lengths=path.lengths[k])
        feasible = dgpsolver.solve(at).configurations(min_flag=1)
        match = [c for c in feasible if _same_pose(c, result.positions[row], result.quaternions[row], scale)]
        assert len(match) == 1, f"sample {k}: the tracked pose is not a feasible equilibrium of the full solve"
        assert list(np.flatnonzero(result.taut[row])) == list(match[0].group)
        assert np.allclose(result.tensions[row], match[0].tensions, rtol=1e-7, atol=1e-7 * 10)
        assert result.other_stable[row] == len(feasible) - 1
    assert np.all(result.other_stable[[r for r in range(len(result.t)) if result.sample[r] not in (0, 4, 8)]] == -1)


def test_same_result_with_one_and_two_threads():
    path = (np.linspace(0, 1, 6), np.stack([np.linspace(1.2, 3.0, 6), np.linspace(1.2, 1.1, 6)], axis=1))
    one = dgpsolver.track(bar_robot(), path, stride=2, threads=1).to_json()
    two = dgpsolver.track(bar_robot(), path, stride=2, threads=2).to_json()
    assert one == two


# ---- trajectory files ------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, line, words",
    [
        ("t,rho_1,rho_2\n0,1,1\n0,1.1,1\n", 3, "does not increase"),
        ("t,rho_1,rho_2\n0,1,1\n1,1.1\n", 3, "2 columns"),
        ("t,rho_1,rho_2\n0,1,1\n1,nan,1\n", 3, "rho_1 is nan"),
        ("t,rho_1,rho_2\n0,1,1\n1,1,-2\n", 3, "rho_2 is -2"),
        ("t,rho_1,rho_2\n# a comment\n0,1,1\n1,1,0\n", 4, "rho_2 is 0"),
        ("t,rho_1,rho_2\n0,1,1\ninf,1,1\n", 3, "not a finite number"),
        ("t,rho_1,rho_2\n0,1,x\n", 2, "not a number"),
        ("time,l1,l2\n0,1,1\n", 1, "header"),
    ],
)
def test_bad_trajectory_lines(text, line, words):
    with pytest.raises(ValueError) as err:
        parse_trajectory(text, "traj.csv", cables=2)
    assert str(err.value).startswith(f"traj.csv:{line}: ") and words in str(err.value)


def test_empty_and_wrong_cable_count():
    with pytest.raises(ValueError, match=r"^traj.csv: empty trajectory"):
        parse_trajectory("# nothing\n\n", "traj.csv")
    with pytest.raises(ValueError, match=r"^traj.csv:1: the header names 3"):
        parse_trajectory("t,rho_1,rho_2,rho_3\n0,1,1,1\n", "traj.csv", cables=2)
    traj = parse_trajectory("# c\nt, rho_1, rho_2  # header\n0, 1, 2\n1.5, 1, 3 # end\n", "x")
    assert traj.t.tolist() == [0, 1.5] and traj.lengths.tolist() == [[1, 2], [1, 3]]


# ---- the command -------------------------------------------------------------------------


@pytest.fixture
def config(tmp_path):
    return write_bar(tmp_path, "robot.txt")


def test_cli_writes_the_folder(config, tmp_path, capsys):
    traj = tmp_path / "traj.csv"
    traj.write_text(BAR_HEADER + bar_samples(np.linspace(0, 2, 5)))
    out = tmp_path / "out"
    assert main(["track", str(config), str(traj), "-o", str(out), "--stride", "2"]) == 0
    printed = capsys.readouterr().out
    assert "slack 1" in printed and "5 samples, 1 event(s) (1 slack)" in printed
    assert sorted(os.listdir(out)) == ["events.csv", "timeline.csv", "track.json"]
    timeline = (out / "timeline.csv").read_text().splitlines()
    assert timeline[0] == "t,x,y,z,q0,q1,q2,q3,tau_1,tau_2,taut,margin,event,other_stable,before_jump"
    assert len(timeline) == 1 + 5 + 1  # samples and the slack event
    assert timeline[1].split(",")[-3:] == ["start", "0", ""]
    assert timeline[-1].split(",")[-3:] == ["end", "0", ""] and ",2," in timeline[-1]  # taut: cable 2 alone
    doc = json.loads((out / "track.json").read_text())
    assert doc["format"] == "dgpsolver-track" and [e["kind"] for e in doc["events"]] == ["start", "slack", "end"]
    assert doc["events"][1]["cable"] == 1
    events = (out / "events.csv").read_text().splitlines()
    assert events[0] == "t,kind,cable,taut_before,taut_after,description" and len(events) == 4


def test_cli_short_form_and_json(config, capsys):
    assert main(["track", str(config), "--to", "3,1.2", "--steps", "4", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len([r for r in doc["rows"] if r["sample"] is not None]) == 5
    assert doc["rows"][-1]["taut"] == [2]


@pytest.mark.parametrize(
    "text, where",
    [
        ("t,rho_1,rho_2\n0,1.2,1.2\n0,1.3,1.2\n", ":3: "),
        ("t,rho_1,rho_2\n0,1.2,1.2\n1,1.3\n", ":3: "),
        ("t,rho_1,rho_2\n0,1.2,1.2\n1,1.3,inf\n", ":3: "),
        ("t,rho_1,rho_2\n0,1.2,1.2\n1,0,1.2\n", ":3: "),
        ("", ": empty"),
    ],
)
def test_cli_bad_trajectory(config, tmp_path, capsys, text, where):
    traj = tmp_path / "traj.csv"
    traj.write_text(text)
    out = tmp_path / "out"
    assert main(["track", str(config), str(traj), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"dgpsolver: error: {traj}{where}")
    assert not out.exists()


def test_unreachable_lengths_stop_with_exit_3(config, tmp_path, capsys):
    # the anchors are 2 apart, the bar 0.4 wide: below 0.8 each the cables cannot reach
    out = tmp_path / "out"
    assert main(["track", str(config), "--to", "0.6,0.6", "--steps", "10", "-o", str(out)]) == 3
    printed = capsys.readouterr().out
    assert "lost" in printed
    doc = json.loads((out / "track.json").read_text())
    assert doc["complete"] is False and doc["events"][-1]["kind"] == "lost"
    # what was computed is kept: the samples before the loss
    samples = [r for r in doc["rows"] if r["sample"] is not None]
    assert 1 <= len(samples) < 11
    assert all(r["t"] <= doc["events"][-1]["t"] for r in doc["rows"])


def test_jump_lands_where_an_independent_constrained_minimisation_goes():
    """A path of the Table 5.4 robot through a fold: from the fold point, perturbed along the
    event's direction, SLSQP minimises U = -F.x_G under |A_i - B_i| <= rho_i; the platform
    must land at that minimum."""
    from scipy.optimize import minimize
    from scipy.spatial.transform import Rotation

    robot = dgpsolver.read_config(EXAMPLES / "table_5_4.txt").robot
    to = np.array([18.851, 17.296, 17.404, 14.748, 11.256])
    path = straight(robot.lengths, to, 30)
    result = dgpsolver.track(robot, path)
    jumps = [e for e in result.events if e.kind == "jump"]
    assert len(jumps) == 1 and result.complete
    jump = jumps[0]
    fold = jump.fold
    landing = int(np.flatnonzero(result.event == result.events.index(jump))[0])
    s = (jump.t - path.t[0]) / (path.t[-1] - path.t[0])
    rho = path.lengths[0] + (path.lengths[-1] - path.lengths[0]) * s
    scale = float(np.mean(path.lengths[0]))
    # the fold is a fold: the margin of the branch falls to zero just before it
    before = landing - 1
    assert result.t[before] < jump.t and 0 < result.margin[before] < 0.5 * result.margin[0]
    assert np.all(np.diff(result.margin[before - 3 : before + 1]) < 0)
    r0 = Rotation.from_quat(np.roll(fold.quaternion, -1))  # scipy: scalar last
    b = robot.b - robot.g

    def pose(y):
        return y[:3], Rotation.from_rotvec(y[3:]) * r0

    def energy(y):
        return -float(robot.load @ y[:3]) / (np.linalg.norm(robot.load) * scale)

    def slack(y):  # rho_i^2 - |A_i - B_i|^2 >= 0, in units of the mean length
        x, r = pose(y)
        d = robot.a - (x + r.apply(b))
        return (rho**2 - np.sum(d**2, axis=1)) / scale**2

    # SLSQP starts 1 % and 3 % of the mean length along the unstable direction: nearer, the
    # slope at the degenerate fold point is below its stopping test and it stays there
    for eps in (1e-2, 3e-2):
        y0 = np.concatenate([fold.position + eps * scale * fold.direction[:3], eps * fold.direction[3:]])
        found = minimize(
            energy,
            y0,
            method="SLSQP",
            constraints=[{"type": "ineq", "fun": slack}],
            options={"ftol": 1e-15, "maxiter": 2000},
        )
        assert found.success, found.message
        x, r = pose(found.x)
        assert np.max(np.abs(x - result.positions[landing])) < 1e-5 * scale
        q = np.roll(r.as_quat(), 1)
        assert (
            min(np.max(np.abs(q - result.quaternions[landing])), np.max(np.abs(q + result.quaternions[landing]))) < 1e-4
        )
    # a real jump: far from where it left
    assert np.linalg.norm(result.positions[landing] - fold.position) > 0.1 * scale
    # the cables left taut at the minimum are the landing's taut set
    assert set(np.flatnonzero(slack(found.x) < 1e-9)) == set(np.flatnonzero(result.taut[landing]))
    # timeline.csv has the pose where the branch ended just before the landing's row (a step
    # when plotted, not a steep line), marked before_jump, with the tensions that hold it
    rows = list(csv.DictReader(io.StringIO(result.timeline_csv())))
    assert len(rows) == len(result.t) + 1 and sum(r["before_jump"] == "1" for r in rows) == 1
    k = next(i for i, r in enumerate(rows) if r["before_jump"] == "1")
    fold_row, landed = rows[k], rows[k + 1]
    assert float(fold_row["t"]) == jump.t == float(landed["t"]) and landed["event"] == "jump"
    assert fold_row["event"] == fold_row["margin"] == "" and landed["before_jump"] == ""
    assert np.allclose([float(fold_row[c]) for c in ("x", "y", "z")], fold.position, rtol=1e-14)
    assert np.allclose([float(fold_row[f"q{i}"]) for i in range(4)], fold.quaternion, rtol=1e-14)
    assert fold_row["taut"] == ",".join(str(i + 1) for i in jump.taut_before)
    tau = np.array([float(fold_row[f"tau_{i + 1}"]) for i in range(robot.cables)])
    # an equilibrium: the tensions balance the load and its moment (conftest's check), and
    # they continue those of the branch (the last sample before the fold)
    r0 = Rotation.from_quat(np.roll(fold.quaternion, -1)).as_matrix()
    arms = (robot.b - robot.g) @ r0.T
    along = robot.a - (fold.position + arms)
    units = along / np.linalg.norm(along, axis=1)[:, None]
    force = (tau[:, None] * units).sum(axis=0) + robot.load
    moment = np.cross(arms, tau[:, None] * units).sum(axis=0)
    assert np.linalg.norm(force) < 1e-9 * np.linalg.norm(robot.load)
    assert np.linalg.norm(moment) < 1e-9 * np.linalg.norm(robot.load) * scale
    assert np.all(tau[list(jump.taut_before)] > 0) and np.all(np.delete(tau, list(jump.taut_before)) == 0)
    assert np.max(np.abs(tau - result.tensions[before])) < 0.5


def test_cli_plots(config, tmp_path):
    out = tmp_path / "out"
    assert main(["track", str(config), "--to", "3,1.2", "--steps", "6", "-o", str(out), "--plot"]) == 0
    assert sorted(os.listdir(out)) == [
        "events.csv",
        "timeline.csv",
        "timeline.png",
        "track.gif",
        "track.html",
        "track.json",
    ]
    assert main(["track", str(config), "--to", "3,1.2", "--plot"]) == 2


def test_start_from_a_chosen_configuration(tmp_path, capsys):
    """--start I is conf I of the solve's table; unstable ones are refused."""
    robot = dgpsolver.read_config(EXAMPLES / "table_5_3.txt").robot
    confs = dgpsolver.solve(robot).configurations()
    path = straight(robot.lengths, robot.lengths * 1.001, 1)
    stable = [i for i, c in enumerate(confs) if c.flag == 1]
    unstable = [i for i, c in enumerate(confs) if c.flag != 1]
    assert len(stable) >= 2 and unstable
    for i in stable:
        result = dgpsolver.track(robot, path, start=i)
        assert np.max(np.abs(result.positions[0] - confs[i].position)) < 1e-9
    with pytest.raises(ValueError, match="not stable and feasible"):
        dgpsolver.track(robot, path, start=unstable[0])
    assert (
        main(
            [
                "track",
                str(EXAMPLES / "table_5_3.txt"),
                "--to",
                "15,15.5,11.3,13",
                "--steps",
                "1",
                "--start",
                str(unstable[0] + 1),
            ]
        )
        == 2
    )
    assert "not stable and feasible" in capsys.readouterr().err
