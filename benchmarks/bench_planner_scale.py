"""The planner at scale (issue 11): every target as a ratio to the machine yardstick, beside SBPL.

    python benchmarks/bench_planner_scale.py              # all cases (a few minutes)
    python benchmarks/bench_planner_scale.py --skip-1cm   # without the 6 × 6 m map at 1 cm
    python benchmarks/bench_planner_scale.py --repeat 3   # medians of 3 cold processes per case

Times are divided by ``../shared/bench/yardstick.py`` (scipy's Dijkstra over a 16-connected
400 × 400 grid, median of 5) measured in this same run, so the figures hold on any machine; the
yardstick is measured in each query's process just before and just after the query (the mean of
the two), because this machine's load changes from minute to minute.

- **Cold queries** run each in a fresh process (imports excluded, reported separately): build the
  lazy lattice (configuration space included), eq. 9 cost table, heuristic, ARA* to ε = 1, with the
  measured success model (``rdkbook.risk.success.load_success_model``), μ = 10, default lattice
  parameters (corners charged).  numba is imported with the rest; the compiled kernels are then
  loaded from numba's cache by a tiny warm-up plan; that load time is printed too, and the cold
  query with it.
- **Compile time**: a fresh process with an empty ``NUMBA_CACHE_DIR`` plans once (compiling every
  kernel), a second process with that cache loads them.
- **Peak RSS**: ``ru_maxrss`` of the query's process (imports included).
- **Example 1, warm planner, new μ**: a :class:`~rdkbook.planning.planner.Planner` that has planned once
  plans again at a μ it has not seen (cost table, heuristic, ARA* to ε = 1, segments).

SBPL's figures are those the issue measured (SBPL 1.3.1 on our lattice, same machine), in the same
units.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
YARDSTICK = HERE.parent.parent / "shared" / "bench" / "yardstick.py"

#: SBPL 1.3.1 on our lattice (issue 11): yardstick ratios, MB, and the 40 × 40 m seconds / GB.
SBPL = {"cold_x": 41.0, "first_x": 0.72, "rss_mb": 326.0, "cold40_s": 7.7, "rss40_gb": 0.94}
MU = 10.0


# ---------------------------------------------------------------------- the maps
def field_20():
    from rdkbook.planning import FIELD_GOAL, FIELD_START, MAP_DIR, load_map

    return load_map(MAP_DIR / "field_20x20.map"), FIELD_START, FIELD_GOAL


def field_40():
    import numpy as np

    from rdkbook.planning import Map

    m, start, _ = field_20()
    tiled = Map(np.tile(m.obstacle, (2, 2)), np.tile(m.terrain, (2, 2)), m.terrains, m.resolution, "field_40x40")
    return tiled, start, (39.5, 39.5, 0.0)


def field_6_at_1cm():
    """The lower-left 6 × 6 m of the 20 × 20 m field, upsampled from 5 cm to 1 cm cells; the goal is
    the free point nearest (5.5, 5.5) m with no obstacle within 0.45 m (the footprint fits there at
    every heading)."""
    import numpy as np

    from rdkbook.planning import Map

    m, start, _ = field_20()
    n = int(round(6.0 / m.resolution))
    obstacle = np.repeat(np.repeat(m.obstacle[:n, :n], 5, axis=0), 5, axis=1)
    terrain = np.repeat(np.repeat(m.terrain[:n, :n], 5, axis=0), 5, axis=1)
    fine = Map(obstacle, terrain, m.terrains, 0.01, "field_6x6_1cm")
    goal = _free_point(m.obstacle[:n, :n], m.resolution, (5.5, 5.5), 0.45)
    return fine, start, (goal[0], goal[1], 0.0)


def _free_point(obstacle, resolution, near, radius):
    import numpy as np
    from scipy import ndimage

    ny, nx = obstacle.shape
    dist = ndimage.distance_transform_edt(np.pad(~obstacle, 1, constant_values=False))[1:-1, 1:-1] * resolution
    ys, xs = (np.indices((ny, nx)) + 0.5) * resolution
    ok = dist > radius + resolution
    d = np.where(ok, np.hypot(xs - near[0], ys - near[1]), np.inf)
    row, col = np.unravel_index(np.argmin(d), d.shape)
    return float(xs[row, col]), float(ys[row, col])


CASES = {"field_20": field_20, "field_40": field_40, "field_6_1cm": field_6_at_1cm}


# ---------------------------------------------------------------------- child processes
def _peak_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def child_cold(case: str, yardstick_path: str, y_before: float) -> dict:
    """One cold query in this (fresh) process; the yardstick is measured by the parent just before
    and by this process just after the query (after its peak RSS is read: the yardstick's graph
    takes memory too), and the query is expressed in their mean."""
    t_import = time.perf_counter()
    import numpy as np  # noqa: F401

    import rdkbook.planning._kernels  # noqa: F401  (numba itself: an import)
    from rdkbook.planning import example_map
    from rdkbook.planning import Planner
    from rdkbook.risk import load_success_model

    model = load_success_model()
    m, start, goal = CASES[case]()
    imports_s = time.perf_counter() - t_import
    rss_imports = _peak_mb()
    t0 = time.perf_counter()
    Planner(example_map(), model=model).plan((0.4, 0.875, 0.0), (1.0, 0.875, 0.0), 1.0)  # load the kernels
    load_s = time.perf_counter() - t0
    rss_loaded = _peak_mb()

    t0 = time.perf_counter()
    planner = Planner(m, model=model)
    t1 = time.perf_counter()
    s, t = planner.state(start, "start"), planner.state(goal, "goal")
    planner.cost_table(MU)
    t2 = time.perf_counter()
    planner.heuristic_grid(t, MU)
    t3 = time.perf_counter()
    solutions = list(planner.search(start, goal, MU))
    t4 = time.perf_counter()
    assert solutions and solutions[-1].eps == 1.0, "no ε = 1 solution"
    peak = _peak_mb()
    y = (y_before + load_yardstick(Path(yardstick_path))()) / 2
    return {
        "case": case, "cells": list(m.shape), "states": 16 * m.shape[0] * m.shape[1],
        "imports_s": imports_s, "kernel_load_s": load_s, "build_s": t1 - t0, "costs_s": t2 - t1,
        "heuristic_s": t3 - t2, "first_s": solutions[0].elapsed, "eps1_s": solutions[-1].elapsed,
        "search_s": t4 - t3, "cold_s": t4 - t0, "expansions": solutions[-1].expansions,
        "first_expansions": solutions[0].expansions, "cost": solutions[-1].cost,
        "rss_after_imports_mb": rss_imports, "rss_after_kernel_load_mb": rss_loaded, "peak_rss_mb": peak,
        "yardstick_s": y, "cold_x": (t4 - t0) / y, "cold_load_x": (t4 - t0 + load_s) / y,
        "first_x": solutions[0].elapsed / y, "build_x": (t1 - t0) / y, "heuristic_x": (t3 - t2) / y,
        "eps1_x": solutions[-1].elapsed / y,
    }


def child_compile() -> dict:
    """Plan once on the example map; with an empty cache this compiles every kernel."""
    from rdkbook.planning import example_map
    from rdkbook.planning import Planner, synthetic_model

    planner = Planner(example_map(), model=synthetic_model())
    t0 = time.perf_counter()
    planner.plan((0.4, 0.875, 0.0), (3.6, 0.875, 0.0), 1.0)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    planner.plan((0.4, 0.875, 0.0), (3.6, 0.875, 0.0), 2.0)
    second = time.perf_counter() - t0
    return {"first_plan_s": first, "second_plan_s": second}


def run_child(args: list[str], env: dict | None = None) -> dict:
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), *args], capture_output=True, text=True,
                         env={**os.environ, **(env or {})}, check=False)
    if out.returncode != 0:
        raise RuntimeError(f"child {args} failed:\n{out.stderr}")
    return json.loads(out.stdout.strip().splitlines()[-1])


# ---------------------------------------------------------------------- the warm Example 1 query
def warm_example_1(repeat: int) -> dict:
    from rdkbook.planning import example_1
    from rdkbook.risk import load_success_model

    ex = example_1()
    planner = ex.planner(load_success_model())
    planner.plan(ex.start, ex.goal, MU)
    times = []
    for i in range(repeat):
        mu = MU * 1.25 + 0.37 * i  # a μ the planner has not seen
        t0 = time.perf_counter()
        p = planner.plan(ex.start, ex.goal, mu)
        times.append(time.perf_counter() - t0)
        assert p.found and p.eps == 1.0
    return {"warm_new_mu_s": statistics.median(times), "expansions": p.expansions}


# ---------------------------------------------------------------------- the report
def load_yardstick(path: Path):
    import importlib.util

    spec = importlib.util.spec_from_file_location("yardstick", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.yardstick


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="cold processes per case (median; default 3)")
    parser.add_argument("--skip-1cm", action="store_true", help="skip the 6 × 6 m map at 1 cm")
    parser.add_argument("--skip-40", action="store_true", help="skip the 40 × 40 m field")
    parser.add_argument("--skip-compile", action="store_true", help="skip the compile-time measurement")
    parser.add_argument("--yardstick", default=str(YARDSTICK), help="path of yardstick.py")
    parser.add_argument("--child", default=None, help=argparse.SUPPRESS)
    parser.add_argument("--y-before", type=float, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child == "compile":
        print(json.dumps(child_compile()))
        return
    if args.child:
        print(json.dumps(child_cold(args.child, args.yardstick, args.y_before)))
        return

    yardstick = load_yardstick(Path(args.yardstick))
    y0 = yardstick()
    print(f"yardstick (before): {y0 * 1e3:.1f} ms")
    results = {}
    cases = ["field_20"] + ([] if args.skip_40 else ["field_40"]) + ([] if args.skip_1cm else ["field_6_1cm"])
    for case in cases:
        runs = [run_child(["--child", case, "--yardstick", args.yardstick, "--y-before", repr(yardstick())])
                for _ in range(args.repeat if case == "field_20" else 1)]
        results[case] = {k: (statistics.median(r[k] for r in runs) if isinstance(runs[0][k], float) else runs[0][k])
                         for k in runs[0]}
        r = results[case]
        print(f"{case}: {r['cells'][1]} × {r['cells'][0]} cells, {r['states']} states; build {r['build_s']:.3f} s, "
              f"costs {r['costs_s'] * 1e3:.1f} ms, heuristic {r['heuristic_s'] * 1e3:.1f} ms, first solution "
              f"{r['first_s'] * 1e3:.1f} ms ({r['first_expansions']} exp.), ε = 1 {r['eps1_s']:.3f} s "
              f"({r['expansions']} exp., {r['expansions'] / r['eps1_s']:.0f}/s); cold {r['cold_s']:.3f} s "
              f"(+ {r['kernel_load_s']:.3f} s loading the compiled kernels, imports {r['imports_s']:.2f} s); "
              f"peak RSS {r['peak_rss_mb']:.0f} MB ({r['rss_after_imports_mb']:.0f} MB after imports, "
              f"{r['rss_after_kernel_load_mb']:.0f} MB with the kernels loaded); yardstick then "
              f"{r['yardstick_s'] * 1e3:.1f} ms: cold {r['cold_x']:.1f}×, build {r['build_x']:.1f}×, heuristic "
              f"{r['heuristic_x']:.2f}×, first {r['first_x']:.2f}×, ε = 1 {r['eps1_x']:.1f}×")
    yw0 = yardstick()
    warm = warm_example_1(5)
    warm["yardstick_s"] = (yw0 + yardstick()) / 2
    print(f"example_1 warm planner, new μ → ε = 1: {warm['warm_new_mu_s'] * 1e3:.1f} ms ({warm['expansions']} exp.)")
    compile_ = None
    if not args.skip_compile:
        with tempfile.TemporaryDirectory() as cache:
            fresh = run_child(["--child", "compile"], {"NUMBA_CACHE_DIR": cache})
            cached = run_child(["--child", "compile"], {"NUMBA_CACHE_DIR": cache})
        compile_ = {"compile_s": fresh["first_plan_s"] - fresh["second_plan_s"],
                    "load_s": cached["first_plan_s"] - cached["second_plan_s"]}
        print(f"compile (empty cache): {compile_['compile_s']:.1f} s; loading from the cache: {compile_['load_s']:.2f} s")
    y1 = yardstick()
    y = (y0 + y1) / 2
    print(f"yardstick (after): {y1 * 1e3:.1f} ms; using {y * 1e3:.1f} ms")

    f20 = results["field_20"]
    rows = [
        ("cold query 20×20 (build+heuristic+ARA* ε=1)", f"{f20['cold_s']:.3f} s", f20["cold_x"], "≤ 41×",
         "≤ 15×", f"{SBPL['cold_x']:g}×", f20["cold_x"] / SBPL["cold_x"]),
        ("  … with loading the compiled kernels", f"{f20['cold_s'] + f20['kernel_load_s']:.3f} s",
         f20["cold_load_x"], "", "", f"{SBPL['cold_x']:g}×", f20["cold_load_x"] / SBPL["cold_x"]),
        ("first solution ε=3 (search only)", f"{f20['first_s'] * 1e3:.1f} ms", f20["first_x"], "≤ 1×", "≤ 0.5×",
         f"{SBPL['first_x']:g}×", f20["first_x"] / SBPL["first_x"]),
        ("peak RSS 20×20", f"{f20['peak_rss_mb']:.0f} MB", None, "≤ 400 MB", "≤ 250 MB", f"{SBPL['rss_mb']:g} MB",
         f20["peak_rss_mb"] / SBPL["rss_mb"]),
    ]
    if "field_40" in results:
        f40 = results["field_40"]
        rows += [("cold query 40×40 / the 20×20 query", f"{f40['cold_s']:.3f} s", f40["cold_x"] / f20["cold_x"],
                  "≤ 5× (of 20×20)", "—", f"{SBPL['cold40_s']:g} s", None),
                 ("  40×40 in yardsticks", "", f40["cold_x"], "", "", "", None),
                 ("peak RSS 40×40", f"{f40['peak_rss_mb'] / 1024:.2f} GB", None, "≤ 1.5 GB", "—",
                  f"{SBPL['rss40_gb']:g} GB", f40["peak_rss_mb"] / 1024 / SBPL["rss40_gb"])]
    if "field_6_1cm" in results:
        f6 = results["field_6_1cm"]
        rows += [("cold query 6×6 m at 1 cm", f"{f6['cold_s']:.3f} s", f6["cold_x"], "≤ 400×", "—", "—", None),
                 ("peak RSS 6×6 m at 1 cm", f"{f6['peak_rss_mb'] / 1024:.2f} GB", None, "≤ 1.5 GB", "—", "—", None)]
    rows.append(("Example 1 warm planner, new μ → ε=1", f"{warm['warm_new_mu_s'] * 1e3:.1f} ms",
                 warm["warm_new_mu_s"] / warm["yardstick_s"], "≤ 1×", "≤ 0.3×", "—", None))
    print(f"\n{'figure':<46} {'measured':>10} {'× yardstick':>12} {'floor':>16} {'goal':>9} {'SBPL':>8} "
          f"{'ours/SBPL':>9}")
    for name, measured, ratio, floor, goal, sbpl, rel in rows:
        ratio_s = "" if ratio is None else f"{ratio:.2f}×"
        rel_s = "" if rel is None else f"{rel:.2f}"
        print(f"{name:<46} {measured:>10} {ratio_s:>12} {floor:>16} {goal:>9} {sbpl:>8} {rel_s:>9}")
    if "field_40" in results:
        f40 = results["field_40"]
        print(f"\n40×40 against SBPL's {SBPL['cold40_s']} s: SBPL's 20×20 cold query was {SBPL['cold_x']:g} yardsticks "
              f"(1.14 s), so its 40×40 query about {SBPL['cold_x'] * SBPL['cold40_s'] / 1.14:.0f}; ours takes "
              f"{f40['cold_x']:.1f} yardsticks at 40×40 m.")
    if compile_:
        print(f"compile time (first call ever, cached afterwards): {compile_['compile_s']:.1f} s "
              f"= {compile_['compile_s'] / y:.0f}× yardstick; cache load {compile_['load_s']:.2f} s")


if __name__ == "__main__":
    main()
