"""Planner speed (issue 5, §6): medians of repeated runs on the 4 × 4 m and 20 × 20 m maps.

    python benchmarks/bench_planner.py            # 7 repeats, both maps
    python benchmarks/bench_planner.py --repeat 3 --skip-field

For every μ of a sweep it prints the time to re-cost the edges (eq. 9) and to recompute the
heuristic, the time to ARA*'s first solution and to ε = 1, the expansions and expansions per second,
and whether the plan changed since the previous μ (its time to 0.1 s or its P to 0.001).  Timings
are wall-clock medians; the machine may be busy, so compare orders of magnitude.  Reference (the
issue): SBPL's compiled ARA* takes about 35 ms to a first solution and 160 ms to ε = 1 on a
comparable map; the paper reports 0.3 s.
"""

from __future__ import annotations

import argparse
import statistics
import time

from rdkbook.planning import (
    heuristic_grid, lattice_heuristic, LatticeParams, EXAMPLE_GOAL, EXAMPLE_START, FIELD_GOAL, FIELD_START,
    MAP_DIR, load_map, Planner, synthetic_model, arastar_ids
)

SWEEP = (0.0, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0)


def median_time(fn, repeat: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def bench_map(name: str, path, start, goal, sweep, repeat: int, params: LatticeParams) -> None:
    m = load_map(path)
    model = synthetic_model()
    build_s, planner = median_time(lambda: Planner(m, model=model, params=params), min(repeat, 3))
    lattice = planner.lattice
    s, t = planner.state(start, "start"), planner.state(goal, "goal")
    k, row, col = lattice.state_of(t)
    indptr, target, edge_class = lattice.search_lists
    turns = "turns cost their time" if params.charge_turns else "free turns (the paper)"
    print(f"\n{name}: {m.shape[1]} × {m.shape[0]} cells at {m.resolution * 100:g} cm, 16 headings, RDK footprint, "
          f"{turns}")
    print(f"  lattice: {lattice.n_states} states, {lattice.n_edges} edges, {lattice.n_classes} cost classes; "
          f"built in {build_s:.2f} s (once per map and robot)")
    print(f"  {'μ':>7} {'re-cost':>9} {'heuristic':>10} {'first':>9} {'ε = 1':>9} {'expansions':>11} "
          f"{'first exp':>10} {'exp/s':>9} {'time [s]':>9} {'P':>6}  plan")
    previous = None
    for mu in sweep:
        recost_s, costs = median_time(lambda: lattice.costs(model, mu), repeat)
        heur_s, h = median_time(lambda: lattice_heuristic(heuristic_grid(lattice.cspace, model, (row, col), mu),
                                                          k, params).tolist(), repeat)
        runs = []
        for _ in range(repeat):
            runs.append(list(arastar_ids(s, t, indptr, target, edge_class, costs.cost_list, h)))
        first = statistics.median(r[0].elapsed for r in runs)
        last = statistics.median(r[-1].elapsed for r in runs)
        sols = runs[0]
        plan = planner.plan(start, goal, mu)
        summary = (round(plan.time, 1), round(plan.p_success, 3))  # what a reader of Fig. 7 would see
        changed = "same" if summary == previous else "changed"
        previous = summary
        print(f"  {mu:>7g} {recost_s * 1e3:>7.1f}ms {heur_s * 1e3:>8.1f}ms {first * 1e3:>7.1f}ms {last * 1e3:>7.1f}ms "
              f"{sols[-1].expansions:>11d} {sols[0].expansions:>10d} {sols[-1].expansions / last:>9.0f} "
              f"{plan.time:>9.2f} {plan.p_success:>6.3f}  {changed}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="runs per measurement (median; default 7)")
    parser.add_argument("--skip-field", action="store_true", help="only the 4 × 4 m map")
    args = parser.parse_args()
    example = MAP_DIR / "example_4x4.map"
    for params in (LatticeParams(), LatticeParams(charge_turns=False)):
        bench_map("4 × 4 m example", example, EXAMPLE_START, EXAMPLE_GOAL, SWEEP, args.repeat, params)
    if not args.skip_field:
        bench_map("20 × 20 m field", MAP_DIR / "field_20x20.map", FIELD_START, FIELD_GOAL, (0.0, 10.0, 100.0),
                  args.repeat, LatticeParams())


if __name__ == "__main__":
    main()
