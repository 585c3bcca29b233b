"""The search for robots with many real solutions (Dietmaier's algorithm), on small budgets.

Every claim is checked against an independent computation: first-order decrease of the
imaginary-part distance against the LP's prediction, real solutions against full solves of
the robot from scratch, the reduced frame against the original robot's solutions.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import DATA, EXAMPLES
from dgpsolver import Robot, read_config, solve_taut
from dgpsolver import search as rs
from dgpsolver.cli import main
from dgpsolver.search import cli as search_cli
from dgpsolver.search import confirmation
from dgpsolver.search.distances import _aligned
from dgpsolver.search.run import _best_robot_search


def _real_poses(robot: Robot, method: str = "parameter", seed: int = 5) -> np.ndarray:
    result = solve_taut(robot, method=method, seed=seed)
    assert result.complete
    real = result.solutions.real()
    return np.hstack([real.position, real.quaternion])


def _same_sets(u: np.ndarray, v: np.ndarray) -> bool:
    return len(u) == len(v) and all(np.min(rs.pose_distance(np.tile(x, (len(v), 1)), v)) < 1e-6 for x in u)


def test_reduced_frame_is_the_same_robot():
    # thesis Table 4.4 robot (3 cables): moved to the frames of section 4.3.1 and scaled,
    # it has the same real equilibria up to that rigid motion and scale
    robot = Robot.from_json(EXAMPLES / "table_4_4.json")
    p = rs.reduce_robot(robot)
    assert len(p) == rs.parameter_count(3) == 13
    original = solve_taut(robot, seed=5)
    reduced = solve_taut(rs.reduced_robot(3, p), seed=5)
    assert original.complete and reduced.complete
    assert len(original.solutions.real()) == len(reduced.solutions.real())
    # distances between the anchors are invariant
    r = rs.reduced_robot(3, p)
    scale = robot.lengths[0]
    for pts, new in ((robot.a, r.a), (robot.b, r.b)):
        d0 = np.linalg.norm(pts[:, None] - pts[None], axis=2) / scale
        assert np.allclose(np.linalg.norm(new[:, None] - new[None], axis=2), d0, atol=1e-12)
    assert np.allclose(r.lengths, robot.lengths / scale)


def _state(m: int, seed: int) -> rs.SearchState:
    return rs.new_state(m, seed)


def test_lp_step_decreases_the_imaginary_distance_to_first_order():
    state = _state(3, 11)
    p, z = np.array(state.p), state.z
    real = rs.real_mask(z)
    pairs = rs.conjugate_pairs(z, real)
    h, _ = min(pairs, key=lambda hk: rs.imaginary_distance(z[hk[0]]))
    j = rs.sensitivities(3, p, z)
    objective = rs.imaginary_gradient(z[h], j[h])
    errors = []
    for dp_max in (1e-5, 1e-6):
        dp = rs.lp_step(objective, np.zeros((0, len(p))), rs.parameter_bounds(3, p, dp_max))
        assert dp is not None and np.abs(dp).max() <= dp_max * (1 + 1e-12)
        predicted = float(objective @ dp)  # (2.34)
        assert predicted < 0
        out = rs.newton(3, p + dp, z + j @ dp)
        assert out["converged"].all() and rs.all_distinct(out["z"])
        actual = rs.imaginary_distance(out["z"][h]) - rs.imaginary_distance(z[h])
        assert actual < 0
        errors.append(abs(actual - predicted) / abs(predicted))
    # first order: the relative error is small and shrinks in proportion to the step
    assert errors[0] < 0.05 and errors[1] < 0.2 * errors[0]


def test_split_turns_a_merged_pair_into_two_distinct_real_solutions():
    # a step of 1e-3 takes the closest complex pair of this robot across the fold: Newton
    # from the predicted points lands both on one real point; split_pair finds the two
    state = _state(3, 11)
    p, z = np.array(state.p), state.z
    real = rs.real_mask(z)
    h, k = min(rs.conjugate_pairs(z, real), key=lambda hk: rs.imaginary_distance(z[hk[0]]))
    j = rs.sensitivities(3, p, z)
    dp = rs.lp_step(rs.imaginary_gradient(z[h], j[h]), np.zeros((0, len(p))), rs.parameter_bounds(3, p, 1e-3))
    p_new = p + dp
    merged = rs.newton(3, p_new, (z + j @ dp)[[h, k]])["z"]
    assert rs.pose_distance(merged[0], merged[1]) < 1e-9
    two = rs.split_pair(3, p_new, z[h])
    assert len(two) == 2 and rs.pose_distance(two[0], two[1]) > 1e-3
    assert np.all(rs.real_mask(two.astype(complex)))
    others = rs.newton(3, p_new, (z + j @ dp)[[i for i in range(len(z)) if i not in (h, k)]])["z"]
    poses = np.vstack([others[rs.real_mask(others)], two])[:, : rs.POSE].real
    independent = _real_poses(rs.reduced_robot(3, p_new), seed=2)
    assert len(independent) == real.sum() + 2
    assert _same_sets(poses, independent)


def test_search_turns_a_pair_real():
    # 2 cables: run until a pair merges and splits; the two new real solutions are distinct
    # and, with all the others, exactly the real solutions of an independent full solve
    state = _state(2, 3)
    search = rs.Search(state)
    for _ in range(60):
        before = search.real
        search.step()
        if search.real > before:
            break
    else:
        pytest.fail("no pair became real in 60 iterations")
    z = state.z
    real = rs.real_mask(z)
    assert real.sum() == before + 2
    poses = z[real][:, : rs.POSE].real
    assert rs.all_distinct(z[real])
    robot = rs.reduced_robot(2, state.p)
    assert _same_sets(poses, _real_poses(robot, method="general", seed=9))


def test_no_real_solution_is_lost_across_accepted_steps():
    state = _state(3, 2)
    search = rs.Search(state)
    accepted = 0
    for _ in range(16):
        p_before, real_before = list(state.p), search.real
        search.step()
        if state.p == p_before:
            continue
        accepted += 1
        assert search.real >= real_before
        # the search's real solutions are those of an independent solve of the new robot
        z = state.z
        poses = z[rs.real_mask(z)][:, : rs.POSE].real
        assert _same_sets(poses, _real_poses(rs.reduced_robot(3, state.p), seed=accepted))
    assert accepted >= 8


def test_newton_does_not_take_a_flat_residual_for_a_solution():
    # Real points next to a complex pair that has almost merged (m = 5, a robot the search
    # reached): their residuals are ~1e-10, yet no real solution is there; the search had
    # counted them as a new real pair. Newton's updates do not vanish there, so they do not
    # converge, while the genuine real solutions of the same robot do.
    data = json.loads((DATA / "flat_residual_pair.json").read_text())
    m, p = data["m"], np.array(data["p"])
    flat = np.array([re for re, _ in data["flat"]]) + 1j * np.array([im for _, im in data["flat"]])
    genuine = np.array([re for re, _ in data["genuine"]]) + 1j * np.array([im for _, im in data["genuine"]])
    out = rs.newton(m, p, flat)
    assert np.all(out["residual"] < 1e-9) and np.all(out["update"] > 1e-6)
    assert not out["converged"].any()
    good = rs.newton(m, p, genuine)
    assert good["converged"].all() and good["is_real"].all()
    # the independent solve: nothing real near the flat points, the genuine ones found real
    z, complete = rs.solution_vectors(m, p, method="general", seed=3)
    assert complete
    for x in flat:
        d = rs.pose_distance(np.tile(x, (len(z), 1)), z)
        near = z[d < 1e-4]
        assert len(near) == 2 and not rs.real_mask(near).any()
    for x in genuine:
        d = rs.pose_distance(np.tile(x, (len(z), 1)), z)
        assert d.min() < 1e-8 and rs.real_mask(z[[int(np.argmin(d))]])[0]


def test_the_distance_matrix_is_the_pairwise_pose_distance():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(40, rs.POSE)) + 1j * rng.normal(size=(40, rs.POSE))
    x[5] = x[4] * np.r_[1, 1, 1, -1, -1, -1, -1]  # the same pose with -q
    x[6] = x[4] + 1e-7  # a pose next to it
    x[7:10] *= 1e4  # huge solutions
    i, j = np.triu_indices(len(x), 1)
    pairwise = rs.pose_distance(x[i], x[j])
    matrix = rs.pose_distance_matrix(x, x)[i, j]
    # Gram matrices lose ~1e-16 of the squared norms: ~1e-9 on the distances near zero
    assert np.allclose(matrix, pairwise, rtol=1e-6, atol=2e-9)
    assert rs.pose_distance_matrix(x, x)[4, 5] < 1e-12 < rs.pose_distance_matrix(x, x)[4, 6] < 1e-6
    absolute = rs.pose_distance_matrix(x, x, relative=False)[i, j]
    assert np.allclose(
        absolute,
        pairwise * (1 + np.maximum(np.linalg.norm(x[i], axis=1), np.linalg.norm(x[j], axis=1))),
        rtol=1e-6,
        atol=1e-4,
    )
    assert rs.all_distinct(np.delete(x, [5, 6], axis=0)) and not rs.all_distinct(x)


def test_a_pool_of_pairs_draws_among_the_shortest_and_keeps_its_pair():
    # eight conjugate pairs of S_h 1..8 (pair j: rows 2j, 2j + 1), on a 3-cable solution layout
    m, count = 3, 8
    z = np.zeros((2 * count, rs.POSE + m), dtype=complex)
    for j in range(count):
        z[2 * j, 0] = j + 1j * (j + 1)  # centres far apart, S_h = j + 1
        z[2 * j + 1] = np.conj(z[2 * j])
    pairs = [(2 * j, 2 * j + 1) for j in range(count)]
    rng = np.random.default_rng(0)
    pairs = [pairs[i] for i in rng.permutation(count)]  # the order of the list must not matter

    def choose(pool: int, seed: int = 1, iteration: int = 0, key=None, skipped=()) -> int:
        state = rs.SearchState(
            m=m,
            seed=seed,
            p=[],
            z_re=[],
            z_im=[],
            iteration=iteration,
            pair_key=key,
            skipped=[z[2 * j, : rs.POSE].real.tolist() for j in skipped],
        )
        h, k = rs.Search(state, rs.SearchOptions(pair_pool=pool))._choose_pair(z, pairs)
        assert k == h + 1
        return h // 2

    # the thesis' rule: the shortest pair, whatever pair was worked on before
    assert choose(1) == 0 and choose(1, key=[6, 7]) == 0 and choose(1, skipped=[0]) == 1
    # a pool of 3: every draw is one of the 3 shortest, and the draws do vary
    drawn = {choose(3, seed=seed, iteration=it) for seed in range(5) for it in range(10)}
    assert drawn == {0, 1, 2}
    assert {choose(3, iteration=it, skipped=[1]) for it in range(30)} == {0, 2, 3}
    # reproducible, and the current pair is kept while it is not given up
    assert choose(3, seed=4, iteration=7) == choose(3, seed=4, iteration=7)
    assert choose(3, key=[10, 11]) == 5
    assert choose(3, key=[10, 11], skipped=[5]) in {0, 1, 2}


def test_the_best_robot_is_the_best_separated_of_those_with_the_most_real_solutions():
    # four real solutions on the x axis, the closest two `gap` apart, and a complex pair
    m = 3

    def layout(gap: float, real: int = 4) -> np.ndarray:
        z = np.zeros((6, rs.POSE + m), dtype=complex)
        z[:, 3] = 1.0
        z[:4, 0] = [0.0, 1.0, 2.0, 2.0 + gap]
        z[4, 0], z[5, 0] = 5 + 1j, 5 - 1j
        z[4 - (4 - real) : 4, 1] += 0.5j  # real < 4: the last ones made complex
        return z

    state = rs.SearchState(m=m, seed=1, p=[0.0], z_re=[], z_im=[], history=[0])
    run = rs.Search(state)
    state.iteration = 3
    run._record(np.array([1.0]), layout(0.01))
    assert (state.best_real, state.best_p, state.best_iteration) == (4, [1.0], 3)
    assert np.isclose(state.best_separation, 0.01**2)
    state.iteration = 9
    run._record(np.array([2.0]), layout(0.2))  # as many, farther apart: kept
    assert (state.best_p, state.best_iteration) == ([2.0], 3)
    run._record(np.array([3.0]), layout(0.1))  # closer: not kept
    run._record(np.array([4.0]), layout(0.5, real=2))  # fewer real solutions
    assert (state.best_real, state.best_p) == (4, [2.0])
    assert state.p == [4.0]


def test_a_pool_of_pairs_takes_another_route_to_24_for_two_cables():
    shortest = rs.search(2, 300, seed=1, polish=0)
    pooled = rs.search(2, 300, seed=1, options=rs.SearchOptions(pair_pool=3), polish=0)
    assert shortest.best_real == pooled.best_real == 24
    assert pooled.history != shortest.history  # the same start, the pairs in another order
    assert rs.confirm(2, pooled.best_p).confirmed


def test_a_sacrifice_merges_the_closest_real_pair_and_keeps_the_best_robot():
    # from the 66-real record: its closest real pair is brought together until it merges
    p = rs.reduce_robot(read_config(EXAMPLES / "best_3_cables.txt").robot)
    state = rs.new_state(3, 3, p)
    run = rs.Search(state, rs.SearchOptions(sacrifices=1))
    real = rs.real_mask(state.z)
    assert run._start_sacrifice(state.z, real)
    u, v = state.sacrificing
    merged = 0.5 * (state.z[u, : rs.POSE].real + _aligned(state.z[u], state.z[v], state.z[v, : rs.POSE].real))
    for _ in range(50):
        run.step()
        if state.sacrifices:
            break
    assert state.sacrifices == 1 and state.sacrificing is None
    assert run.real == 64 and state.best_real == 66 and state.best_p == list(p)
    # an independent solve of the new robot counts the same, and the merged pair waits
    assert rs.confirm(3, state.p).real == 64
    assert np.allclose(state.skipped[0], merged, atol=1e-2)
    assert rs.conjugate_pairs(state.z, rs.real_mask(state.z)) is not None


def test_checkpoint_resume_reproduces_an_uninterrupted_run(tmp_path):
    whole = rs.search(2, 24, seed=4, polish=0)
    ck = str(tmp_path / "ck.json")
    rs.search(2, 10, seed=4, checkpoint=ck, polish=0)
    resumed = rs.search(2, 24, seed=4, checkpoint=ck, polish=0)
    assert resumed.history == whole.history
    assert resumed.best_p == whole.best_p
    with pytest.raises(ValueError, match="checkpoint of another run"):
        rs.search(2, 30, seed=5, checkpoint=ck)


def test_a_start_stops_when_its_best_count_stops_growing():
    # m = 3 from seed 2 gains real pairs in its first iterations, then waits longer than 3
    # iterations for the next one: the start stops exactly 3 iterations after its last new best
    patience = 3
    run = rs.search(3, 200, seed=2, options=rs.SearchOptions(patience=patience), polish=0)
    history = run.history
    reached = history.index(max(history))
    assert run.note == f"no new best in {patience} iterations"
    assert run.best_real == max(history) > history[0]
    assert len(history) - 1 == reached + patience == run.iterations
    # without the rule the same start goes on and its history begins the same way
    longer = rs.search(3, run.iterations + 5, seed=2, options=rs.SearchOptions(patience=0), polish=0)
    assert longer.history[: len(history)] == history and longer.iterations == run.iterations + 5


def test_a_chain_starts_each_run_from_the_best_robot_before_it(tmp_path):
    first = rs.search(3, 12, seed=2, polish=0)
    chain = rs.search_chain(3, 12, seeds=[2, 3], options=rs.SearchOptions(), verbose=False)
    assert chain[0].history == first.history
    # the second run begins where the first one's best robot is: its real solutions, counted
    # by the second run's own full solve, are the first run's best count
    assert first.best_real > first.history[0]
    assert chain[1].history[0] == chain[0].best_real  # seed 3 alone starts from a robot with 16
    assert chain[1].best_real >= chain[0].best_real
    # a chain stopped after its first run resumes as an uninterrupted one
    ck = str(tmp_path / "ck")
    rs.search_chain(3, 12, seeds=[2], checkpoint_dir=ck)
    resumed = rs.search_chain(3, 12, seeds=[2, 3], checkpoint_dir=ck)
    assert [r.history for r in resumed] == [r.history for r in chain]
    assert resumed[1].best_p == chain[1].best_p


def test_cli_two_cables_reaches_24_confirmed(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["search", "--cables", "2", "--budget", "300", "--seed", "1", "-o", str(out), "--quiet"])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "24 real solutions, confirmed" in text
    for name in ("best_robot.txt", "real_solutions.txt", "history.png", "summary.json"):
        assert (out / name).exists()
    # the written robot is a valid solve input, and independently has 24 real solutions
    robot = read_config(out / "best_robot.txt").robot
    assert len(_real_poses(robot, method="general", seed=3)) == 24
    assert main(["solve", str(out / "best_robot.txt"), "--quiet"]) == 0


def test_cli_bad_input(capsys):
    assert main(["search", "--cables", "7"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "2 to 6" in err
    assert main(["search", "--cables", "3", "--chain", "--starts", "2", "--workers", "2"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--workers must be 1" in err
    for option in ("--pair-pool", "--plateau"):
        assert main(["search", "--cables", "3", option, "0"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--pair-pool and --plateau at least 1" in err
    assert main(["search", "--cables", "3", "--near-parallel", "-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--near-parallel must be nonnegative" in err


def test_cli_passes_the_sacrifice_options_on(monkeypatch):
    class Captured(Exception):
        pass

    monkeypatch.setenv("DGPSOLVER_TRACEBACK", "1")  # main lets the unexpected exception through

    def capture(m, budget, seeds, options=None, **kwargs):
        raise Captured(options)

    monkeypatch.setattr(search_cli, "search_many", capture)
    with pytest.raises(Captured) as got:
        main(
            [
                "search",
                "--cables",
                "4",
                "--sacrifices",
                "7",
                "--plateau",
                "1000",
                "--pair-pool",
                "3",
                "--near-parallel",
                "50",
                "--parallel-height",
                "0.01",
                "0.2",
            ]
        )
    options = got.value.args[0]
    assert (options.sacrifices, options.plateau, options.pair_pool, options.parallel_samples) == (7, 1000, 3, 50)
    assert options.parallel_height == (0.01, 0.2)
    with pytest.raises(Captured) as got:
        main(["search", "--cables", "4", "--near-parallel", "50", "--parallel-height", "0.03"])
    assert got.value.args[0].parallel_height == (0.03, 0.03)


@pytest.mark.parametrize("height", [["0"], ["0.2", "0.1"], ["0.1", "0.2", "0.3"]])
def test_cli_rejects_a_bad_parallel_height(height, capsys):
    assert main(["search", "--cables", "4", "--near-parallel", "5", "--parallel-height", *height]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--parallel-height" in err


def test_near_parallel_height_sets_the_platform_anchors_spread_out_of_plane():
    def out_of_plane(height):
        # largest distance of a platform anchor from the plane fitted to all of them
        rng = np.random.default_rng(5)
        spreads = []
        for _ in range(20):
            b = rs.thesis_frame(6, rs.near_parallel_robot(6, rng, height)).b
            b = b - b.mean(0)
            spreads.append(np.abs(b @ np.linalg.svd(b)[2][2]).max())
        return np.array(spreads)

    assert out_of_plane((1e-3, 1e-3)).max() < 5e-3
    assert np.median(out_of_plane((0.3, 0.3))) > 5e-2
    ranged = out_of_plane((1e-3, 0.3))
    assert ranged.min() < 5e-3 < 5e-2 < ranged.max()
    with pytest.raises(ValueError, match="height"):
        rs.near_parallel_robot(4, np.random.default_rng(1), (0.2, 0.1))


def test_fragility_counts_the_perturbed_robots():
    # a tolerance far below any pair's separation keeps every real solution; the draws are
    # reproducible from the seed; a bad tolerance is refused
    p = rs.reduce_robot(read_config(EXAMPLES / "best_3_cables.txt").robot)
    tight = rs.fragility(3, p, 1e-11, samples=4, seed=3)
    assert tight.real == 66 and tight.incomplete == 0
    assert tight.counts == [66] * 4 and tight.kept == 1.0
    loose = rs.fragility(3, p, 1e-2, samples=4, seed=3)
    assert loose.counts == rs.fragility(3, p, 1e-2, samples=4, seed=3).counts
    assert all(c % 2 == 0 and 0 <= c <= 156 for c in loose.counts)
    with pytest.raises(ValueError, match="tolerance"):
        rs.fragility(3, p, -1.0)


def test_near_parallel_start_is_the_best_of_its_draws_and_near_a_parallel_robot():
    opts = rs.SearchOptions(parallel_samples=6)
    state = rs.new_state(4, 11, options=opts)
    assert state.p == rs.new_state(4, 11, options=opts).p  # reproducible from the seed
    p = np.array(state.p)
    robot = rs.thesis_frame(4, p)
    # close to a robot whose base anchors are its platform anchors moved rigidly, with equal
    # lengths (rho_1 = 1): Procrustes fit of B onto A
    a, b = robot.a - robot.a.mean(0), robot.b - robot.b.mean(0)
    u, _, vt = np.linalg.svd(b.T @ a)
    rotation = u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))]) @ vt
    misfit = np.abs(b @ rotation - a).max()
    top = rs.PARALLEL_PERTURBATION[1]
    assert misfit < 10 * top and np.abs(robot.lengths - 1.0).max() < 10 * top
    # its count is that of an independent solve, and no fewer than that of the first draw
    check = rs.confirm(4, p)
    assert check.confirmed and check.real == int(rs.real_mask(state.z).sum())
    first = rs.near_parallel_robot(4, np.random.default_rng(11))
    z, complete = rs.solution_vectors(4, first, method="general", seed=3)
    assert complete and check.real >= int(rs.real_mask(z).sum())


def test_trusted_step_is_shortened_and_none_is_trusted_where_solutions_coincide():
    import warnings
    from types import SimpleNamespace

    holder = SimpleNamespace(state=SimpleNamespace(trust=0.3))
    rng = np.random.default_rng(2)
    z = rng.standard_normal((4, 10)) + 1j * rng.standard_normal((4, 10))
    j = rng.standard_normal((4, 10, 3))
    dp = np.array([1.0, -2.0, 0.5])
    step = rs.Search._trusted(holder, z, j, dp)
    # same direction, and no solution predicted to move by more than a quarter of its distance
    # to the nearest other one, nor by more than `trust` of its size
    assert np.allclose(step / np.linalg.norm(step), dp / np.linalg.norm(dp)) and np.linalg.norm(step) < np.linalg.norm(
        dp
    )
    x = z[:, : rs.POSE]
    move = np.linalg.norm(j[:, : rs.POSE] @ step, axis=1)
    near = rs.pose_distance_matrix(x, x, relative=False) + np.diag([np.inf] * 4)
    assert (move <= 1.000001 * np.minimum(0.3 * (1 + np.linalg.norm(x, axis=1)), 0.25 * near.min(1))).all()
    z[1] = z[0]  # a double solution: no step is safe
    j[:2] = 0.0  # ... even one predicted not to move it
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not rs.Search._trusted(holder, z, j, dp).any()


def test_confirm_refuses_a_solve_whose_complex_solutions_do_not_pair_up(monkeypatch):
    # a robot is real, so its complex solutions come in conjugate pairs: a solve that leaves
    # one without its conjugate has misclassified a real solution (or kept a spurious point),
    # even when both solves are complete and agree on the real ones
    import dataclasses

    from dgpsolver.taut import SolutionSet

    p = rs.reduce_robot(read_config(EXAMPLES / "best_3_cables.txt").robot)
    assert rs.confirm(3, p).confirmed and rs.confirm(3, p).paired
    true_solve = confirmation.solve_taut

    def one_conjugate_lost(robot, method, seed, threads=None):
        result = true_solve(robot, method=method, seed=seed, threads=threads)
        if method != "parameter":
            return result
        keep = np.ones(len(result.solutions), dtype=bool)
        keep[np.flatnonzero(~np.asarray(result.solutions.is_real, dtype=bool))[0]] = False
        return dataclasses.replace(result, solutions=SolutionSet(**result.solutions._rows(keep)))

    monkeypatch.setattr(confirmation, "solve_taut", one_conjugate_lost)
    check = rs.confirm(3, p)
    assert check.complete and check.agree and check.real == 66
    assert not check.paired and not check.confirmed


def test_the_best_robot_of_a_run_that_left_it_is_solved_again_and_polished():
    # a run whose current count is below its best: the best robot is solved from scratch at
    # its count, so that its newest real pairs can be pushed apart before it is reported
    p = rs.reduce_robot(read_config(EXAMPLES / "best_3_cables.txt").robot)
    state = rs.new_state(3, 4, p=p)
    state.best_real, state.best_p = 66, list(p)
    state.p = list(p + 1e-3)  # the run has moved on
    found = _best_robot_search(3, 4, state, rs.SearchOptions())
    assert found is not None and found.real == 66 and np.allclose(found.state.p, p)
    state.best_real = 68  # a count no solve of it gives
    assert _best_robot_search(3, 4, state, rs.SearchOptions()) is None


def test_fragility_does_not_count_a_solve_with_an_unpaired_complex_solution(monkeypatch):
    p = rs.reduce_robot(read_config(EXAMPLES / "best_3_cables.txt").robot)
    true_vectors = rs.solution_vectors
    calls = []

    def every_other_misclassified(m, q, method="parameter", seed=1, threads=None):
        z, complete = true_vectors(m, q, method=method, seed=seed, threads=threads)
        calls.append(1)
        if len(calls) % 2 == 0:  # a complex solution's conjugate made real: 155 + 1 "real"
            k = int(np.flatnonzero(~rs.real_mask(z))[0])
            z = z.copy()
            z[k] = z[k].real
        return z, complete

    monkeypatch.setattr(confirmation, "solution_vectors", every_other_misclassified)
    f = rs.fragility(3, p, 1e-11, samples=4, seed=3)
    # calls: the robot itself, then the 4 perturbed ones; the 2nd and 4th are left unpaired
    assert f.counts == [66, 66] and f.incomplete == 2
