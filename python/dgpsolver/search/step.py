"""One run of Dietmaier's algorithm, one iteration at a time: `Search.step()` is an
iteration of the thesis' Algorithm 1 (section 4.3.2): choose the complex pair to make real,
solve the linear programme of the step, move the parameters and re-solve every solution by
Newton's method from the predicted points (a full solve when Newton fails); also the
pushing apart of new real pairs and, past a plateau, the merging of a real pair.
"""

from __future__ import annotations

import math

import numpy as np

from .distances import (
    _aligned,
    distance_gradient,
    imaginary_distance,
    imaginary_gradient,
    real_distance,
    real_pairs,
    real_separation,
    smooth_distance,
)
from .lp import lp_step, parameter_bounds
from .reduced import reduced_robot
from .sensitivity import newton, sensitivities, split_pair
from .solutions import (
    EXPECTED,
    POSE,
    all_distinct,
    complete_solution_set,
    conjugate_pairs,
    pose_distance,
    pose_distance_matrix,
    real_mask,
)
from .state import SearchOptions, SearchState


class Search:
    """One run of Dietmaier's algorithm; `step()` does one iteration of Algorithm 1."""

    def __init__(self, state: SearchState, options: SearchOptions | None = None):
        self.state = state
        self.opts = options or SearchOptions()
        self.m = state.m

    # -- bookkeeping
    @property
    def real(self) -> int:
        return int(real_mask(self.state.z).sum())

    def _record(self, p: np.ndarray, z: np.ndarray) -> None:
        s = self.state
        s.p = p.tolist()
        s.set_z(z)
        mask = real_mask(z)
        real = int(mask.sum())
        if real >= s.best_real:
            # Of the robots with the most real solutions, the one whose closest real pair is
            # farthest apart: where a pair has just become real it is nearly double, and an
            # independent solve may see it as one double root.
            separation = real_separation(z, mask)
            if real > s.best_real:
                s.best_iteration = s.iteration
            if real > s.best_real or separation > s.best_separation:
                s.best_real, s.best_p, s.best_separation = real, p.tolist(), separation
        if real != s.history[-1]:
            s.level_since, s.unmergeable = s.iteration, []
        if real > s.history[-1]:
            s.skipped = []  # a new real pair changes the landscape: retry every pair
            s.unseparable = []

    def _valid(self, p: np.ndarray) -> bool:
        try:
            reduced_robot(self.m, p)
            return True
        except ValueError:
            return False

    def _resolve(self, p_new: np.ndarray, predicted: np.ndarray, old_real: np.ndarray) -> np.ndarray | None:
        """Every solution at p_new by Newton from the predicted points; None unless they all
        converge, stay distinct, pair up and every real one stays real."""
        out = newton(self.m, p_new, predicted)
        z = out["z"]
        failed = np.flatnonzero(~out["converged"])
        if 0 < len(failed) <= 4:
            # another start guess for the few that failed: the old solution itself
            again = newton(self.m, p_new, self.state.z[failed])
            z[failed] = again["z"]
            out["converged"][failed] = again["converged"]
        if not (out["converged"].all() and all_distinct(z)):
            return None
        real = real_mask(z)
        if np.any(old_real & ~real) or conjugate_pairs(z, real) is None:
            return None
        return z

    def _full_solve(self, p_new: np.ndarray) -> np.ndarray | None:
        s = self.state
        s.fallbacks += 1
        s.unseparable = []  # a full solve renumbers the solutions
        s.pair_key = None
        seed = (s.seed * 1_000_003 + s.iteration) % 2**63
        return complete_solution_set(self.m, p_new, method=self.opts.fallback_method, seed=seed, threads=1)

    _real_pairs = staticmethod(real_pairs)  # distances.real_pairs

    def _keep_apart(
        self, z: np.ndarray, j: np.ndarray, real: np.ndarray, skip: tuple[int, ...] = (), d_min: float | None = None
    ) -> np.ndarray:
        """Rows of (2.37) for the real pairs closer than D_min (or `d_min`), except the pair `skip`."""
        r, t, d, dist, sign = self._real_pairs(z, real)
        close = dist < (self.state.d_min if d_min is None else d_min)
        if skip:
            close &= ~(((r == skip[0]) & (t == skip[1])) | ((r == skip[1]) & (t == skip[0])))
        jr = j[r[close], :POSE].real
        jt = j[t[close], :POSE].real * sign[close][:, :, None]
        return np.asarray(np.einsum("pa,pan->pn", d[close], jr - jt)).reshape(-1, len(self.state.p))

    def _set_d_min(self, z: np.ndarray, real: np.ndarray) -> None:
        dist = self._real_pairs(z, real)[3]
        self.state.d_min = self.opts.d_min_fraction * float(np.mean(dist)) if len(dist) else 0.0

    def _choose_pair(self, z: np.ndarray, pairs: list[tuple[int, int]]) -> tuple[int, int] | None:
        """The pair of shortest S_h that has not been given up; with a pool of several, the
        current pair while it lasts, else one drawn among the pool's shortest."""
        skipped = np.array(self.state.skipped).reshape(-1, POSE)
        candidates = []
        for h, k in pairs:
            centre = z[h, :POSE].real
            if len(skipped) and np.min(np.linalg.norm(skipped - centre, axis=1)) < 0.05 * (1 + np.linalg.norm(centre)):
                continue
            candidates.append((imaginary_distance(z[h]), (h, k)))
        if not candidates:
            return None
        pool = self.opts.pair_pool
        if pool <= 1:
            return min(candidates, key=lambda c: c[0])[1]
        for _, pair in candidates:
            if sorted(pair) == self.state.pair_key:
                return pair
        candidates.sort(key=lambda c: c[0])
        rng = np.random.default_rng([self.state.seed, self.state.iteration])
        return candidates[int(rng.integers(min(pool, len(candidates))))][1]

    # -- one iteration
    def step(self) -> None:
        s, opts = self.state, self.opts
        if s.done:
            return
        if opts.patience and s.iteration - s.best_iteration >= opts.patience:
            s.done, s.note = True, f"no new best in {opts.patience} iterations"
            return
        s.iteration += 1
        p, z = np.array(s.p), s.z
        real = real_mask(z)
        pairs = conjugate_pairs(z, real)
        if pairs is None:  # cannot happen after an accepted step; recover by a full solve
            fresh = self._full_solve(p)
            if fresh is not None:
                self._record(p, fresh)
            s.history.append(self.real)
            return
        if not pairs:
            s.done, s.note = True, "every solution is real"
            s.history.append(self.real)
            return
        j = sensitivities(self.m, p, z)
        if s.sacrificing is not None:
            self._sacrifice(p, z, j, real)
            s.history.append(self.real)
            return
        if s.separating is None or s.separate_left <= 0:
            # a near-double real pair stalls every step (huge sensitivities): push it apart first
            crowded = self._closest_real_pair(z, real)
            threshold = max(opts.crowded, 0.1 * s.d_min)
            if (
                crowded is not None
                and list(crowded) not in s.unseparable
                and real_distance(z[crowded[0]], z[crowded[1]]) < threshold
            ):
                s.separating, s.separate_left = list(crowded), opts.separate_steps
                s.separate_target = 2 * threshold
        if s.separating is not None and s.separate_left > 0:
            self._separate(p, z, j, real)
        else:
            s.separating = None
            self._approach(p, z, j, real, pairs)
        s.history.append(self.real)

    def _approach(
        self, p: np.ndarray, z: np.ndarray, j: np.ndarray, real: np.ndarray, pairs: list[tuple[int, int]]
    ) -> None:
        """(2.38): bring the chosen complex pair closer, or make it real."""
        s, opts = self.state, self.opts
        pair = self._choose_pair(z, pairs)
        stuck = pair is None or s.iteration - s.level_since >= opts.plateau
        if stuck and s.sacrifices < opts.sacrifices and self._start_sacrifice(z, real):
            return
        if pair is None and s.skip_resets < opts.skip_resets:
            # every pair given up: the parameters have moved since, so try them all again
            s.skipped, s.skip_resets = [], s.skip_resets + 1
            pair = self._choose_pair(z, pairs)
        if pair is None:
            s.done, s.note = True, "every remaining complex pair was given up"
            return
        h = pair[0]
        # Newton keeps the order of the solutions, so the pair is known by its indices
        key = sorted(pair)
        s_h = imaginary_distance(z[h])
        centre = z[h, :POSE].real
        same = s.pair_key == key or (
            s.pair_centre is not None and np.linalg.norm(centre - s.pair_centre) < 0.05 * (1.0 + np.linalg.norm(centre))
        )
        s.pair_centre = centre.tolist()
        if not same:
            # a new pair: reset the auxiliary parameters (section 4.3.2.1)
            s.dp_max, s.pair_failures, s.relaxed = opts.dp_max, 0, 0
            s.pair_since, s.pair_s_since = s.iteration, s_h
            self._set_d_min(z, real)
        elif s.iteration - s.pair_since >= opts.stall_iterations:
            # stalled (the kept-apart real pairs hold it back): relax D_min, then give up the pair
            if s_h > 0.8 * s.pair_s_since:
                if s.relaxed < 2:
                    s.d_min *= 0.5
                    s.relaxed += 1
                else:
                    s.skipped.append(z[h, :POSE].real.tolist())
                    s.pair_key = None
                    s.reasons["stalled"] = s.reasons.get("stalled", 0) + 1
                    return
            s.pair_since, s.pair_s_since = s.iteration, s_h
        s.pair_key, s.pair_s = key, s_h
        # (2.25) has kinks where a component of Im X_h crosses zero; after a step that failed to
        # decrease it, the smooth squared norm is used until the next accepted step
        objective = imaginary_gradient(z[h], j[h], smooth=s.smooth)
        keep = self._keep_apart(z, j, real)
        dp = lp_step(objective, keep, parameter_bounds(self.m, p, s.dp_max))
        if dp is None and len(keep):
            s.d_min *= 0.5  # relax the constraints
            dp = lp_step(objective, self._keep_apart(z, j, real), parameter_bounds(self.m, p, s.dp_max))
        if dp is None:
            self._failed(z, h, "no LP step")
            return
        # a merging pair moves fast by nature (S_h ~ sqrt of the distance to the fold): only
        # the other solutions limit the step, or the pair would approach the fold forever
        dp = self._trusted(z, j, dp, exclude=pair if s_h < opts.eps else ())
        if s_h >= opts.eps and -(objective @ dp) > 0.5 * s_h and not s.smooth:
            dp *= 0.5 * s_h / -(objective @ dp)  # far from the fold, halve S_h at most per step
        p_new = p + dp
        if not self._valid(p_new):
            self._failed(z, h, "invalid robot")
            return
        predicted = z + j @ dp
        z_new = self._resolve(p_new, predicted, real)
        if z_new is None:
            z_new = self._merge(p_new, predicted, z, real, pair)
        if z_new is None:
            self._failed(z, h, "Newton")
            return
        new_real = real_mask(z_new)
        became_real = new_real.sum() > real.sum()
        # same index order after Newton; after a full solve the pair is found by its centre
        still = self._find(z_new, z[h])
        measure = smooth_distance if s.smooth else imaginary_distance
        if not became_real and still is not None and measure(z_new[still]) >= measure(z[h]):
            self._failed(z, h, "no decrease")
            s.smooth = not s.smooth
            return
        s.smooth = False
        s.newton_steps += 1
        s.pair_failures = 0
        self._record(p_new, z_new)
        s.dp_max = min(s.dp_max * 1.5, opts.dp_grow_to)
        s.trust = min(s.trust * 1.5, opts.trust)
        if became_real:
            near = self._nearest_real_pair(z_new, new_real, z[h])
            if near is not None:
                s.separating, s.separate_left = list(near), opts.separate_steps
                s.separate_target = max(2 * s.d_min, 10 * opts.crowded)

    # -- a step down from a plateau
    def _start_sacrifice(self, z: np.ndarray, real: np.ndarray) -> bool:
        """Choose the closest real pair not tried before to merge, among the `skip_after`
        closest (past them the pairs are far apart, and trying each of the thousands of
        pairs of a crowded set would only spin); False when none is left."""
        s = self.state
        r, t, _, dist, _ = self._real_pairs(z, real)
        for n in np.argsort(dist)[: self.opts.skip_after]:
            pair = sorted((int(r[n]), int(t[n])))
            if pair not in s.unmergeable:
                s.sacrificing, s.sacrifice_failures, s.dp_max = pair, 0, self.opts.dp_max
                return True
        return False

    def _sacrifice(self, p: np.ndarray, z: np.ndarray, j: np.ndarray, real: np.ndarray) -> None:
        """(2.39) reversed: bring the real pair (u, v) together, the other real pairs held by
        (2.37) once closer than it, until the pair merges. Past the fold Newton's method from
        real points cannot follow it into the complex plane, so the step that merges it ends
        in a full solve, accepted when it counts exactly two real solutions fewer."""
        s = self.state
        assert s.sacrificing is not None
        u, v = s.sacrificing
        if not (real[u] and real[v]):
            s.sacrificing = None
            return
        gain, distance = distance_gradient(z[u], z[v], j[u], j[v]), real_distance(z[u], z[v])
        # the others are held only once closer than the pair itself: the approach's D_min
        # holds most of them when the solutions are crowded, and no step would be left
        keep = self._keep_apart(z, j, real, skip=(u, v), d_min=distance)
        dp = lp_step(gain, keep, parameter_bounds(self.m, p, s.dp_max))
        p_new = None if dp is None else p + self._trusted(z, j, dp, exclude=(u, v))
        if p_new is None or not self._valid(p_new):
            self._sacrifice_failed()
            return
        others = real.copy()
        others[[u, v]] = False
        z_new = self._resolve(p_new, z + j @ (p_new - p), others)
        if z_new is not None and real_mask(z_new)[[u, v]].all():
            if real_distance(z_new[u], z_new[v]) >= distance:
                self._sacrifice_failed()
                return
            s.newton_steps += 1
            s.dp_max = min(s.dp_max * 1.5, self.opts.dp_grow_to)
            self._record(p_new, z_new)
            return
        centre = 0.5 * (z[u, :POSE].real + _aligned(z[u], z[v], z[v, :POSE].real))
        # a full solve only where the pair is predicted to cross the fold: elsewhere Newton's
        # failure means the step is too long
        crossing = distance + 2 * gain @ (p_new - p) <= 0
        if z_new is None and not crossing:
            self._sacrifice_failed()
            return
        fresh = z_new if z_new is not None else self._full_solve(p_new)
        if fresh is None or real_mask(fresh).sum() != real.sum() - 2:
            self._sacrifice_failed()
            return
        self._record(p_new, fresh)
        # the new complex pair waits until the others have been tried again
        s.sacrificing, s.sacrifices, s.skip_resets, s.pair_key = None, s.sacrifices + 1, 0, None
        s.skipped = [centre.tolist()]
        s.reasons["sacrificed"] = s.reasons.get("sacrificed", 0) + 1

    def _sacrifice_failed(self) -> None:
        s = self.state
        s.rejected += 1
        s.dp_max *= 0.5
        s.sacrifice_failures += 1
        if s.dp_max < self.opts.dp_min or s.sacrifice_failures >= self.opts.skip_after:
            s.unmergeable.append(list(s.sacrificing or ()))
            # back to the pairs for another `plateau` iterations before the next attempt
            s.sacrificing, s.level_since, s.dp_max = None, s.iteration, self.opts.dp_max

    def _trusted(self, z: np.ndarray, j: np.ndarray, dp: np.ndarray, exclude: tuple[int, ...] = ()) -> np.ndarray:
        """dP shortened (same direction, so still optimal and feasible) until no solution is
        predicted to move by more than `trust` relative to its size, nor by more than a quarter
        of its distance to the nearest other solution (else Newton may land on that one): the
        LP's box (2.35) alone lets 7m - 8 parameters move at once, too far for the
        linearisation. The solutions of `exclude` (a pair meant to merge or to part) are only
        held to the second rule, with respect to the others."""
        # pose part only: near a singular wrench matrix the tensions blow up, the pose does not
        x = z[:, :POSE]
        move = np.linalg.norm(j[:, :POSE] @ dp, axis=1)
        near = pose_distance_matrix(x, x, relative=False)
        np.fill_diagonal(near, np.inf)
        ex = list(exclude)
        if len(ex) == 2:
            near[ex[0], ex[1]] = near[ex[1], ex[0]] = np.inf
        limit = np.minimum(self.state.trust * (1.0 + np.linalg.norm(x, axis=1)), 0.25 * near.min(axis=1))
        if ex:
            limit[ex] = 0.25 * near[ex].min(axis=1)
        if not len(move):
            return dp
        if (limit <= 0.0).any():
            return np.zeros_like(dp)  # two solutions coincide: no step can be trusted
        ratio = float(np.max(move / limit))
        return dp / ratio if ratio > 1.0 else dp

    def _merge(
        self, p_new: np.ndarray, predicted: np.ndarray, z: np.ndarray, real: np.ndarray, pair: tuple[int, int]
    ) -> np.ndarray | None:
        """When Newton fails: the chosen pair may have merged and split into two real solutions
        (Newton in real arithmetic near Re(X_h)); otherwise a full solve."""
        h, k = pair
        others = [i for i in range(len(z)) if i not in pair]
        out = newton(self.m, p_new, predicted[others])
        if out["converged"].all() and all_distinct(out["z"]) and imaginary_distance(z[h]) < self.opts.eps * 10:
            two = split_pair(self.m, p_new, predicted[h])
            if len(two) < 2:
                two = split_pair(self.m, p_new, z[h])
            if len(two) == 2:
                z_new = predicted.copy()
                z_new[others] = out["z"]
                z_new[h], z_new[k] = two[0], two[1]
                if self._acceptable(z_new, real):
                    return z_new
        if self.state.pair_failures < 2:
            return None  # a shorter step first; the full solve only when it keeps failing
        fresh = self._full_solve(p_new)
        if fresh is not None and real_mask(fresh).sum() >= real.sum():
            return fresh
        return None

    def _acceptable(self, z_new: np.ndarray, old_real: np.ndarray) -> bool:
        new_real = real_mask(z_new)
        return all_distinct(z_new) and not np.any(old_real & ~new_real) and conjugate_pairs(z_new, new_real) is not None

    def _separate(self, p: np.ndarray, z: np.ndarray, j: np.ndarray, real: np.ndarray) -> None:
        """(2.39): push the new real pair (u, v) apart until D_uv >= 2 D_min."""
        s = self.state
        assert s.separating is not None
        u, v = s.separating
        s.separate_left -= 1
        if not (real[u] and real[v]) or real_distance(z[u], z[v]) >= s.separate_target:
            s.separating = None
            return
        gain = distance_gradient(z[u], z[v], j[u], j[v])
        dp = lp_step(-gain, self._keep_apart(z, j, real, skip=(u, v)), parameter_bounds(self.m, p, s.dp_max))
        if dp is None or s.separate_left == 0:
            s.separating = None
            s.unseparable.append([u, v])  # not again until the solution set changes
        if dp is None:
            return
        dp = self._trusted(z, j, dp, exclude=(u, v))  # the new pair is near-double: it moves fast
        p_new = p + dp
        z_new = self._resolve(p_new, z + j @ dp, real) if self._valid(p_new) else None
        if z_new is None or real_distance(z_new[u], z_new[v]) <= real_distance(z[u], z[v]):
            s.dp_max *= 0.5
            s.rejected += 1
            return
        s.newton_steps += 1
        self._record(p_new, z_new)

    def polish(self, steps: int) -> None:
        """Push the closest real pair apart by (2.39), `steps` times, keeping every real
        solution: the search ends on a robot whose newest real pairs are nearly double, which
        an independent solve may then take for complex ones."""
        s = self.state
        for _ in range(steps):
            p, z = np.array(s.p), s.z
            real = real_mask(z)
            pair = self._closest_real_pair(z, real)
            if pair is None:
                return
            u, v = pair
            s.d_min = max(s.d_min, 2 * real_distance(z[u], z[v]))
            s.separating, s.separate_left, s.separate_target, s.unseparable = [u, v], 2, math.inf, []
            self._separate(p, z, sensitivities(self.m, p, z), real)
        s.separating = None

    def _failed(self, z: np.ndarray, h: int, reason: str) -> None:
        """Smaller steps; after repeated failures give the pair up and go to another."""
        s = self.state
        s.rejected += 1
        s.reasons[reason] = s.reasons.get(reason, 0) + 1
        s.dp_max *= 0.5
        s.trust = max(s.trust * 0.5, 1e-4)
        s.pair_failures += 1
        if s.dp_max < self.opts.dp_min or s.pair_failures >= self.opts.skip_after:
            s.skipped.append(z[h, :POSE].real.tolist())
            s.dp_max, s.pair_failures = self.opts.dp_max, 0
            s.pair_key = None

    @staticmethod
    def _find(z: np.ndarray, target: np.ndarray) -> int | None:
        """The complex solution of z nearest to target, if close."""
        d = pose_distance(z[:, :POSE], target[None, :POSE])
        d[real_mask(z)] = np.inf
        k = int(np.argmin(d))
        return k if d[k] < 0.05 else None

    def _closest_real_pair(self, z: np.ndarray, real: np.ndarray) -> tuple[int, int] | None:
        r, t, _, dist, _ = self._real_pairs(z, real)
        if len(dist) == 0:
            return None
        n = int(np.argmin(dist))
        return int(r[n]), int(t[n])

    @staticmethod
    def _nearest_real_pair(z: np.ndarray, real: np.ndarray, centre: np.ndarray) -> tuple[int, int] | None:
        idx = np.flatnonzero(real)
        if len(idx) < 2:
            return None
        d = pose_distance(z[idx, :POSE], np.tile(centre[:POSE].real, (len(idx), 1)))
        near = idx[np.argsort(d)[:4]]
        # the closest two of the four real solutions nearest to the merged pair
        pairs = [(a_, b_) for n_, a_ in enumerate(near) for b_ in near[n_ + 1 :]]
        a_, b_ = min(pairs, key=lambda ab: real_distance(z[ab[0]], z[ab[1]]))
        return int(a_), int(b_)

    def progress_line(self) -> str:
        s = self.state
        pair = f"S={s.pair_s:.2e}" if s.pair_s is not None else "-"
        return (
            f"start {s.seed}: iteration {s.iteration}, real {self.real}/{EXPECTED[self.m]}"
            f" (best {s.best_real}), pair {pair}, dPmax {s.dp_max:.1e}, fallbacks {s.fallbacks}"
        )
