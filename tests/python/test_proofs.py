"""Proofs of completeness: the engine's certificates (Krawczyk's test in ball arithmetic) and
each group's verdict in the Python objects, result.json, the Summary files, the printed
tables, --require-proof of solve, taut and study, and study folders written before them."""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path
from unittest import mock

import dgpsolver
import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import EXAMPLES, run_cli, solve_once
from dgpsolver import DgpResult, read_config, solve_taut
from dgpsolver.io.output import parse_solution_line
from dgpsolver.study import StudyFolder, load_study, run_study
from dgpsolver.study.derived import PROOF_COLUMNS

TABLE_5_3 = EXAMPLES / "table_5_3.txt"
NEW_GROUP_KEYS = ("proven_complete", "verdict")
NEW_CONFIGURATION_KEYS = ("certified", "real_certified", "box_radius")


def table_5_3():
    return solve_once(read_config(TABLE_5_3).robot)


def not_proven(result: DgpResult, name: str) -> DgpResult:
    """The result with group `name` complete but not proven (as when a solution's box fails)."""
    groups = tuple(
        dataclasses.replace(g, proven_complete=False, verdict="complete, not proven (1 of 24 not certified: a test)")
        if g.name == name
        else g
        for g in result.groups
    )
    return dataclasses.replace(result, groups=groups)


# ---- the Python objects ---------------------------------------------------------------


def test_table_5_3_every_group_proven_complete_and_every_real_configuration_certified():
    result = table_5_3()
    assert result.proven_complete and result.not_proven == []
    assert len(result.groups) == 15
    for g in result.groups:
        assert g.complete and g.proven_complete and g.status == "proven complete", g.name
        assert g.verdict == ("proven complete (closed form)" if len(g.group) == 1 else "proven complete"), g.name
    confs = result.configurations(min_flag=-2)
    assert len(confs) == 114  # 110 listed in the files, and the inverted one-cable configurations
    assert all(c.certified and c.real_certified for c in confs)


def test_a_solve_without_certificates_finds_the_same_equilibria_and_proves_nothing():
    robot = read_config(TABLE_5_3).robot
    proven, plain = solve_once(robot, sizes=[3]), dgpsolver.solve(robot, sizes=[3], certify=False)
    assert [g.name for g in plain.groups] == [g.name for g in proven.groups] == ["3-123", "3-124", "3-134", "3-234"]
    for a, b in zip(proven.groups, plain.groups):
        assert a.proven_complete and b.complete and not b.proven_complete, b.name
        assert b.verdict == "complete, not proven (certification off)" and b.status == "complete, not proven"
        assert (b.found, b.complex, b.real) == (a.found, a.complex, a.real), b.name
        np.testing.assert_allclose(
            [c.position for c in b.configurations], [c.position for c in a.configurations], atol=1e-9
        )
        assert all(c.certified for c in a.configurations) and not any(c.certified for c in b.configurations)
    assert not plain.proven_complete
    with pytest.raises(ValueError, match="certify must be True or False, got 1"):
        dgpsolver.solve(robot, sizes=[2], certify=1)


def test_taut_solution_sets_carry_their_certificates():
    robot = read_config(TABLE_5_3).robot
    r = solve_taut(robot, group=[0, 2, 3])
    s = r.solutions
    assert r.proven_complete and r.verdict == "proven complete" and r.complete
    assert r.certified == r.found == len(s) == 156
    assert s.certified.dtype == bool and s.real_certified.dtype == bool and s.box_radius.dtype == np.float64
    assert s.certified.all() and list(s.not_certified) == [None] * len(s)
    # a real solution is proven real, a complex one is not
    np.testing.assert_array_equal(s.real_certified, s.is_real)
    assert np.all(np.isfinite(s.box_radius)) and np.all(s.box_radius < 1e-6) and np.all(s.box_radius > 0)
    real = s.real()
    assert len(real) == 12 and real.certified.all() and real.real_certified.all()
    np.testing.assert_array_equal(real.box_radius, s.box_radius[s.is_real])
    first = s.select(np.arange(len(s)) < 3)
    assert len(first) == 3 and len(first.box_radius) == len(first.not_certified) == 3
    assert "certified: 156 of 156 solutions" in r.summary() and "verdict: proven complete" in r.summary()


def test_two_cables_count_the_zero_tension_solutions_among_the_certified():
    r = solve_taut(read_config(EXAMPLES / "table_5_2.txt").robot)
    assert (r.found, r.found_zero_tension, r.certified) == (24, 16, 40)
    assert r.proven_complete and r.zero_tension.certified.all()


def test_result_json_round_trip_keeps_the_certificates():
    result = table_5_3()
    doc = json.loads(result.to_json())
    assert doc["proven_complete"] is True
    for gd in doc["groups"]:
        assert gd["proven_complete"] is True and gd["verdict"].startswith("proven complete")
        for c in gd["configurations"]:
            assert c["certified"] is True and c["real_certified"] is True and "box_radius" in c
    back = DgpResult.from_json(result.to_json())
    assert back.proven_complete
    for a, b in zip(back.groups, result.groups):
        assert (a.proven_complete, a.verdict) == (b.proven_complete, b.verdict)
        assert [(c.certified, c.real_certified, c.box_radius) for c in a.configurations] == [
            (c.certified, c.real_certified, c.box_radius) for c in b.configurations
        ]


def strip_certificates(doc: dict) -> dict:
    """A result.json document as written before certificates."""
    doc = json.loads(json.dumps(doc))
    doc.pop("proven_complete")
    for gd in doc["groups"]:
        for key in NEW_GROUP_KEYS:
            del gd[key]
        for c in gd["configurations"]:
            for key in NEW_CONFIGURATION_KEYS:
                del c[key]
    return doc


def test_old_result_json_without_certificates_still_reads(tmp_path):
    old = strip_certificates(table_5_3().to_dict())
    back = DgpResult.from_json(json.dumps(old))
    assert back.complete and not back.proven_complete and len(back.not_proven) == 15
    assert all(g.verdict == "" and g.status == "complete, not proven" for g in back.groups)
    assert all(
        not c.certified and not c.real_certified and c.box_radius is None for c in back.configurations(min_flag=-2)
    )
    back.write(str(tmp_path / "again"))
    assert "verdict: complete, not proven (no certificates)" in (tmp_path / "again" / "2-12" / "Summary").read_text()
    assert "proven complete: 0 of 15 groups" in (tmp_path / "again" / "Summary").read_text()


# ---- dgpsolver solve ------------------------------------------------------------------


def test_solve_require_proof_on_table_5_3(tmp_path):
    folder = tmp_path / "out"
    with mock.patch("dgpsolver.dgp.cli.solve", solve_once):
        code, out, err = run_cli("solve", str(TABLE_5_3), "-o", str(folder), "--quiet", "--require-proof")
    assert (code, err) == (0, "")
    assert "verdict: every group proven complete (15 of 15): no equilibrium is missing" in out
    header = next(line for line in out.splitlines() if line.startswith("taut cables"))
    assert header.split()[-2:] == ["proven", "complete"]
    doc = json.loads((folder / "result.json").read_text())
    assert doc["proven_complete"] is True
    for gd in doc["groups"]:
        assert all(key in gd for key in NEW_GROUP_KEYS)
        for c in gd["configurations"]:
            assert all(key in c for key in NEW_CONFIGURATION_KEYS) and c["certified"] and c["real_certified"]
    summary = (folder / "Summary").read_text().splitlines()
    assert summary[2] == "proven complete: 15 of 15 groups (each group's verdict in its Summary)"
    assert summary[-1].split()[0] == "total"  # the totals stay the last line
    group = (folder / "3-134" / "Summary").read_text().splitlines()
    assert group[-2:] == ["certified real solutions: 12 of 12 (12 proven real)", "verdict: proven complete"]
    assert (folder / "1-1" / "Summary").read_text().endswith("verdict: proven complete (closed form)\n")
    # the solution lines keep their fields
    for line in (folder / "3-134" / "RealSols").read_text().splitlines():
        assert parse_solution_line(line, 3)["flag"] >= -2


def short_config(tmp_path: Path) -> Path:
    """The Table 5.2 robot with three steps per path: its 2-cable group cannot be complete."""
    path = tmp_path / "short.txt"
    path.write_text((EXAMPLES / "table_5_2.txt").read_text().replace("CONFIG\n", "CONFIG\nMaxNumberSteps: 3;\n"))
    return path


def test_solve_require_proof_exits_3_when_a_group_cannot_be_proven(tmp_path):
    config = short_config(tmp_path)
    code, out, err = run_cli(
        "solve", str(config), "--method", "parameter", "-o", str(tmp_path / "out"), "--quiet", "--require-proof"
    )
    assert code == 3
    lines = err.splitlines()
    assert lines[0] == "dgpsolver: --require-proof: 1 of 3 group(s) not proven complete"
    assert len(lines) == 2 and lines[1].startswith("dgpsolver: --require-proof: 2-12: INCOMPLETE (")
    assert "verdict: 2 of 3 groups proven complete; not proven:" in out
    # the files are written all the same
    doc = json.loads((tmp_path / "out" / "result.json").read_text())
    assert doc["proven_complete"] is False
    assert [(g["name"], g["proven_complete"]) for g in doc["groups"]] == [("1-1", True), ("1-2", True), ("2-12", False)]
    assert "verdict: INCOMPLETE" in (tmp_path / "out" / "2-12" / "Summary").read_text()
    assert "not proven: 2-12" in (tmp_path / "out" / "Summary").read_text()


def test_solve_require_proof_fails_a_complete_group_not_proven_and_changes_nothing_else(tmp_path):
    result = not_proven(table_5_3(), "2-24")
    outputs = {}
    for flag in ([], ["--require-proof"]):
        with mock.patch("dgpsolver.dgp.cli.solve", lambda *a, **k: result):
            folder = tmp_path / f"out{len(flag)}"
            outputs[len(flag)] = run_cli("solve", str(TABLE_5_3), "-o", str(folder), "--quiet", *flag)
    (code0, out0, err0), (code1, out1, err1) = outputs[0], outputs[1]
    assert (code0, err0) == (0, "") and code1 == 3
    assert out1.replace("out1", "out0") == out0
    assert "  2-24  complete, not proven (1 of 24 not certified: a test)" in out0
    assert err1.splitlines() == [
        "dgpsolver: --require-proof: 1 of 15 group(s) not proven complete",
        "dgpsolver: --require-proof: 2-24: complete, not proven (1 of 24 not certified: a test)",
    ]
    for name in ("Summary", "result.json", "2-24/Summary", "2-24/RealSols"):
        assert (tmp_path / "out0" / name).read_text() == (tmp_path / "out1" / name).read_text()
    # --json: the document on stdout, the lines on stderr
    with mock.patch("dgpsolver.dgp.cli.solve", lambda *a, **k: result):
        code, out, err = run_cli("solve", str(TABLE_5_3), "--json", "--quiet", "--require-proof")
    assert code == 3 and json.loads(out)["proven_complete"] is False and "2-24: complete, not proven" in err


# ---- dgpsolver taut -------------------------------------------------------------------


def test_taut_require_proof(tmp_path):
    code, out, err = run_cli("taut", str(EXAMPLES / "table_5_3.json"), "--group", "1,3,4", "--require-proof")
    assert (code, err) == (0, "")
    assert "verdict: proven complete" in out and "certified: 156 of 156 solutions" in out
    header = next(line for line in out.splitlines() if line.lstrip().startswith("conf"))
    assert header.split()[-1] == "certificate"
    rows = out.split("real solutions: 12\n")[1].splitlines()[1:]
    assert len(rows) == 12 and all(r.split()[-1] == "real" for r in rows)
    code, out, err = run_cli("taut", str(EXAMPLES / "table_5_3.json"), "--group", "1,3,4", "--json")
    group = json.loads(out)["groups"][0]
    assert (group["certified"], group["proven_complete"], group["verdict"]) == (156, True, "proven complete")
    assert all(s["certified"] and s["not_certified"] is None and 0 < s["box_radius"] < 1e-6 for s in group["solutions"])


def test_taut_require_proof_exits_3_when_not_proven():
    real = solve_taut(read_config(EXAMPLES / "table_5_2.txt").robot)
    unproven = dataclasses.replace(
        real, proven_complete=False, verdict="complete, not proven (1 of 40 not certified: a test)"
    )
    with mock.patch("dgpsolver.taut.cli.solve_taut", lambda *a, **k: unproven):
        assert run_cli("taut", str(EXAMPLES / "table_5_2.json"))[0] == 0
        code, out, err = run_cli("taut", str(EXAMPLES / "table_5_2.json"), "--require-proof")
    assert code == 3 and "verdict: complete, not proven (1 of 40 not certified: a test)" in out
    assert err == (
        "dgpsolver: --require-proof: group 1,2 is not proven complete:"
        " complete, not proven (1 of 40 not certified: a test)\n"
    )


# ---- dgpsolver study ------------------------------------------------------------------

SMALL = dict(samples=3, seed=5, sizes=[2])


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    return run_study(tmp_path_factory.mktemp("proof") / "study", workers=1, **SMALL)


def test_study_rows_count_the_groups_by_verdict(reference):
    rows = reference.table.to_pylist()
    assert len(rows) == 3 * 15
    for r in rows:  # a 2-cable robot has one group of two taut cables
        assert (r["groups_proven"], r["groups_unproven"], r["groups_incomplete"]) == (1, 0, 0)
    assert reference.not_proven == 0 and reference.not_proven_samples() == []
    assert reference.proof_table() == {
        2: {
            "robots": 45,
            "proven complete": 45,
            "complete, not proven": 0,
            "incomplete": 0,
            "unknown": 0,
            "robots proven": 45,
        }
    }
    text = reference.text()
    assert text.splitlines()[-1] == (
        "  2-2 CDPRs: 45 robots, 45 with every group proven complete; groups: 45 proven"
        " complete, 0 complete but not proven, 0 incomplete"
    )


def test_study_rows_of_a_not_proven_group():
    from dgpsolver.study.derived import solve_sample
    from dgpsolver.study.sampling import RobotSource

    robot = RobotSource(sampler=None, robots=None, seed=5).robot(0)
    with mock.patch("dgpsolver.study.derived.solve", lambda *a, **k: not_proven_sample(robot, "2-13")):
        rows = solve_sample(robot, 0, [2, 3])
    by_name = {c: (p, u, i) for c, p, u, i in zip(rows["cables"], *(rows[k] for k in PROOF_COLUMNS))}
    assert by_name["2-13"] == (0, 1, 0) and by_name["2-12"] == (1, 0, 0)
    assert by_name["3-123"] == (3, 1, 0) and by_name["3-245"] == (4, 0, 0)


def not_proven_sample(robot, name):
    import dgpsolver

    return not_proven(dgpsolver.solve(robot.dimensionless(), sizes=[2, 3]), name)


# `dgpsolver study FOLDER` options: SMALL's study (three samples), proofs required
SMALL_STUDY = ("--samples", "3", "--seed", "5", "--sizes", "2", "--quiet", "--no-plots", "--require-proof")


def test_cli_study_require_proof(tmp_path):
    code, out, err = run_cli("study", str(tmp_path / "s"), *SMALL_STUDY)
    assert (code, err) == (0, "")
    assert "Proof of completeness" in out and "45 with every group proven complete" in out
    with open(tmp_path / "s" / "tables.csv", encoding="utf-8") as f:
        proof = [r for r in csv.DictReader(f) if r["table"] == "proof"]
    assert [(r["row"], r["count"], r["total"]) for r in proof] == [
        ("groups proven complete", "45", "45"),
        ("groups complete, not proven", "0", "45"),
        ("groups incomplete", "0", "45"),
        ("groups unknown", "0", "45"),
    ]


def test_study_folder_written_before_certificates_resumes(tmp_path, reference):
    folder = tmp_path / "study"
    run_study(folder, workers=1, samples=2, seed=5, sizes=[2])
    store = StudyFolder(folder)
    for part in store.part_files():  # as an older version wrote them: no proof columns
        pq.write_table(pq.read_table(part).drop(PROOF_COLUMNS), part)
    old = load_study(str(folder))
    assert old.table.column("groups_proven").null_count == old.table.num_rows == 30
    assert old.not_proven == 30 and old.not_proven_samples() == [0, 1]
    assert old.proof_table()[2]["unknown"] == 30 and old.proof_table()[2]["proven complete"] == 0
    assert "30 unknown (rows written before certificates)" in old.text()
    # resumed: the new sample gets the columns, the old rows stay unknown
    code, _out, err = run_cli("study", str(folder), *SMALL_STUDY)
    assert code == 3
    assert err == (
        "dgpsolver: --require-proof: 2 of 3 sample(s) have a group not proven complete"
        " (30 derived robot(s)): samples 0, 1\n"
    )
    resumed = load_study(str(folder))
    assert resumed.not_proven_samples() == [0, 1]
    assert resumed.table.drop(PROOF_COLUMNS).equals(reference.table.drop(PROOF_COLUMNS))
    # --resolve-unproven solves the old samples again: then every group is proven
    code, _out, err = run_cli("study", str(folder), *SMALL_STUDY, "--resolve-unproven")
    assert (code, err) == (0, "")
    assert load_study(str(folder)).table.equals(reference.table)
