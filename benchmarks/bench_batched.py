"""Monte Carlo per core: the one-robot rollout beside the batched engine (issue 24, item 3).

Run: ``python benchmarks/bench_batched.py [--runs 32] [--batches 8,32,64] [--repeats 3]``.

Executes one of Example 3's plans (§V-D: the 5 cm laser localisation, the ``success_laser.csv``
planner) in this process, on one core: ``--runs`` runs with the default engine
(:func:`rdkbook.execution.execute.execute_segments`, one robot and one pymunk Space per run) and the
same runs with ``monte_carlo(..., engine="batched", batch=B)`` for every ``B``.  The cases are
interleaved, repetition after repetition, with the yardstick (``shared/bench/yardstick.py``) measured
around each, and the batched runs are checked equal to the one-robot runs (times and end poses).
Before the first measurement a two-run batch loads the batched engine's compiled step (numba's
import and cache, about a second once per process), so that no case pays it.
Prints each case's real-time factor per core (simulated seconds of all runs over wall seconds), the
same in yardsticks (simulated seconds per yardstick), its ratio to the one-robot engine, and what
the issue's validation workload (20 maps × 5 plans × 100 runs of about 20 s) would take on 2 cores.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve()
YARDSTICK = next((p / "shared" / "bench" / "yardstick.py" for p in HERE.parents
                  if (p / "shared" / "bench" / "yardstick.py").exists()), None)


def load_yardstick(path: Path):
    spec = importlib.util.spec_from_file_location("yardstick", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.yardstick


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=32)
    parser.add_argument("--batches", default="16,32,64")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--mu", type=float, default=5.0)
    args = parser.parse_args(argv)
    batches = [int(b) for b in args.batches.split(",")]
    if YARDSTICK is None:
        print("no shared/bench/yardstick.py beside the checkout", file=sys.stderr)
        return 2
    yardstick = load_yardstick(YARDSTICK)

    from rdkbook.execution.execute import monte_carlo
    from rdkbook.planning.examples import example_3

    ex = example_3()
    plan = ex.planner().plan(ex.start, ex.goal, args.mu)
    kwargs = dict(seed=0, stream="bench batched", localisation_sigma=ex.localisation_sigma, jobs=1)
    cases = {"one robot per Space": dict(engine="robot")}
    cases.update({f"batched, {b} per Space": dict(engine="batched", batch=b) for b in batches})
    figures = {name: [] for name in cases}
    reference = None
    # the batched engine's compiled step loaded once before any measurement (numba's import and its
    # cache: about a second, once per process, as in any Monte Carlo run long enough to matter)
    monte_carlo(plan, ex.world, 2, **kwargs, engine="batched", batch=2)
    for _ in range(args.repeats):
        for name, options in cases.items():
            before = yardstick()
            t0 = time.perf_counter()
            runs = monte_carlo(plan, ex.world, args.runs, **kwargs, **options)
            wall = time.perf_counter() - t0
            ruler = (before + yardstick()) / 2
            simulated = sum(e.time for e in runs)
            outcome = [(e.run, e.time, e.end_pose, e.success) for e in runs]
            if reference is None:
                reference = outcome
            elif outcome != reference:
                print(f"{name}: the runs differ from the one-robot engine's", file=sys.stderr)
                return 1
            figures[name].append((simulated / wall, simulated / wall * ruler, ruler))
    mean_run = sum(e.time for e in runs) / len(runs)
    print(f"Example 3's plan at μ = {args.mu:g}: {len(plan.segments)} segments, {args.runs} runs of "
          f"{mean_run:.1f} s on average, {sum(not e.success for e in runs)} failed; "
          f"median of {args.repeats} interleaved repetitions, one core")
    base = statistics.median(f[0] for f in figures["one robot per Space"])
    workload = 20 * 5 * 100 * 20.0
    for name, values in figures.items():
        rtf = statistics.median(v[0] for v in values)
        per_ruler = statistics.median(v[1] for v in values)
        ruler = statistics.median(v[2] for v in values)
        print(f"  {name:<24} {rtf:7.0f}× real time  ({per_ruler:6.1f} simulated s per yardstick of "
              f"{ruler * 1000:.0f} ms; {rtf / base:4.2f}× the one-robot engine); the validation workload on "
              f"2 cores: {workload / rtf / 2 / 60:5.1f} min")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
