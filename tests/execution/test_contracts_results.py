"""Direct contracts of the execution studies (:mod:`rdkbook.execution.results`, §V-D): what a study's
summary says of its runs, which cached runs it may reuse, and what its key covers.

Each test names the behaviour it protects; a plausible one-line bug in the module fails one of them
by name (``tools/mutate.py`` keeps that true).
"""

import dataclasses
import inspect
import math

import numpy as np
import pandas as pd
import pytest

from rdkbook.execution import results
from rdkbook.planning.examples import example_3
from rdkbook.planning.lattice import RDK_FOOTPRINT
from rdkbook.planning.planner import Planner, synthetic_model


def test_the_summary_counts_each_plan_s_successes_and_times():
    """Plan 1: 8 of 10 runs succeed (95 % Clopper–Pearson interval 0.4439–0.9748, from the tables),
    the executed time the mean of the successful runs only; plan 2: none of 2 (0–0.8419), no time."""
    times = [20.0, 21.0, 22.0, 23.0, 24.0, 25.0, 26.0, 27.0, 90.0, 95.0]
    rows = [{"plan": 1, "mu": 0.5, "predicted_p": 0.7, "predicted_time_s": 22.0, "run": r, "success": r < 8,
             "time_s": t} for r, t in enumerate(times)]
    rows += [{"plan": 2, "mu": 3.0, "predicted_p": 0.9, "predicted_time_s": 30.0, "run": r, "success": False,
              "time_s": 5.0} for r in range(2)]
    summary = results.study_summary(pd.DataFrame(rows))
    one, two = summary.loc[1], summary.loc[2]
    assert (one["runs"], one["success_rate"], one["mu"], one["predicted_p"]) == (10, 0.8, 0.5, 0.7)
    assert (one["success_low"], one["success_high"]) == pytest.approx((0.443905, 0.974789), abs=1e-6)
    assert one["executed_time_s"] == pytest.approx(23.5) and one["predicted_time_s"] == 22.0
    assert one["executed_time_sd"] == pytest.approx(np.std(times[:8], ddof=1))
    assert (two["runs"], two["success_rate"]) == (2, 0.0)
    assert (two["success_low"], two["success_high"]) == pytest.approx((0.0, 0.841886), abs=1e-6)
    assert math.isnan(two["executed_time_s"])


@pytest.fixture(scope="module")
def one_plan():
    ex = example_3()
    plan = Planner(ex.map, RDK_FOOTPRINT, synthetic_model()).plan(ex.start, ex.goal, 0.0)
    return results.ExamplePlans(ex, (0.0,), (plan,), ())


def test_a_cached_study_is_used_only_whole(one_plan, tmp_path, monkeypatch):
    """Cached runs are reused only when every run asked for is there: a cache of 2 runs serves a
    study of 2 runs, not one of 3, nor one of 2 after a run was lost."""
    path = tmp_path / "study.csv"
    first = results.execution_study(one_plan, runs=2, path=path, write=True, jobs=1)
    calls = []
    real = results.monte_carlo
    monkeypatch.setattr(results, "monte_carlo", lambda *a, **k: calls.append(a[2]) or real(*a, **k))
    assert results.execution_study(one_plan, runs=2, path=path, jobs=1).equals(first) and calls == []
    # the 2 cached runs are not a study of 3 (whose key differs anyway), and a study of 2 missing a run is redone
    results.execution_study(one_plan, runs=3, path=path, jobs=1)
    first.iloc[:1].to_csv(path, index=False, float_format="%.6g")
    again = results.execution_study(one_plan, runs=2, path=path, jobs=1)
    assert calls == [3, 2] and len(again) == 2 and again.equals(first)


def test_a_study_runs_batched_and_gives_the_one_robot_rollout_s_table(one_plan, monkeypatch):
    """A study executes with the batched engine (robots sharing a Space, :func:`results.study_batch`
    of them) unless told otherwise, and its table is the one-robot rollout's, run for run."""
    asked = []
    real = results.monte_carlo
    monkeypatch.setattr(results, "monte_carlo", lambda *a, **k: asked.append((k["engine"], k["batch"])) or real(*a, **k))
    batched = results.execution_study(one_plan, runs=6, cache=False, jobs=1)
    robot = results.execution_study(one_plan, runs=6, cache=False, jobs=1, engine="robot")
    assert asked[0] == ("batched", 6) and asked[1][0] == "robot"
    assert batched.equals(robot) and batched["end_x_m"].nunique() == 6


@pytest.mark.parametrize("runs, jobs, batch", [(100, 2, 50), (200, 2, 50), (100, 1, 50), (10, 2, 5), (1000, 2, 63),
                                               (64, 1, 64), (65, 1, 33), (1, 4, 1)])
def test_a_study_s_runs_split_evenly_into_batches_that_keep_every_worker_busy(runs, jobs, batch):
    assert results.study_batch(runs, jobs) == batch


def test_a_cached_path_serves_whichever_place_it_has_in_a_sweep(one_plan, tmp_path, monkeypatch):
    """The same plan cached as plan 3 (another model's sweep, or another μ) is the same study: reused
    by its key, renumbered as the plan asking for it, with nothing executed."""
    path = tmp_path / "study.csv"
    first = results.execution_study(one_plan, runs=2, path=path, write=True, jobs=1)
    first.assign(plan=3).to_csv(path, index=False, float_format="%.6g")
    calls = []
    real = results.monte_carlo
    monkeypatch.setattr(results, "monte_carlo", lambda *a, **k: calls.append(a[2]) or real(*a, **k))
    again = results.execution_study(one_plan, runs=2, path=path, jobs=1)
    assert calls == [] and again.equals(first)


def test_the_simulator_fingerprint_follows_behaviour_not_source(monkeypatch):
    """The studies' key is how plans execute, measured: a change in the robot (another controller
    gain), in the executor (its random streams) or in the world's edges re-keys; running it again, or
    editing source text that changes nothing, does not."""
    import inspect

    from rdkbook.execution import execute, fingerprint
    from rdkbook.planning import maps
    from rdkbook.robot import fingerprint as robot_fingerprint
    from rdkbook.robot.controller import CONTROLLERS

    base = results.simulator_fingerprint()
    assert results.simulator_fingerprint() == base
    real = inspect.getsource
    monkeypatch.setattr(inspect, "getsource", lambda m: real(m) + "\n# edited")
    assert results.simulator_fingerprint() == base  # source text is not what keys it
    monkeypatch.setattr(inspect, "getsource", real)
    slower = {name: dataclasses.replace(c, rise_time=c.rise_time * 1.5) for name, c in CONTROLLERS.items()}
    assert results.simulator_fingerprint(slower) != base
    # the executor alone: its streams (the robot's rollouts do not go through it)
    fingerprint._fingerprint.cache_clear()
    monkeypatch.setattr(execute, "_run_rngs", lambda stream, seed, run: execute.spawn("execution", stream, seed + 1,
                                                                                        run, n=2))
    assert results.simulator_fingerprint() != base
    monkeypatch.undo()
    fingerprint._fingerprint.cache_clear()
    robot_fingerprint._fingerprint.cache_clear()
    # the world's edges: walls a little further out
    real_obstacles = maps.Map.obstacles
    monkeypatch.setattr(maps.Map, "obstacles", lambda self, edges=True: [
        type(o)(tuple((x * 1.01, y * 1.01) for x, y in o.vertices)) for o in real_obstacles(self, edges)])
    assert results.simulator_fingerprint() != base
    monkeypatch.undo()
    fingerprint._fingerprint.cache_clear()
    assert results.simulator_fingerprint() == base


def test_a_study_key_covers_the_world_s_obstacles_and_terrain(one_plan):
    """One more obstacle cell, or one cell of other terrain, anywhere in the world: another key (a
    cached study cannot outlive the world it was executed in)."""
    ex, plan = one_plan.example, one_plan.plans[0]
    base = dict(runs=2, seed=0, localisation_sigma=ex.localisation_sigma)
    key = results.study_key(plan, ex.world, **base)
    obstacle, terrain = ex.world.obstacle.copy(), ex.world.terrain.copy()
    obstacle[0, 0] = not obstacle[0, 0]
    terrain[-1, -1] = (terrain[-1, -1] + 1) % len(ex.world.terrains)
    assert results.study_key(plan, dataclasses.replace(ex.world, obstacle=obstacle), **base) != key
    assert results.study_key(plan, dataclasses.replace(ex.world, terrain=terrain), **base) != key
    assert results.study_key(plan, dataclasses.replace(ex.world), **base) == key
