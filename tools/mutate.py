#!/usr/bin/env python3
"""Mutation testing for rdkbook: do the unit tests catch plausible one-line bugs, and by name?

Each entry of :data:`MUTATIONS` is one small bug of the kind a real change could bring in (a sign
flipped, a cache key too short, a factor lost), written as *file, exact original text, replacement,
the behaviour it breaks, and the tests that protect that behaviour*.  The script copies the
repository into a scratch directory (the real tree is never touched), applies the mutations **one
at a time** there and runs, under an overall time limit,

1. the mutation's own tests (``Mutation.tests``: the test functions named after the behaviour in
   ``breaks``), ``python -m pytest <tests> -o addopts="" -x``;
2. only if those all pass, the whole suite, to say what (if anything) noticed instead.

It prints a table: each mutation and its result —

- **caught**: one of its own tests *failed* (the first failing test is printed).  Only this counts;
- **elsewhere**: its own tests passed but another (non-golden) test failed: name that test in
  ``tests`` if it is about the behaviour in ``breaks``, else write a direct test;
- **golden**: only a *golden* test failed (:data:`GOLDEN_TESTS`: a comparison with shipped files, or
  a stale-study tripwire that fails on any change to what a study's key hashes): the suite noticed
  *that* something changed, not *what* broke;
- **error**: a test *errored* (a fixture or collection error, not a failed assertion), or pytest
  itself failed: nothing was learnt;
- **timeout**, **survived** (every test passed) and **not-applied** (the original text is no longer
  in the file, or is there more than once: the code changed since the mutation was written).

Usage (from the repository root, in the project's environment)::

    python tools/mutate.py --list              # the mutations, what each breaks and its tests
    python tools/mutate.py --jobs 2            # all of them, two at a time (15-30 min on 2 cores)
    python tools/mutate.py --only search-eps-never-decreases --only maps-east-wall-one-thickness-out
    python tools/mutate.py --strict            # exit 1 unless every mutation is caught by its own tests

The unmutated suite is run first in the scratch copy (``--no-baseline`` skips it): if it fails,
nothing can be learnt from the mutations and the script stops with exit status 1.  A mutation that
does not apply, or names a test that does not exist, also makes the run exit 1 (update or drop the
entry).  Otherwise the exit status is 0 whatever the table says, unless ``--strict`` is given (then 1
if any mutation was not caught).  Bad options: one line on stderr, exit status 2.
"""

from __future__ import annotations

import argparse
import os
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Mutation:
    """One plausible one-line bug.

    Attributes
    ----------
    name : str
        Short identifier (``--only NAME``).
    path : str
        File relative to the repository root.
    original : str
        Exact text in the file (it must occur exactly once).
    replacement : str
        What it becomes.
    breaks : str
        The behaviour the bug breaks.
    tests : tuple of str
        The tests that protect that behaviour, as ``tests/…/test_file.py::test_function`` (every
        parametrisation runs): the mutation is *caught* only when one of them fails.  None may be
        golden (:data:`GOLDEN_TESTS`).
    alternatives : tuple of (str, str)
        Other ``(original, replacement)`` pairs for the same bug in other versions of the code
        (the first pair whose original occurs exactly once is applied).
    """

    name: str
    path: str
    original: str
    replacement: str
    breaks: str
    tests: tuple[str, ...]
    alternatives: tuple[tuple[str, str], ...] = ()

    def edit(self, source: str) -> tuple[str | None, str]:
        """The mutated source, or ``None`` and why it cannot be applied."""
        counts = []
        for original, replacement in ((self.original, self.replacement), *self.alternatives):
            count = source.count(original)
            if count == 1:
                return source.replace(original, replacement), ""
            counts.append(count)
        if not any(counts):
            return None, "original text not found"
        return None, f"original text occurs {max(counts)} times"


# The direct tests of each module, by file
GAIT = "tests/robot/test_contracts_gait.py::"
CONTROLLER = "tests/robot/test_contracts_controller.py::"
VEHICLE = "tests/robot/test_contracts_vehicle.py::"
TRIALS = "tests/risk/test_contracts_trials.py::"
SUCCESS = "tests/risk/test_contracts_success.py::"
LATTICE = "tests/planning/test_contracts_lattice.py::"
HEURISTIC = "tests/planning/test_contracts_heuristic.py::"
SEARCH = "tests/planning/test_contracts_search.py::"
PLANNER = "tests/planning/test_contracts_planner.py::"
MAPS = "tests/planning/test_contracts_maps.py::"
ENGINES = "tests/planning/test_measured_engines.py::"
FAST = "tests/planning/test_fast_planner.py::"
EXECUTE = "tests/execution/test_contracts_execute.py::"
RESULTS = "tests/execution/test_contracts_results.py::"
VALIDATION = "tests/execution/test_contracts_validation.py::"
SENSITIVITY = "tests/execution/test_sensitivity.py::"

MUTATIONS: tuple[Mutation, ...] = (
    # ---------------------------------------------------------------- gait (§III-B)
    Mutation("gait-tripods-swapped", "rdkbook/robot/gait.py",
             "offset = 0.0 if TRIPOD_A[leg] else 0.5", "offset = 0.5 if TRIPOD_A[leg] else 0.0",
             "tripod A (LF, RM, LR) is in stance at phase 0",
             (GAIT + "test_at_phase_0_tripod_a_is_in_stance_and_tripod_b_in_flight",
              GAIT + "test_a_new_robot_starts_with_tripod_a_at_mid_stance")),
    Mutation("gait-delta-ts-sides-swapped", "rdkbook/robot/gait.py",
             "return gait.stance_time + delta_ts, gait.stance_time - delta_ts",
             "return gait.stance_time - delta_ts, gait.stance_time + delta_ts",
             "a positive Δts lengthens the left legs' stance (and turns left)",
             (GAIT + "test_positive_delta_ts_lengthens_the_left_stance",)),
    Mutation("gait-turn-in-place-sides-swapped", "rdkbook/robot/gait.py",
             "return tuple(-self.direction if left else self.direction for left in LEFT_LEGS)",
             "return tuple(self.direction if left else -self.direction for left in LEFT_LEGS)",
             "turning in place left runs the left legs backward",
             (GAIT + "test_turning_in_place_left_runs_the_left_legs_backward",)),
    # ---------------------------------------------------------------- controller (§III-C, eq. 2)
    Mutation("controller-eq2-sign", "rdkbook/robot/controller.py",
             "- (self.kp / (self.eta * self.speed)) * e", "+ (self.kp / (self.eta * self.speed)) * e",
             "eq. 2 steers back towards the line",
             (CONTROLLER + "test_eq2_sign_steers_back_towards_the_line", CONTROLLER + "test_eq2_by_hand")),
    Mutation("controller-kd-sqrt-kp", "rdkbook/robot/controller.py",
             "return 2.0 * math.sqrt(self.kp)", "return math.sqrt(self.kp)",
             "kd = 2√kp (critically damped error dynamics)",
             (CONTROLLER + "test_gains_kp_from_rise_time_and_kd_twice_sqrt_kp", CONTROLLER + "test_eq2_by_hand")),
    Mutation("controller-kp-rise-time", "rdkbook/robot/controller.py",
             "return (3.3 / self.rise_time) ** 2", "return 3.3 / self.rise_time ** 2",
             "kp = (3.3 / t_r)²",
             (CONTROLLER + "test_gains_kp_from_rise_time_and_kd_twice_sqrt_kp", CONTROLLER + "test_eq2_by_hand")),
    Mutation("controller-theta-max-doubled", "rdkbook/robot/controller.py",
             "if abs(theta_error) > self.max_heading_error:", "if abs(theta_error) > 2 * self.max_heading_error:",
             "the controller turns in place above θ_max",
             (CONTROLLER + "test_turns_in_place_above_theta_max_towards_the_line_heading",)),
    Mutation("controller-turn-away-from-line", "rdkbook/robot/controller.py",
             "-1 if theta_error > 0 else 1)", "1 if theta_error > 0 else -1)",
             "turning in place turns towards the line's heading",
             (CONTROLLER + "test_turns_in_place_above_theta_max_towards_the_line_heading",)),
    Mutation("controller-segment-ends-at-corner", "rdkbook/robot/controller.py",
             "end_tolerance=half_step,", "end_tolerance=0.0,",
             "the follower ends a segment half a step before its corner",
             (CONTROLLER + "test_follower_ends_a_segment_half_a_step_before_its_corner",)),
    Mutation("controller-plan-without-localisation", "rdkbook/robot/controller.py",
             "Localisation(localisation_sigma, pose_rng) if localisation_sigma > 0 else None)",
             "None)",
             "follow_segments uses the localisation error it is given",
             (CONTROLLER + "test_execution_with_localisation_error_differs_from_execution_without",
              EXECUTE + "test_execution_with_localisation_error_differs_from_execution_without")),
    # ---------------------------------------------------------------- execution (§V-D)
    Mutation("execute-without-localisation", "rdkbook/execution/execute.py",
             "result = follow_segments(robot, segments, localisation_sigma=sigma, pose_rng=pose,",
             "result = follow_segments(robot, segments, localisation_sigma=0.0, pose_rng=pose,",
             "execution with localisation error differs from execution without",
             (EXECUTE + "test_execution_with_localisation_error_differs_from_execution_without",)),
    Mutation("execute-monte-carlo-without-localisation", "rdkbook/execution/execute.py",
             "pool.submit(_batch, *args, g, localisation_sigma, keep_trajectories, controllers,",
             "pool.submit(_batch, *args, g, 0.0, keep_trajectories, controllers,",
             "a Monte Carlo study executes with the localisation error it is given",
             (EXECUTE + "test_monte_carlo_executes_with_the_localisation_error_it_is_given",),
             (("out = [e for g in groups for e in _batch(*args, g, localisation_sigma, keep_trajectories, controllers,",
               "out = [e for g in groups for e in _batch(*args, g, 0.0, keep_trajectories, controllers,"),)),
    Mutation("lines-merge-across-controllers", "rdkbook/planning/lines.py",
             "if joined and prev_ctrl == s.controller and abs(", "if joined and abs(",
             "plan_segments keeps a change of controller as a new line",
             (EXECUTE + "test_plan_segments_drop_turns_merge_collinear_pieces_and_keep_controller_changes",)),
    # ---------------------------------------------------------------- trials (§III-D, Table II)
    Mutation("trials-speed-from-rest", "rdkbook/risk/trials.py",
             "per_run.append((along[-1] - along[k]) / (time[-1] - time[k]))",
             "per_run.append((along[-1] - along[0]) / (time[-1] - time[0]))",
             "the speed of a run that starts from rest is its steady speed",
             (TRIALS + "test_speed_of_a_run_that_starts_from_rest_is_its_steady_speed",)),
    # ---------------------------------------------------------------- vehicle (§II noise)
    Mutation("vehicle-rocky-noise-from-carpet", "rdkbook/robot/vehicle.py",
             "e_lat = ground.noise * scale * z_lat + ground.drift * scale * self._drift",
             "e_lat = CARPET.noise * scale * z_lat + CARPET.drift * scale * self._drift",
             "rocky noise differs from carpet noise (footfall noise of the terrain under the foot)",
             (VEHICLE + "test_rocky_ground_perturbs_the_feet_with_its_own_noise_and_drift_alone",
              VEHICLE + "test_footfall_noise_scales_with_the_noise_of_the_terrain_under_the_feet")),
    Mutation("vehicle-noise-switch-ignored", "rdkbook/robot/vehicle.py",
             "scale = speed * speed if self.noise else 0.0", "scale = speed * speed",
             "noise=False gives the same walk for every seed",
             (VEHICLE + "test_without_noise_the_walk_is_the_same_for_every_seed",)),
    # ---------------------------------------------------------------- success model (eqs. 7–9)
    Mutation("success-eq8-exponent-inverted", "rdkbook/risk/success.py",
             "logp = np.log(p)\n        return np.where(length == 0, 0.0, (length / self.length) * logp)",
             "logp = np.log(p)\n        return np.where(length == 0, 0.0, (self.length / length) * logp)",
             "eq. 8: P(S̃(l)) = P(S̃(L))^(l/L)",
             (SUCCESS + "test_eq8_probability_of_a_segment_is_p_of_L_to_the_power_l_over_L",
              SUCCESS + "test_eq8_uses_the_models_own_characteristic_length")),
    Mutation("success-eq9-risk-sign", "rdkbook/risk/success.py",
             "cost = time - mu * logp if mu > 0", "cost = time + mu * logp if mu > 0",
             "eq. 9: J = t − μ log P, risk only adds",
             (SUCCESS + "test_eq9_cost_is_time_minus_mu_log_p_with_the_cheapest_controller",)),
    Mutation("success-negative-mu-accepted", "rdkbook/risk/success.py",
             "if not math.isfinite(value) or value < 0:", "if not math.isfinite(value):",
             "μ must be a finite number ≥ 0",
             (SUCCESS + "test_mu_must_be_a_finite_number_at_least_0",)),
    Mutation("success-fit-zero-below-first-success", "rdkbook/risk/success.py",
             "p[:first] = p[first] * delta[:first] / delta[first]", "p[:first] = 0.0",
             "the fitted curve falls linearly to 0 at δ = 0 below the first success",
             (SUCCESS + "test_fitted_curve_follows_the_raw_fractions_and_never_decreases",)),
    Mutation("approximations-bootstrap-counts-a-repeated-run-once", "rdkbook/risk/approximations.py",
             "np.bincount(b, minlength=len(complete))", "np.minimum(np.bincount(b, minlength=len(complete)), 1)",
             "eq. 7's bootstrap intervals: a resample counts a run as often as it draws it",
             ("tests/risk/test_success.py::test_eq7_bootstrap_intervals_are_those_of_the_resampled_runs_listed_one_by_one",)),
    # ---------------------------------------------------------------- lattice (§IV)
    Mutation("lattice-turns-free-when-charged", "rdkbook/planning/lattice.py",
             "cost[~straight] = turn_time if self.params.charge_turns else 0.0", "cost[~straight] = 0.0",
             "charged turns are not free",
             (LATTICE + "test_turns_cost_time_when_charged_and_nothing_when_free",),
             # the corner model (a turn in place beyond θ_max and an exit segment)
             (("extra = self.params.corner_time(self.class_turn[sel]) if is_corner else 0.0", "extra = 0.0"),)),
    Mutation("lattice-clearance-without-half-cell", "rdkbook/planning/lattice.py",
             "(np.sqrt(distance2) - 0.5) * resolution", "np.sqrt(distance2) * resolution",
             "clearance is the distance to the nearest collision cell less half a cell",
             (LATTICE + "test_clearance_is_the_distance_to_the_nearest_collision_cell_less_half_a_cell",
              LATTICE + "test_straight_edges_cost_eq9_of_their_length_terrain_and_clearance")),
    Mutation("lattice-turn-risk-nan-at-mu-zero", "rdkbook/planning/lattice.py",
             "    if mu == 0:\n        return np.zeros(log_p.shape)\n", "",
             "eq. 9 at μ = 0 is the time alone: a turn that never succeeds costs its time, not NaN",
             (ENGINES + "test_turn_risk_is_minus_mu_log_p_and_nothing_at_mu_zero",
              ENGINES + "test_a_turn_that_never_succeeds_costs_its_time_at_mu_zero_and_is_forbidden_above")),
    Mutation("lattice-turn-risk-sign", "rdkbook/planning/lattice.py",
             "    return -mu * log_p\n", "    return mu * log_p\n",
             "a corner costs −μ log P_turn on top of its exit: risk only adds",
             (ENGINES + "test_turn_risk_is_minus_mu_log_p_and_nothing_at_mu_zero",
              ENGINES + "test_a_turn_that_never_succeeds_costs_its_time_at_mu_zero_and_is_forbidden_above",
              "tests/planning/test_turn_risk.py::test_a_corner_costs_the_risk_of_its_turn_on_top_of_its_exit")),
    # ---------------------------------------------------------------- lazy lattice (the default engine)
    Mutation("lazy-turn-clearance-of-one-heading", "rdkbook/planning/_kernels.py",
             "v = min(min(row_a[c], row_b[c]), cap)", "v = min(row_a[c], cap)",
             "the lazy lattice's turn clearance is the nearest collision over both headings turned between",
             (FAST + "test_edge_info_describes_the_eager_class",
              ENGINES + "test_the_lazy_arrays_make_the_eager_edges_on_wide_maps",
              ENGINES + "test_lazy_edges_cost_the_eager_edges_on_the_example_map_under_the_measured_models",
              ENGINES + "test_lazy_edges_cost_the_eager_edges_under_the_measured_models")),
    Mutation("lazy-corner-exit-priced-as-steady", "rdkbook/planning/lazy.py",
             "np.ascontiguousarray(clear), corner=is_corner)", "np.ascontiguousarray(clear), corner=False)",
             "the lazy cost table prices a corner's exit with the post-corner table, as the eager classes",
             (ENGINES + "test_lazy_edges_cost_the_eager_edges_under_the_measured_models",)),
    Mutation("lazy-turn-risk-dropped", "rdkbook/planning/lazy.py",
             "cost[-1] = turn_risk(mu, turn_log_p)", "cost[-1] = 0.0",
             "the lazy engine charges a corner its turn's risk −μ log P_turn",
             (ENGINES + "test_lazy_edges_cost_the_eager_edges_under_the_measured_models",)),
    Mutation("lazy-exit-window-one-step-short", "rdkbook/planning/lazy.py",
             "for t in range(exit_n[k]) for dr, dc", "for t in range(max(1, exit_n[k] - 1)) for dr, dc",
             "a lazy corner exit's clearance and terrain cover all its steps",
             (ENGINES + "test_the_lazy_arrays_make_the_eager_edges_on_wide_maps",
              ENGINES + "test_lazy_edges_cost_the_eager_edges_under_the_measured_models",
              FAST + "test_lazy_successors_are_the_eager_edges_on_random_maps")),
    # ---------------------------------------------------------------- compiled kernels (the default engine)
    Mutation("kernels-corner-without-turn-risk", "rdkbook/planning/_kernels.py",
             "+ cost[cost.shape[0] - 1, tcode & 7, d2_rank[tcode >> 3]])", "+ 0.0)",
             "the kernel adds a corner's turn risk (the cost table's last row) to its exit's cost",
             (ENGINES + "test_lazy_edges_cost_the_eager_edges_under_the_measured_models",)),
    Mutation("kernels-turn-clearance-of-the-last-heading", "rdkbook/planning/_kernels.py",
             "                tcode = min(tcode, turn[r, c, pair])", "                tcode = turn[r, c, pair]",
             "a corner's turn clearance is the least over every heading it turns through",
             (ENGINES + "test_lazy_edges_cost_the_eager_edges_on_the_example_map_under_the_measured_models",
              ENGINES + "test_lazy_edges_cost_the_eager_edges_under_the_measured_models")),
    Mutation("kernels-straight-terrain-of-the-last-step", "rdkbook/planning/_kernels.py",
             "maxt = max(maxt, code & 7)\n        if t + 1 == steps[i]:\n            out_t[n]",
             "maxt = code & 7\n        if t + 1 == steps[i]:\n            out_t[n]",
             "a straight segment is on the roughest terrain of all its steps",
             (FAST + "test_lazy_successors_are_the_eager_edges_on_random_maps",
              ENGINES + "test_lazy_edges_cost_the_eager_edges_under_the_measured_models")),
    Mutation("kernels-ties-to-the-larger-h", "rdkbook/planning/_kernels.py",
             "        return heap[i, 1] < h\n", "        return heap[i, 1] > h\n",
             "the fast search breaks fvalue ties as arastar_ids does (smaller h first): the same expansions",
             (ENGINES + "test_the_fast_search_expands_what_arastar_ids_expands_under_the_measured_models",
              FAST + "test_fast_arastar_expands_the_same_states_in_the_same_order_as_the_generic_arastar",
              FAST + "test_fast_arastar_is_arastar_ids")),
    Mutation("kernels-closed-states-reopened-at-once", "rdkbook/planning/_kernels.py",
             "            if not ft & CLOSED:                         # 10–11",
             "            if True:                                    # 10–11",
             "the fast search puts improved CLOSED states in INCONS, not back in OPEN (ARA*'s lines 10–13)",
             (ENGINES + "test_the_fast_search_expands_what_arastar_ids_expands_under_the_measured_models",
              FAST + "test_fast_arastar_is_arastar_ids")),
    Mutation("kernels-closed-not-cleared", "rdkbook/planning/_kernels.py",
             "        meta[touched[i], 3] &= ~np.int32(CLOSED)", "        pass",
             "each fast search re-opens the states it needs (CLOSED emptied, line 11')",
             (ENGINES + "test_the_fast_search_expands_what_arastar_ids_expands_under_the_measured_models",
              FAST + "test_fast_arastar_is_arastar_ids")),
    Mutation("kernels-bound-ignores-incons", "rdkbook/planning/_kernels.py",
             "    for i in range(ctr[3]):\n        s = incons[i]\n        v = g[s] + _h",
             "    for i in range(0):\n        s = incons[i]\n        v = g[s] + _h",
             "the fast search's bound ε' is g(goal) / min(g + h) over OPEN ∪ INCONS",
             (FAST + "test_the_fast_lower_bound_is_the_least_g_plus_h_over_open_and_incons",
              ENGINES + "test_the_fast_search_expands_what_arastar_ids_expands_under_the_measured_models",
              FAST + "test_fast_arastar_is_arastar_ids")),
    Mutation("kernels-heuristic-grid-cheaper-cell", "rdkbook/planning/_kernels.py",
             "nd = d + move_len[q] * max(rate_a, rate_b)", "nd = d + move_len[q] * min(rate_a, rate_b)",
             "the lazy heuristic grid is the sparse Dijkstra's (a move costs the dearer of its two cells)",
             (FAST + "test_compact_heuristic_equals_the_sparse_dijkstra",)),
    # ---------------------------------------------------------------- fast search (the default engine)
    Mutation("fastsearch-bound-is-eps", "rdkbook/planning/fastsearch.py",
             "bound = _bound(eps, g_goal(), float(lower))", "bound = eps",
             "the fast search reports arastar_ids' bound ε'",
             (ENGINES + "test_the_fast_search_expands_what_arastar_ids_expands_under_the_measured_models",
              FAST + "test_fast_arastar_is_arastar_ids")),
    Mutation("fastsearch-ignores-the-proved-bound", "rdkbook/planning/fastsearch.py",
             "eps = _decrease(eps, eps_step, solution.bound)  # 08'", "eps = _decrease(eps, eps_step, eps)  # 08'",
             "the fast search goes straight to ε = 1 once ε' ≤ 1 proved a solution optimal, as arastar_ids",
             (ENGINES + "test_the_fast_search_expands_what_arastar_ids_expands_under_the_measured_models",
              FAST + "test_fast_arastar_is_arastar_ids", FAST + "test_fast_arastar_follows_any_schedule")),
    # ---------------------------------------------------------------- heuristic (§IV-A)
    Mutation("heuristic-scaled-1.3", "rdkbook/planning/heuristic.py",
             "return dijkstra(graph, directed=True, indices=row * nx + col).reshape(ny, nx)",
             "return 1.3 * dijkstra(graph, directed=True, indices=row * nx + col).reshape(ny, nx)",
             "the heuristic is admissible (and tight where the robot drives straight)",
             (HEURISTIC + "test_heuristic_is_admissible_and_consistent",
              HEURISTIC + "test_heuristic_is_tight_where_the_robot_can_drive_straight_to_the_goal")),
    Mutation("heuristic-8-connected", "rdkbook/planning/heuristic.py",
             "mu: float = 0.0, neighbours=NEIGHBOURS_16)", "mu: float = 0.0, neighbours=NEIGHBOURS_8)",
             "the heuristic is admissible along every lattice direction (16-connected)",
             (HEURISTIC + "test_heuristic_is_tight_along_every_lattice_direction",
              FAST + "test_compact_heuristic_equals_the_sparse_dijkstra")),
    # ---------------------------------------------------------------- ARA* (§IV-A)
    Mutation("search-incons-dropped", "rdkbook/planning/search.py",
             "incons[s2] = None    # 12–13", "pass    # 12–13",
             "INCONS is not dropped: ARA*'s final cost equals Dijkstra's (generic implementation)",
             (SEARCH + "test_incons_is_not_dropped_the_final_cost_equals_dijkstra",
              SEARCH + "test_final_cost_equals_dijkstra_on_random_graphs_with_misleading_heuristics")),
    Mutation("search-incons-dropped-ids", "rdkbook/planning/search.py",
             "incons.append(t)", "pass",
             "INCONS is not dropped: ARA*'s final cost equals Dijkstra's (integer implementation)",
             (SEARCH + "test_incons_is_not_dropped_the_final_cost_equals_dijkstra",
              SEARCH + "test_final_cost_equals_dijkstra_on_random_graphs_with_misleading_heuristics")),
    Mutation("search-eps-never-decreases", "rdkbook/planning/search.py",
             "return max(1.0, round(eps - eps_step, 12))", "return eps",
             "ε actually decreases to 1 (and a broken decrease cannot hang)",
             (SEARCH + "test_eps_actually_decreases_by_its_step_to_exactly_1",
              SEARCH + "test_a_broken_decrease_of_eps_cannot_make_the_search_run_forever")),
    Mutation("search-loop-bound-too-tight", "rdkbook/planning/search.py",
             "return eps, eps_step, time_budget, math.ceil(decreases) + 2",
             "return eps, eps_step, time_budget, math.ceil(decreases)",
             "the bound on line 07' lets every search of an allowed schedule run",
             (SEARCH + "test_the_longest_allowed_schedule_runs_every_search_down_to_eps_1",)),
    Mutation("search-closed-not-cleared", "rdkbook/planning/search.py",
             "closed.clear()                       # 11'", "pass                       # 11'",
             "each search re-opens the states it needs (CLOSED emptied, line 11')",
             (SEARCH + "test_each_search_reopens_what_it_needs_and_reuses_the_rest",)),
    Mutation("search-bound-is-eps", "rdkbook/planning/search.py",
             "return max(1.0, min(eps, g_goal / lower))", "return max(1.0, eps)",
             "the bound ε' is g(goal) / min(g + h) over OPEN ∪ INCONS",
             (SEARCH + "test_the_bound_is_g_goal_over_the_least_g_plus_h_in_open_and_incons",)),
    Mutation("search-heuristic-not-inflated", "rdkbook/planning/search.py",
             "heapq.heappush(heap, (g[s] + eps * hs, hs, counter, s))",
             "heapq.heappush(heap, (g[s] + hs, hs, counter, s))",
             "fvalue = g + ε h (both implementations expand the same states)",
             (SEARCH + "test_the_heuristic_is_inflated_by_eps_and_eps_1_is_a_star",)),
    # ---------------------------------------------------------------- planner (§IV, §V-B)
    Mutation("planner-heuristic-cache-by-goal", "rdkbook/planning/planner.py",
             "key = (goal, mu)", "key = goal",
             "replanning with a new μ on one Planner equals a fresh Planner (heuristic cache keyed by goal and μ)",
             (PLANNER + "test_heuristic_cache_is_keyed_by_goal_and_mu",
              PLANNER + "test_replanning_with_a_new_mu_on_one_planner_equals_a_fresh_planner")),
    Mutation("planner-costs-cache-ignores-mu", "rdkbook/planning/planner.py",
             "if self._costs is None or self._costs.mu != mu:", "if self._costs is None:",
             "replanning with a new μ on one Planner equals a fresh Planner (edge costs follow μ)",
             (PLANNER + "test_edge_costs_follow_mu",
              PLANNER + "test_replanning_with_a_new_mu_on_one_planner_equals_a_fresh_planner")),
    Mutation("planner-p-success-skips-first-segment", "rdkbook/planning/planner.py",
             "searched = _product(seg.p for seg in segments)", "searched = _product(seg.p for seg in segments[1:])",
             "eq. 7: a plan's P is the product of its segments' P",
             (PLANNER + "test_plan_reports_eqs_7_to_9_of_its_segments_measured_on_the_map",)),
    # ---------------------------------------------------------------- the map's simulator view (§IV-B)
    Mutation("maps-east-wall-one-thickness-out", "rdkbook/planning/maps.py",
             "Obstacle.box(w, 0.0, w + 1.0, h)]", "Obstacle.box(w + 1.0, 0.0, w + 2.0, h)]",
             "the simulated world ends exactly at the map's east edge",
             (MAPS + "test_the_world_ends_exactly_at_each_edge_of_the_map",)),
    Mutation("maps-south-wall-a-cell-out", "rdkbook/planning/maps.py",
             "Obstacle.box(-1.0, -1.0, w + 1.0, 0.0)", "Obstacle.box(-1.0, -1.0, w + 1.0, -0.05)",
             "the simulated world ends exactly at the map's south edge",
             (MAPS + "test_the_world_ends_exactly_at_each_edge_of_the_map",)),
    Mutation("maps-north-wall-inside", "rdkbook/planning/maps.py",
             "Obstacle.box(-1.0, h, w + 1.0, h + 1.0)", "Obstacle.box(-1.0, h - 0.05, w + 1.0, h + 1.0)",
             "the walls lie outside the map: a robot just inside an edge is free",
             (MAPS + "test_the_world_ends_exactly_at_each_edge_of_the_map",
              MAPS + "test_walking_along_an_edge_a_few_centimetres_inside_touches_nothing")),
    Mutation("maps-obstacle-runs-a-cell-short", "rdkbook/planning/maps.py",
             "boxes.append(Obstacle.box(c0 * r, row * r, c1 * r, (row + 1) * r))",
             "boxes.append(Obstacle.box(c0 * r, row * r, (c1 - 1) * r, (row + 1) * r))",
             "the simulator's obstacles are the map's obstacle cells",
             ("tests/planning/test_maps.py::test_simulator_views",)),
    # ---------------------------------------------------------------- validation (§V)
    Mutation("validation-optimism-ten-times-too-loose", "rdkbook/execution/validation.py",
             'return self.p_predicted > self.p_executed_ci[1] + TARGETS["optimism"]',
             'return self.p_predicted > self.p_executed_ci[1] + 10 * TARGETS["optimism"]',
             "a plan is optimistic when its P lies above the executed interval's top by more than 0.03",
             (VALIDATION + "test_a_plan_is_optimistic_when_its_prediction_is_above_the_executed_interval_plus_0_03",)),
    Mutation("validation-allowance-ten-times-too-loose", "rdkbook/execution/validation.py",
             'TARGETS = {"optimism": 0.03,', 'TARGETS = {"optimism": 0.3,',
             "the allowance of the verdicts is 0.03",
             (VALIDATION + "test_a_plan_is_optimistic_when_its_prediction_is_above_the_executed_interval_plus_0_03",
              VALIDATION + "test_a_piece_is_optimistic_or_pessimistic_beyond_the_interval_by_more_than_0_03")),
    Mutation("validation-pessimistic-inside-the-allowance", "rdkbook/execution/validation.py",
             "if self.piece.p_predicted < self.p_executed_ci[0] - allowance:",
             "if self.piece.p_predicted < self.p_executed_ci[0] + allowance:",
             "a piece is pessimistic only below the executed interval's bottom by more than 0.03",
             (VALIDATION + "test_a_piece_is_optimistic_or_pessimistic_beyond_the_interval_by_more_than_0_03",)),
    Mutation("validation-time-error-over-planned", "rdkbook/execution/validation.py",
             "return (self.time_planned_s - self.time_executed_s) / self.time_executed_s",
             "return (self.time_planned_s - self.time_executed_s) / self.time_planned_s",
             "a plan's time error is relative to the executed time",
             (VALIDATION + "test_the_summary_names_the_optimistic_plans_and_the_worst_errors",)),
    Mutation("validation-rough-length-of-the-smoothest", "rdkbook/execution/validation.py",
             "if s.length > 0 and s.terrain != smoothest)", "if s.length > 0 and s.terrain == smoothest)",
             "rough length counts the walked length off the smoothest terrain",
             (VALIDATION + "test_rough_length_counts_the_walked_length_off_the_smoothest_terrain",)),
    Mutation("validation-failed-piece-counted-passed", "rdkbook/execution/validation.py",
             "passed = sum(f is None or f > q for f in failed)", "passed = sum(f is None or f >= q for f in failed)",
             "a run that failed on a piece is charged to that piece",
             ("tests/execution/test_honest_predictions.py::test_a_failure_is_charged_to_the_piece_where_the_run_ended",)),
    # ---------------------------------------------------------------- the execution study and its key (§V-D)
    Mutation("results-key-misses-the-obstacles", "rdkbook/execution/results.py",
             "h.update(np.ascontiguousarray(world.obstacle).tobytes())", "pass",
             "a study's key covers the world it was executed in",
             (RESULTS + "test_a_study_key_covers_the_world_s_obstacles_and_terrain",
              "tests/execution/test_honest_predictions.py::test_study_key_covers_simulator_world_plan_seed_and_runs")),
    Mutation("results-fingerprint-misses-the-executor", "rdkbook/execution/fingerprint.py",
             "    for name, start, segments, sigma in _CASES:", "    for name, start, segments, sigma in _CASES[:0]:",
             "a study's key changes when how plans are executed changes",
             (RESULTS + "test_the_simulator_fingerprint_follows_behaviour_not_source",)),
    Mutation("results-cache-of-fewer-runs-used", "rdkbook/execution/results.py",
             'if len(rows) == runs and set(rows["run"]) == set(range(runs)):', "if len(rows) > 0:",
             "a cached study is used only when it holds every run asked for",
             (RESULTS + "test_a_cached_study_is_used_only_whole",)),
    Mutation("results-summary-interval-at-50-percent", "rdkbook/execution/results.py",
             "low, high = clopper_pearson(k, n, confidence)", "low, high = clopper_pearson(k, n, 0.5)",
             "a study's summary gives each plan's success rate with its 95 % Clopper–Pearson interval",
             (RESULTS + "test_the_summary_counts_each_plan_s_successes_and_times",)),
    Mutation("results-summary-time-of-every-run", "rdkbook/execution/results.py",
             'float(ok["time_s"].mean()) if len(ok)', 'float(g["time_s"].mean()) if len(ok)',
             "the executed time is the mean over the successful runs",
             (RESULTS + "test_the_summary_counts_each_plan_s_successes_and_times",)),
    # ---------------------------------------------------------------- the turn-rate study (§III-C, §IV-C)
    Mutation("sensitivity-plans-at-table-i-rate", "rdkbook/execution/sensitivity.py",
             "params = dataclasses.replace(ex.params, turn_rate=float(omega), turn_overhead=gait.period / 4)",
             "params = dataclasses.replace(ex.params, turn_overhead=gait.period / 4)",
             "the study plans with the turn rate it measured",
             (SENSITIVITY + "test_the_study_measures_the_faster_gait_and_plans_and_executes_with_it",)),
    Mutation("sensitivity-executes-with-table-i-gait", "rdkbook/execution/sensitivity.py",
             "controllers=controllers, jobs=jobs)", "jobs=jobs)",
             "the study executes with the turn gait it studies",
             (SENSITIVITY + "test_the_study_measures_the_faster_gait_and_plans_and_executes_with_it",)),
    Mutation("sensitivity-measures-table-i-gait", "rdkbook/execution/sensitivity.py",
             "omega = measure_turn_in_place(gait, seed=400).yaw_rate", "omega = measure_turn_in_place(seed=400).yaw_rate",
             "the study measures the yaw rate of the gait it studies",
             (SENSITIVITY + "test_the_study_measures_the_faster_gait_and_plans_and_executes_with_it",)),
    Mutation("sensitivity-interval-at-90-percent", "rdkbook/execution/sensitivity.py",
             "lo, hi = clopper_pearson(len(ok), runs)", "lo, hi = clopper_pearson(len(ok), runs, 0.9)",
             "each row gives its 95 % Clopper–Pearson interval",
             (SENSITIVITY + "test_each_row_counts_its_executions_with_their_clopper_pearson_interval",)),
    Mutation("sensitivity-key-ignores-the-sizes", "rdkbook/execution/sensitivity.py",
             "tuple(rates), runs, seed, trial_runs)).encode())", "tuple(rates), seed)).encode())",
             "the study's key covers its sizes",
             (SENSITIVITY + "test_a_cache_with_another_key_is_recomputed_not_read",)),
    Mutation("reproduce-sweep-key-misses-the-model", "rdkbook/course/reproduction.py",
             "example.success_table, model)).encode())", "example.success_table)).encode())",
             "a reproduce run shares a sweep only between equal examples and models",
             ("tests/course/test_reproduce_and_cli.py::test_a_run_shares_a_sweep_only_between_equal_examples_and_models",)),
    Mutation("jit-older-builds-kept", "rdkbook/_jit.py", "                    old.unlink()",
             "                    pass",
             "warmup's ahead-of-time build removes the older builds of the kernels (only the current one is left)",
             ("tests/test_plan_process.py::test_warmup_compiles_every_kernel_so_that_plan_neither_compiles_nor_imports_numba",)),
    Mutation("jit-warmup-ignores-force", "rdkbook/_jit.py", "    if ahead and not force and ahead_built(module):",
             "    if ahead and ahead_built(module):",
             "`rdkbook warmup --force` builds the ahead-of-time kernels again though a build of this source exists",
             ("tests/test_plan_process.py::test_warmup_keeps_a_build_of_the_same_source_and_builds_again_when_forced_or_edited",)),
    Mutation("csv-field-commas-counts-only", "rdkbook/risk/csv_bytes.py",
             "    if per_line and not (np.all(comma[first] >= starts) and np.all(comma[first + per_line - 1] < ends)):",
             "    if False:",
             "a plain table's lines each have the header's number of fields, not merely as many in all",
             ("tests/risk/test_success_reader.py::test_field_commas_takes_exactly_the_lines_of_the_header_s_width",)),
)

#: Tests that compare with shipped files (golden files), and the stale-study tripwires (which fail
#: on any change to what a shipped study's key hashes, and so on almost any mutation): a second net,
#: not the one that should catch a bug first.  They never count as catching a mutation.  Matched as
#: prefixes of the test id.
GOLDEN_TESTS: tuple[str, ...] = (
    "tests/course/test_reproduce_and_cli.py::test_readme_table_is_what_reproduce_prints",
    "tests/course/test_reproduce_and_cli.py::test_docs_table_is_what_reproduce_prints",
    "tests/risk/test_success.py::test_shipped_success_table_is_the_one_the_trials_give",
    # the shipped execution studies, read with monte_carlo refused (stale-study tripwires)
    "tests/execution/test_honest_predictions.py::test_validate_json_contract",
    "tests/execution/test_honest_predictions.py::test_plans_keep_their_promises",
    "tests/execution/test_honest_predictions.py::test_example_3_times_in_the_papers_proportions",
    "tests/execution/test_honest_predictions.py::test_the_shipped_pieces_agree_with_their_plans",
    "tests/execution/test_honest_predictions.py::test_validate_pieces_prints_every_piece_at_risk",
)

#: What the copy leaves out when the repository is not a git checkout.
_IGNORE = shutil.ignore_patterns(".git", "__pycache__", "*.pyc", ".hypothesis", ".pytest_cache", ".venv*",
                                 "venv", "build", "dist", "*.egg-info", ".ipynb_checkpoints")


#: The results of a mutation, in the order the table counts them; only "caught" counts as caught.
STATUSES = ("caught", "elsewhere", "golden", "timeout", "error", "survived", "not-applied")


@dataclass(frozen=True)
class Result:
    mutation: Mutation | None  # None: the baseline
    status: str                # one of STATUSES
    test: str                  # the first failing test, or why it was not applied
    seconds: float


def _node_exists(root: Path, test: str) -> bool:
    """``tests/…/file.py::test_function`` names a test function defined in that file."""
    import ast

    file, _, name = test.partition("::")
    path = root / file
    if not name or "::" in name or not path.exists():
        return False
    return any(isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)) and n.name == name
               for n in ast.walk(ast.parse(path.read_text(encoding="utf-8"))))


def check_mutations(mutations, root: Path = ROOT) -> list[str]:
    """What is wrong with the mutations' bookkeeping: a mutation without tests, a named test that does
    not exist, or one that is golden."""
    problems = []
    for m in mutations:
        if not m.tests:
            problems.append(f"{m.name}: names no test")
        for test in m.tests:
            if test.startswith(GOLDEN_TESTS):
                problems.append(f"{m.name}: {test} is golden")
            elif not _node_exists(root, test):
                problems.append(f"{m.name}: no test {test}")
    return problems


# ---------------------------------------------------------------------- the scratch copy
def _repo_files(root: Path) -> list[Path] | None:
    """Tracked and untracked-but-not-ignored files and symbolic links (git), or None when git cannot say."""
    try:
        out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=root,
                             capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    return [Path(p) for p in out.decode().split("\0") if p and ((root / p).is_file() or (root / p).is_symlink())]


def make_scratch(root: Path = ROOT) -> Path:
    """A fresh copy of the repository in a temporary directory (symbolic links stay links, e.g.
    ``docs/notebooks`` → ``../notebooks``, so that they point into the copy)."""
    scratch = Path(tempfile.mkdtemp(prefix="rdkbook-mutate-"))
    files = _repo_files(root)
    if files is None:
        shutil.copytree(root, scratch, ignore=_IGNORE, dirs_exist_ok=True, symlinks=True)
    else:
        for rel in files:
            (scratch / rel).parent.mkdir(parents=True, exist_ok=True)
            if (root / rel).is_symlink():
                os.symlink(os.readlink(root / rel), scratch / rel)
            else:
                shutil.copy2(root / rel, scratch / rel)
    return scratch


def _clean(scratch: Path) -> None:
    """Drop what a test run leaves behind that could carry over to the next run (bytecode and
    hypothesis's example database; numba's compiled kernels stay: numba checks each against its
    source file's time stamp, which :func:`apply_and_run` restores)."""
    for pyc in list(scratch.rglob("*.pyc")):
        pyc.unlink(missing_ok=True)
    shutil.rmtree(scratch / ".hypothesis", ignore_errors=True)


# ---------------------------------------------------------------------- one run
def _first_problem(xml: Path, root: Path = ROOT) -> tuple[str, str, str] | None:
    """``(test id, "failure" or "error", message)`` of the first failed or erroring test case of a
    JUnit XML report (pytest reports a failed assertion or an exception in a test as a failure, a
    broken fixture or a collection error as an error)."""
    try:
        tree = ET.parse(xml)
    except (OSError, ET.ParseError):
        return None
    for case in tree.iter("testcase"):
        for child in case:
            if child.tag in ("failure", "error"):
                classname, name = case.get("classname", ""), case.get("name", "")
                parts = classname.split(".")
                # "tests.test_x" or "tests.test_x.TestClass" → tests/test_x.py[::TestClass]::name
                for i in range(len(parts), 0, -1):
                    module = Path(*parts[:i]).with_suffix(".py")
                    if (root / module).exists() or i == 1:
                        rest = parts[i:]
                        break
                test_id = "::".join([module.as_posix(), *rest, name])
                return test_id, child.tag, (child.get("message") or "") + "\n" + (child.text or "")
    return None


def _first_failure(xml: Path) -> tuple[str, str] | None:
    """``(test id, message)`` of the first failed or erroring test case (see :func:`_first_problem`)."""
    problem = _first_problem(xml)
    return None if problem is None else (problem[0], problem[2])


def _pytest(scratch: Path, args: argparse.Namespace, paths: list[str]) -> tuple[str, str]:
    """Run pytest on ``paths`` in ``scratch`` (stopping at the first failure); ``(status, test)`` with
    status ``passed``, ``failed`` (a test failed: ``test``), ``golden``, ``error`` or ``timeout``."""
    _clean(scratch)
    xml = scratch / ".mutate-junit.xml"
    xml.unlink(missing_ok=True)
    # no notebooks (nor nbval, whose import costs seconds), no cache, hypothesis's examples fixed
    cmd = [sys.executable, "-m", "pytest", *paths, "-o", "addopts=", "-x", "-q", "-p", "no:cacheprovider",
           "-p", "no:nbval", f"--timeout={args.timeout:g}", "--hypothesis-seed=0", f"--junitxml={xml}",
           *args.pytest_args]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(scratch), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep),
               PYTHONDONTWRITEBYTECODE="1")
    proc = subprocess.Popen(cmd, cwd=scratch, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True)
    try:
        output, _ = proc.communicate(timeout=args.run_timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        return "timeout", f"(the whole run passed --run-timeout={args.run_timeout:g} s)"
    text = output.decode(errors="replace")
    if proc.returncode == 0:
        return "passed", ""
    problem = _first_problem(xml, scratch)
    if proc.returncode == 1 and problem is not None:
        test, kind, message = problem
        if "Timeout" in message.split("\n", 1)[0]:
            return "timeout", test
        if test.startswith(GOLDEN_TESTS):
            return "golden", test
        return ("failed" if kind == "failure" else "error"), test
    last = [line for line in text.strip().splitlines() if line.strip()][-1:] or ["no output"]
    where = problem[0] if problem else last[0]
    return "error", f"pytest exit {proc.returncode}: {where}"[:200]


def run_tests(scratch: Path, args: argparse.Namespace, mutation: Mutation | None = None) -> tuple[str, str]:
    """The mutation's own tests, then (if they pass) the whole suite; ``(status, test)`` with a
    status of :data:`STATUSES` (``survived`` for the baseline's pass)."""
    if mutation is not None:
        status, test = _pytest(scratch, args, list(dict.fromkeys(mutation.tests)))
        if status == "failed":
            return "caught", test
        if status != "passed":
            return status, test
    status, test = _pytest(scratch, args, list(args.tests))
    return {"passed": "survived", "failed": "elsewhere"}.get(status, status), test


def apply_and_run(mutation: Mutation, scratch: Path, args: argparse.Namespace) -> Result:
    t0 = time.perf_counter()
    path = scratch / mutation.path
    if not path.exists():
        return Result(mutation, "not-applied", f"{mutation.path} does not exist", 0.0)
    source = path.read_text(encoding="utf-8")
    mutated, why = mutation.edit(source)
    if mutated is None:
        return Result(mutation, "not-applied", why, 0.0)
    stamp = path.stat()
    try:
        path.write_text(mutated, encoding="utf-8")
        status, test = run_tests(scratch, args, mutation)
    finally:
        path.write_text(source, encoding="utf-8")
        os.utime(path, ns=(stamp.st_atime_ns, stamp.st_mtime_ns))  # numba's caches of the original stay valid
    return Result(mutation, status, test, time.perf_counter() - t0)


# ---------------------------------------------------------------------- the table
def score(results: list[Result]) -> tuple[int, int]:
    """``(caught, applied)``: mutations caught by their own tests, of those that applied."""
    applied = [r for r in results if r.status != "not-applied"]
    return sum(r.status == "caught" for r in applied), len(applied)


def print_table(results: list[Result], out=None) -> None:
    out = sys.stdout if out is None else out
    width = max(len(r.mutation.name) for r in results)
    print(f"{'mutation':<{width}}  {'result':<11}  first failing test / note", file=out)
    print(f"{'-' * width}  {'-' * 11}  {'-' * 40}", file=out)
    for r in results:
        print(f"{r.mutation.name:<{width}}  {r.status:<11}  {r.test}", file=out)
    counts = {s: sum(r.status == s for r in results) for s in STATUSES}
    caught, applied = score(results)
    percent = f" ({100 * caught / applied:.0f} %)" if applied else ""
    print(f"\nscore: {caught}/{applied}{percent} applied mutations caught by their own tests; "
          + ", ".join(f"{n} {s}" for s, n in counts.items() if s != "caught"), file=out)


def _parser() -> argparse.ArgumentParser:
    class Parser(argparse.ArgumentParser):
        def error(self, message: str):  # one line, exit status 2 (the project's rule for bad input)
            print(f"mutate.py: error: {message}", file=sys.stderr)
            raise SystemExit(2)

    p = Parser(description="Apply plausible one-line bugs to a scratch copy, one at a time, and see which "
                           "unit test catches each.")
    p.add_argument("--list", action="store_true", help="list the mutations and what each breaks, and exit")
    p.add_argument("--only", action="append", metavar="NAME", default=[], help="run only this mutation (repeatable)")
    p.add_argument("--jobs", type=int, default=1, help="mutations run at the same time, each in its own copy (default 1)")
    p.add_argument("--strict", action="store_true",
                   help="exit 1 unless every applied mutation is caught by its own tests")
    p.add_argument("--timeout", type=float, default=300.0, help="pytest-timeout limit per test [s] (default 300)")
    p.add_argument("--run-timeout", type=float, default=1800.0,
                   help="limit for one whole test run [s] (default 1800)")
    p.add_argument("--tests", nargs="+", default=["tests"], metavar="PATH",
                   help="what pytest runs (default: tests)")
    p.add_argument("--pytest-args", default="", metavar="ARGS", help="extra pytest arguments, one string")
    p.add_argument("--no-baseline", action="store_true", help="skip the check that the unmutated suite passes")
    p.add_argument("--keep", action="store_true", help="keep the scratch copies (their paths are printed)")
    return p


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    names = [m.name for m in MUTATIONS]
    assert len(set(names)) == len(names), "mutation names must be unique"
    unknown = [n for n in args.only if n not in names]
    if unknown:
        parser.error(f"unknown mutation {unknown[0]!r}; `--list` shows the {len(names)} names")
    if args.jobs < 1:
        parser.error(f"--jobs={args.jobs} must be at least 1")
    if not (args.timeout > 0 and args.run_timeout > 0):
        parser.error("--timeout and --run-timeout must be positive numbers of seconds")
    try:
        args.pytest_args = shlex.split(args.pytest_args)
    except ValueError as exc:
        parser.error(f"--pytest-args {args.pytest_args!r}: {exc}")
    chosen = [m for m in MUTATIONS if not args.only or m.name in args.only]
    if args.list:
        for m in chosen:
            path = ROOT / m.path
            why = m.edit(path.read_text(encoding="utf-8"))[1] if path.exists() else f"{m.path} does not exist"
            note = f"  [not applicable here: {why}]" if why else ""
            tests = "".join(f"\n      {t}" for t in m.tests)
            print(f"{m.name}{note}\n    {m.path}: {m.original!r}\n    → {m.replacement!r}\n    breaks: {m.breaks}"
                  f"\n    tests:{tests}")
        return 0
    problems = check_mutations(chosen)
    if problems:
        print(f"mutate.py: {len(problems)} mutation(s) name tests that cannot count: " + "; ".join(problems),
              file=sys.stderr)
        return 1

    scratches = [make_scratch() for _ in range(min(args.jobs, len(chosen)))]
    print(f"scratch copies: {', '.join(map(str, scratches))}", file=sys.stderr)
    try:
        if not args.no_baseline:
            t0 = time.perf_counter()
            status, test = run_tests(scratches[0], args)
            print(f"baseline (no mutation): {'passes' if status == 'survived' else status + ' ' + test} "
                  f"({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
            if status != "survived":
                print(f"mutate.py: the unmutated suite does not pass ({status}: {test}); fix that first",
                      file=sys.stderr)
                return 1
        free = list(scratches)
        lock = threading.Lock()

        def task(m: Mutation) -> Result:
            with lock:
                scratch = free.pop()
            try:
                r = apply_and_run(m, scratch, args)
            finally:
                with lock:
                    free.append(scratch)
            print(f"  {m.name}: {r.status} {r.test} ({r.seconds:.0f} s)", file=sys.stderr, flush=True)
            return r

        with ThreadPoolExecutor(max_workers=len(scratches)) as pool:
            results = list(pool.map(task, chosen))
    finally:
        if not args.keep:
            for s in scratches:
                shutil.rmtree(s, ignore_errors=True)
    print_table(results)
    stale = [r.mutation.name for r in results if r.status == "not-applied"]
    if stale:
        print(f"mutate.py: {len(stale)} mutation(s) no longer apply (update or drop them): {', '.join(stale)}",
              file=sys.stderr)
        return 1
    caught, applied = score(results)
    return 1 if args.strict and caught < applied else 0


if __name__ == "__main__":
    sys.exit(main())
