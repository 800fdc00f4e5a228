"""The fast engine's build on the 20 × 20 m field and its 40 × 40 m tiling (issue 24, item 2): linear in the cells?

    python benchmarks/bench_lattice_build.py                  # 5 interleaved repetitions
    python benchmarks/bench_lattice_build.py --repeat 9 --json out.json

The build is what :class:`~rdkbook.planning.planner.Planner` does before it can search: the
configuration space (:func:`~rdkbook.planning.lattice.configuration_space`: footprint dilations and
exact distances per heading) and the lazy lattice's arrays
(:func:`~rdkbook.planning.lazy.build_lazy_lattice`: one step, corner exits and turns, sweeps) — the
``build_s`` of ``bench_planner_scale.py``'s cold queries, here alone and repeated.  Each build runs in a
fresh process, as a user's ``rdkbook plan`` does (its arrays' pages are new to the process too), after
the imports and after the compiled kernels are loaded by a plan on the example map (that load is not
the build's).  The 40 × 40 m map is the field tiled 2 × 2: four times the cells, the same obstacles.

Every time is divided by ``shared/bench/yardstick.py`` measured just before and just after its process
(their mean); the repetitions interleave the two maps, and each figure is the median over them.  The
target is the ratio of the two builds' yardstick multiples: at most 4.5 for four times the cells.
Printed beside: the CPU seconds of the build (less sensitive to other processes on the machine), the
stages (configuration space; one step; corner exits and turns; sweeps; the rest) and the process's
peak memory (VmHWM).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from bench_planner_scale import YARDSTICK, Yardstick, child_env, field_20, field_40, vm_hwm_mb  # noqa: E402

CASES = {"field_20": field_20, "field_40": field_40}
STAGES = ("cspace", "step", "exits_turns", "sweeps", "rest")
FLOOR = 4.5


def child(case: str) -> dict:
    """One build in this fresh process (module docstring)."""
    from rdkbook.planning import Planner, example_map
    from rdkbook.risk import load_success_model

    model = load_success_model()
    m, _, _ = CASES[case]()
    Planner(example_map(), model=model).plan((0.4, 0.875, 0.0), (1.0, 0.875, 0.0), 1.0)  # load the kernels
    marks: list[tuple[float, float]] = []

    def mark(*_) -> None:
        marks.append((time.perf_counter(), time.process_time()))

    mark()
    planner = Planner(m, model=model, engine="fast", progress=mark)
    mark()
    wall, cpu = ([b[i] - a[i] for a, b in zip(marks, marks[1:])] for i in (0, 1))
    return {"case": case, "cells": int(m.obstacle.size), "build_s": sum(wall), "build_cpu_s": sum(cpu),
            "stages_s": dict(zip(STAGES, wall)), "stages_cpu_s": dict(zip(STAGES, cpu)), "vm_hwm_mb": vm_hwm_mb(),
            "engine": planner.engine}


def run_child(case: str) -> dict:
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", case], capture_output=True,
                         text=True, env=child_env(), check=False)
    if out.returncode != 0:
        raise RuntimeError(f"child {case} failed:\n{out.stderr}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def median(values):
    return statistics.median(values)


def measure(repeat: int, yardstick_path: Path) -> dict:
    ys = Yardstick(yardstick_path)
    for case in CASES:  # bytecode and numba's caches, as after a user's first run
        run_child(case)
    runs: dict[str, list[tuple[dict, float]]] = {case: [] for case in CASES}
    for rep in range(repeat):
        for case in CASES:
            runs[case].append(ys.around(lambda: run_child(case)))
        print(f"  repetition {rep + 1}/{repeat} done", flush=True)
    report: dict = {"repeat": repeat, "cases": {}}
    for case, v in runs.items():
        report["cases"][case] = {
            "cells": v[0][0]["cells"], "build_s": median([r["build_s"] for r, _ in v]),
            "build_x": median([r["build_s"] / y for r, y in v]), "build_cpu_s": median([r["build_cpu_s"] for r, _ in v]),
            "stages_s": {s: median([r["stages_s"][s] for r, _ in v]) for s in STAGES},
            "stages_cpu_s": {s: median([r["stages_cpu_s"][s] for r, _ in v]) for s in STAGES},
            "vm_hwm_mb": median([r["vm_hwm_mb"] for r, _ in v])}
    small, large = report["cases"]["field_20"], report["cases"]["field_40"]
    report["ratio_x"] = large["build_x"] / small["build_x"]
    report["ratio_cpu"] = large["build_cpu_s"] / small["build_cpu_s"]
    report["ratio_per_repetition"] = [a[0]["build_s"] / a[1] / (b[0]["build_s"] / b[1])
                                      for a, b in zip(runs["field_40"], runs["field_20"])]
    report["yardstick_s"] = median(ys.values)
    report["yardstick_range"] = (min(ys.values), max(ys.values))
    return report


def print_report(r: dict) -> None:
    print(f"\nyardstick around every process: median {r['yardstick_s'] * 1e3:.1f} ms, "
          f"{r['yardstick_range'][0] * 1e3:.1f}–{r['yardstick_range'][1] * 1e3:.1f} ms over the run")
    print(f"\n{'build (fresh process)':<16} {'cells':>7} {'wall':>7} {'× yard':>7} {'CPU':>7}   stages, wall / CPU: "
          + ", ".join(STAGES) + f" {'VmHWM':>7}")
    for case, c in r["cases"].items():
        stages = "  ".join(f"{c['stages_s'][s]:.3f}/{c['stages_cpu_s'][s]:.3f}" for s in STAGES)
        print(f"{case:<16} {c['cells']:>7} {c['build_s']:>6.3f}s {c['build_x']:>6.2f}× {c['build_cpu_s']:>6.3f}s   "
              f"{stages} {c['vm_hwm_mb']:>5.0f}MB")
    per = ", ".join(f"{x:.2f}" for x in r["ratio_per_repetition"])
    print(f"\n40 × 40 m build / 20 × 20 m build (4× the cells): {r['ratio_x']:.2f}× in yardsticks "
          f"(floor ≤ {FLOOR}×; each repetition: {per}), {r['ratio_cpu']:.2f}× in CPU seconds")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="interleaved repetitions (median; default 5)")
    parser.add_argument("--yardstick", type=Path, default=YARDSTICK, help="path of yardstick.py")
    parser.add_argument("--json", type=Path, default=None, help="also write every figure to this JSON file")
    parser.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(child(args.child)))
        return
    report = measure(args.repeat, args.yardstick)
    print_report(report)
    if args.json:
        args.json.write_text(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
