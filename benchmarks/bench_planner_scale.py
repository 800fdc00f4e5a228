"""The planner at scale (issues 11, 24): whole processes, cold queries and memory beside SBPL, measured.

    python benchmarks/bench_planner_scale.py --sbpl /work/scratch-sbpl/build   # SBPL 1.3.1 measured too
    python benchmarks/bench_planner_scale.py --repeat 5 --skip-40                # without the 40 × 40 m field
    python benchmarks/bench_planner_scale.py --json out.json                     # every figure as JSON

Every time is divided by ``shared/bench/yardstick.py`` (found beside the checkout) (scipy's Dijkstra over a 16-connected
400 × 400 grid, median of 5), measured by this process just before and just after each measured
process (their mean), because this machine's load changes from minute to minute; the repetitions
are interleaved (every process of a repetition, then the next repetition) and each figure is the
median over them.

- **Whole processes**, from ``exec`` to exit: ``rdkbook plan`` (the installed console script: its
  imports, the success table, the build, the search, the output) on the 20 × 20 m field (its
  terrain at μ = 10, and all carpet at μ = 0, SBPL's problem) and on Example 1; a fresh interpreter
  running :class:`~rdkbook.planning.planner.Planner` (the default engine) on the same; SBPL's driver
  (``sbpl_driver.cpp``: reading the environment and primitives, ARA* to ε = 1) on the all-carpet maps.
  Before the measurements one run of each fills the bytecode caches (``.pyc``) and numba's cache, as
  on a user's machine after the first run.
- **Peak memory**: ``VmHWM`` of ``/proc/self/status`` read at the end of the process itself (not
  ``ru_maxrss``, which after a fork counts the parent's pages).
- **Imports on the plan path**: what ``rdkbook plan`` imports before it plans, in a fresh process:
  seconds and ``VmHWM`` (numba is not among them: it is imported when the first kernel runs, and
  counted with loading the kernels).
- **Cold queries** in a fresh process, after the imports and after the compiled kernels are loaded
  (a tiny plan; that load is reported beside): build, cost table, heuristic, ARA* from ε = 3 to 1.
  SBPL's cold query is its driver's: reading the environment and primitives, the heuristic, ARA*.
- **Example 1, phase by phase**: the work of ``rdkbook plan`` on Example 1 (all carpet, μ = 0) in
  fresh processes with a perf counter around each phase (numpy's import, the other imports, the
  success table, its turn paths' index, the planner, the search, the promise of the chosen plan, the
  output), and the interpreter's own start (``python -c pass``).
- **Example 1, warm planner, new μ**: a planner that has planned once plans again at a μ it has not
  seen, as a notebook's slider does.
- **First compile**: ``rdkbook warmup`` with an empty numba cache, then the first ``rdkbook plan`` after it.
- **Engine crossover**: ``rdkbook plan --engine eager`` and ``--engine fast`` on square cut-outs of
  the field (what ``--engine auto``'s threshold rests on).

SBPL (``--sbpl DIR``: an SBPL 1.3.1 build folder, e.g. from ``git clone https://github.com/sbpl/sbpl``,
``git checkout 4d65484``, ``cmake`` and ``make`` in a scratch folder outside this project) runs the
planner's *current* lattice: ``sbpl_lattice.py`` writes its primitives and edge costs (the planner's
times at μ = 0 on carpet) and the environment files; the driver is compiled against that build.
Without ``--sbpl`` the SBPL figures printed are old ones (:data:`SBPL_OLD`), and the report says so.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: ``shared/bench/yardstick.py`` beside the checkout (or beside a folder holding it, as a worktree's).
YARDSTICK = next((p / "shared" / "bench" / "yardstick.py" for p in HERE.parents
                  if (p / "shared" / "bench" / "yardstick.py").exists()), HERE.parent.parent / "shared" / "bench" / "yardstick.py")
MU = 10.0
#: SBPL 1.3.1 as issue 24 measured it (the planner's lattice of then: 1/2/4 steps and ±1/±2-heading
#: corners with their exits, costs the planner's times at μ = 0 on carpet; a 2-core machine under load):
#: old figures, printed only when SBPL cannot be measured in this run.
SBPL_OLD = {"field_whole_s": 1.4, "field_cold_s": 1.46, "field_cold_x": 49.0, "field_vm_hwm_mb": 300.0,
            "field40_cold_s": 7.3, "example_1_whole_s": 0.1}


# ---------------------------------------------------------------------- maps and problems
#: The 20 × 20 m field's map file (``--field``; default the shipped one).
FIELD_MAP = os.environ.get("RDKBOOK_BENCH_FIELD")


def field_20():
    from rdkbook.planning import FIELD_GOAL, FIELD_START, MAP_DIR, load_map

    return load_map(FIELD_MAP or MAP_DIR / "field_20x20.map"), FIELD_START, FIELD_GOAL


def field_40():
    import numpy as np

    from rdkbook.planning import Map

    m, start, _ = field_20()
    tiled = Map(np.tile(m.obstacle, (2, 2)), np.tile(m.terrain, (2, 2)), m.terrains, m.resolution, "field_40x40")
    return tiled, start, (39.5, 39.5, 0.0)


def example_1():
    from rdkbook.planning import example_1 as ex1

    ex = ex1()
    return ex.map, ex.start, ex.goal


def field_6_at_1cm():
    """The lower-left 6 × 6 m of the 20 × 20 m field, upsampled from 5 cm to 1 cm cells; the goal is
    the free point nearest (5.5, 5.5) m with no obstacle within 0.45 m."""
    import numpy as np

    from rdkbook.planning import Map

    m, start, _ = field_20()
    n = int(round(6.0 / m.resolution))
    obstacle = np.repeat(np.repeat(m.obstacle[:n, :n], 5, axis=0), 5, axis=1)
    terrain = np.repeat(np.repeat(m.terrain[:n, :n], 5, axis=0), 5, axis=1)
    fine = Map(obstacle, terrain, m.terrains, 0.01, "field_6x6_1cm")
    goal = _free_point(m.obstacle[:n, :n], m.resolution, (5.5, 5.5), 0.45)
    return fine, start, (goal[0], goal[1], 0.0)


def cut_out(side_m: float):
    """The lower-left ``side_m`` × ``side_m`` of the field, from (0.5, 0.5) to the free point nearest
    its far corner less 0.7 m."""
    from rdkbook.planning import Map

    m, start, _ = field_20()
    n = int(round(side_m / m.resolution))
    part = Map(m.obstacle[:n, :n], m.terrain[:n, :n], m.terrains, m.resolution, f"field_{side_m:g}m")
    goal = _free_point(part.obstacle, m.resolution, (side_m - 0.7, side_m - 0.7), 0.45)
    return part, start, (goal[0], goal[1], 0.0)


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


def all_carpet(m):
    import numpy as np

    from rdkbook.planning import Map

    return Map(m.obstacle, np.zeros_like(m.terrain), ("carpet",), m.resolution, f"{m.name}_carpet")


CASES = {"field_20": field_20, "field_40": field_40, "example_1": example_1, "field_6_1cm": field_6_at_1cm}


# ---------------------------------------------------------------------- child processes (this file, --child)
def vm_hwm_mb() -> float:
    """This process's peak resident memory [MB] (VmHWM; ru_maxrss would count a forking parent's pages)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError("no VmHWM in /proc/self/status")


def child_imports() -> dict:
    """What ``rdkbook plan`` imports before it plans (the fast engine's modules included), and then numba."""
    t0 = time.perf_counter()
    import rdkbook.cli  # noqa: F401
    import rdkbook.planning.fastsearch  # noqa: F401
    import rdkbook.planning.lattice  # noqa: F401
    import rdkbook.planning.lazy  # noqa: F401
    import rdkbook.planning.planner  # noqa: F401
    import rdkbook.risk.success  # noqa: F401
    imports_s = time.perf_counter() - t0
    mb = vm_hwm_mb()
    loaded = set(sys.modules)
    t0 = time.perf_counter()
    import numba  # noqa: F401
    numba_s = time.perf_counter() - t0
    return {"imports_s": imports_s, "imports_mb": mb, "numba_import_s": numba_s, "with_numba_mb": vm_hwm_mb(),
            "loaded": sorted(m for m in ("numpy", "numba", "scipy", "pandas", "matplotlib", "dask", "tqdm", "pymunk")
                             if m in loaded)}


def child_cold(case: str, carpet: bool, mu: float) -> dict:
    """One cold query in this fresh process (module docstring)."""
    t0 = time.perf_counter()
    from rdkbook.planning import Planner, example_map
    from rdkbook.risk import load_success_model

    model = load_success_model()
    m, start, goal = CASES[case]()
    m = all_carpet(m) if carpet else m
    imports_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    Planner(example_map(), model=model).plan((0.4, 0.875, 0.0), (1.0, 0.875, 0.0), 1.0)  # load the kernels
    load_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    planner = Planner(m, model=model)
    t1 = time.perf_counter()
    s, t = planner.state(start, "start"), planner.state(goal, "goal")
    planner.cost_table(mu)
    planner.heuristic_grid(t, mu)
    t2 = time.perf_counter()
    solutions = list(planner.search(start, goal, mu))
    t3 = time.perf_counter()
    assert solutions and solutions[-1].eps == 1.0, "no ε = 1 solution"
    return {"case": case, "carpet": carpet, "mu": mu, "cells": list(m.shape), "imports_s": imports_s,
            "kernel_load_s": load_s, "build_s": t1 - t0, "costs_heuristic_s": t2 - t1, "first_s": solutions[0].elapsed,
            "search_s": t3 - t2, "cold_s": t3 - t0, "expansions": solutions[-1].expansions,
            "first_expansions": solutions[0].expansions, "cost": solutions[-1].cost, "vm_hwm_mb": vm_hwm_mb()}


def child_phases(case: str, carpet: bool, mu: float) -> dict:
    """``rdkbook plan``'s work in this fresh process, phase by phase (perf counters, as ``rdkbook.cli``'s
    ``plan`` does it): numpy's import (one BLAS thread, as ``rdkbook plan`` starts it), the rest of the
    imports, the command line's parser, the success table, its turn paths' index (the plan's promise
    reads them), the engine's choice (binding the kernels to their build), the planner (configuration
    space, lattice), the search, the chosen plan's promise, the output.  Not in it: the interpreter's
    start (measured beside) and its end (``rdkbook plan`` ends without the teardown, ``rdkbook.cli.run``)."""
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    marks = [("start", time.perf_counter())]
    import numpy  # noqa: F401

    marks.append(("numpy", time.perf_counter()))
    import contextlib
    import io

    import rdkbook.cli as cli
    import rdkbook.planning.promise as promise
    from rdkbook.planning.lattice import RDK_FOOTPRINT, LatticeParams
    from rdkbook.planning.planner import Planner, engine_for, kernels_cold
    from rdkbook.risk.success import load_success_model

    marks.append(("rdkbook imports", time.perf_counter()))
    argv = ["plan", "--map", "m", "--start", "0,0,0", "--goal", "1,0,0", "--mu", "0"]
    cli.build_parser(argv[0]).parse_known_args(argv)  # as cli.main: the plan subcommand's options alone
    marks.append(("command line parser", time.perf_counter()))
    m, start, goal = CASES[case]()
    m = all_carpet(m) if carpet else m
    marks.append(("map", time.perf_counter()))
    model = load_success_model(cli.DEFAULT_SUCCESS)
    marks.append(("success table", time.perf_counter()))
    if model.turn_paths is not None:
        len(model.turn_paths)  # the index the promise would make on its first look
    marks.append(("turn paths index", time.perf_counter()))
    if engine_for(m, "auto") == "fast":  # as cli's plan: the first-compile notice's check binds the kernels
        kernels_cold()
    marks.append(("engine, kernels bound", time.perf_counter()))
    planner = Planner(m, RDK_FOOTPRINT, model, LatticeParams(), engine="auto")
    marks.append(("Planner (C-space, lattice)", time.perf_counter()))
    real = promise.promised_segments

    def timed_promise(*args, **kwargs):
        marks.append(("search", time.perf_counter()))
        out = real(*args, **kwargs)
        marks.append(("promise of the plan", time.perf_counter()))
        return out

    promise.promised_segments = timed_promise
    result = planner.plan(start, goal, mu)
    marks.append(("rest of plan()", time.perf_counter()))
    with contextlib.redirect_stdout(io.StringIO()):
        for seg in result.segments:
            print(seg)
    marks.append(("output", time.perf_counter()))
    assert result.found
    return {"phases": {name: t - marks[i][1] for i, (name, t) in enumerate(marks[1:])}, "engine": planner.engine,
            "total_s": marks[-1][1] - marks[0][1]}


def child_warm_example_1(repeat: int) -> dict:
    """A warm planner (the default engine, as a notebook makes it) re-planning Example 1 at new μ."""
    from rdkbook.planning import example_1 as ex1
    from rdkbook.risk import load_success_model

    ex = ex1()
    planner = ex.planner(load_success_model())
    planner.plan(ex.start, ex.goal, MU)
    times = []
    for i in range(repeat):
        mu = MU * 1.25 + 0.37 * i  # a μ the planner has not seen
        t0 = time.perf_counter()
        p = planner.plan(ex.start, ex.goal, mu)
        times.append(time.perf_counter() - t0)
        assert p.found and p.eps == 1.0
    return {"warm_new_mu_s": statistics.median(times), "expansions": p.expansions, "engine": planner.engine}


#: A fresh interpreter running the Planner, with its peak memory (``--child planner``).
PLANNER_CODE = """
import json, sys
from rdkbook.planning import Planner, load_map
m = load_map(sys.argv[1])
start, goal, mu = json.loads(sys.argv[2]), json.loads(sys.argv[3]), float(sys.argv[4])
p = Planner(m).plan(tuple(start), tuple(goal), mu)
assert p.found
"""

#: ``rdkbook plan`` run in-process by a wrapper that reports the process's VmHWM on stderr at the end.
CLI_MEMORY_CODE = """
import sys
from rdkbook.cli import main
status = main(sys.argv[1:])
with open("/proc/self/status") as f:
    hwm = [line.split()[1] for line in f if line.startswith("VmHWM:")][0]
print("VmHWM_kB", hwm, file=sys.stderr)
sys.exit(status)
"""


# ---------------------------------------------------------------------- running processes
def child_env(extra: dict | None = None) -> dict:
    """The environment of the measured processes: a user's (bytecode caches written and read)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    return {**env, **(extra or {})}


def run_child(args: list[str], env: dict | None = None) -> dict:
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", *args], capture_output=True,
                         text=True, env=child_env(env), check=False)
    if out.returncode != 0:
        raise RuntimeError(f"child {args} failed:\n{out.stderr}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def timed(argv: list[str], env: dict | None = None, ok=(0,)) -> tuple[float, subprocess.CompletedProcess]:
    """Wall seconds of one whole process, exec to exit."""
    t0 = time.perf_counter()
    proc = subprocess.run(argv, capture_output=True, text=True, env=child_env(env), check=False)
    elapsed = time.perf_counter() - t0
    if proc.returncode not in ok:
        raise RuntimeError(f"{' '.join(map(str, argv))} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    return elapsed, proc


def load_yardstick(path: Path):
    import importlib.util

    spec = importlib.util.spec_from_file_location("yardstick", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.yardstick


class Yardstick:
    """The yardstick around each measured process: ``around(f)`` → ``(f(), mean yardstick [s])``."""

    def __init__(self, path: Path) -> None:
        self.measure = load_yardstick(path)
        self.values: list[float] = []
        self.loads: list[float] = []  # the 1-minute load average at each measurement (other work on the machine)

    def around(self, f):
        y0 = self.measure()
        result = f()
        y1 = self.measure()
        self.values += [y0, y1]
        self.loads.append(os.getloadavg()[0])
        return result, (y0 + y1) / 2


# ---------------------------------------------------------------------- SBPL
def build_sbpl_driver(sbpl_dir: Path, work: Path) -> Path:
    """Compile ``sbpl_driver.cpp`` against an SBPL build folder (its ``libsbpl.so``; the headers of the
    source folder its ``CMakeCache.txt`` names)."""
    cache = (sbpl_dir / "CMakeCache.txt").read_text()
    source = next(line.split("=", 1)[1] for line in cache.splitlines()
                  if line.startswith(("sbpl_SOURCE_DIR:", "CMAKE_HOME_DIRECTORY:")))
    include = Path(source) / "src" / "include"
    if not (include / "sbpl" / "headers.h").exists() or not (sbpl_dir / "libsbpl.so").exists():
        raise FileNotFoundError(f"--sbpl {sbpl_dir}: expected libsbpl.so there and sbpl/headers.h under {include}")
    exe = work / "sbpl_driver"
    cxx = shutil.which("g++") or shutil.which("c++")
    if cxx is None:
        raise FileNotFoundError("no C++ compiler (g++ or c++) to build the SBPL driver")
    subprocess.run([cxx, "-O2", "-std=c++11", "-w", f"-I{include}", str(HERE / "sbpl_driver.cpp"), f"-L{sbpl_dir}",
                    "-lsbpl", f"-Wl,-rpath,{sbpl_dir}", "-o", str(exe)], check=True, capture_output=True, text=True)
    return exe


def sbpl_argv(exe: Path, problem: dict, footprint) -> list[str]:
    return [str(exe), problem["env"], problem["mprim"], problem["costs"], repr(footprint.length / 2),
            repr(footprint.width / 2), "3", "0.5"]


def sbpl_result(proc: subprocess.CompletedProcess) -> dict:
    return json.loads(proc.stdout.strip().splitlines()[-1])


# ---------------------------------------------------------------------- the run
def median(values):
    return statistics.median(values) if values else float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="interleaved repetitions (median; default 3)")
    parser.add_argument("--sbpl", type=Path, default=None, help="an SBPL 1.3.1 build folder: measure SBPL too")
    parser.add_argument("--skip-40", action="store_true", help="skip the 40 × 40 m field")
    parser.add_argument("--skip-1cm", action="store_true", help="skip the 6 × 6 m map at 1 cm")
    parser.add_argument("--skip-compile", action="store_true", help="skip the first-compile measurement")
    parser.add_argument("--skip-crossover", action="store_true", help="skip the eager/fast crossover")
    parser.add_argument("--yardstick", type=Path, default=YARDSTICK, help="path of yardstick.py")
    parser.add_argument("--json", type=Path, default=None, help="also write every figure to this JSON file")
    parser.add_argument("--field", type=Path, default=None,
                        help="the 20 × 20 m field's map file (default: the shipped data/maps/field_20x20.map)")
    parser.add_argument("--child", nargs="+", default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.field is not None:  # for this process and the children it starts
        global FIELD_MAP
        FIELD_MAP = os.environ["RDKBOOK_BENCH_FIELD"] = str(args.field.resolve())
    if args.child:
        kind = args.child[0]
        result = (child_imports() if kind == "imports" else child_warm_example_1(int(args.child[1]))
                  if kind == "warm" else child_phases(args.child[1], args.child[2] == "carpet", float(args.child[3]))
                  if kind == "phases" else child_cold(kind, args.child[1] == "carpet", float(args.child[2])))
        print(json.dumps(result))
        return
    with tempfile.TemporaryDirectory(prefix="rdkbook-bench-") as work:
        report = measure(args, Path(work))
    if args.json:
        args.json.write_text(json.dumps(report, indent=2))


def measure(args, work: Path) -> dict:
    from rdkbook.planning import RDK_FOOTPRINT, save_map

    sys.path.insert(0, str(HERE))
    import sbpl_lattice

    ys = Yardstick(args.yardstick)
    rdkbook = shutil.which("rdkbook", path=str(Path(sys.executable).parent)) or "rdkbook"
    report: dict = {"repeat": args.repeat, "sbpl_measured": False}

    # the problems: map files for `rdkbook plan`, SBPL's files for the all-carpet ones
    problems = {}
    for case, carpet in (("field_20", False), ("field_20", True), ("example_1", False), ("example_1", True)):
        m, start, goal = CASES[case]()
        m = all_carpet(m) if carpet else m
        name = f"{case}{'_carpet' if carpet else ''}"
        problems[name] = {"map": str(save_map(m, work / f"{name}.map")), "start": start, "goal": goal,
                          "mu": 0.0 if carpet else MU, "m": m}
    prims = sbpl_lattice.planner_primitives()
    exe = None
    if args.sbpl is not None:
        exe = build_sbpl_driver(args.sbpl, work)
        report["sbpl_measured"] = True
        for name in ("field_20_carpet", "example_1_carpet"):
            p = problems[name]
            p["sbpl"] = sbpl_lattice.write_problem(work / name, name, p["m"], p["start"], p["goal"], prims)

    def plan_argv(name: str, *extra: str) -> list[str]:
        p = problems[name]
        deg = [f"{p['start'][0]!r},{p['start'][1]!r},{p['start'][2] * 57.29577951308232!r}",
               f"{p['goal'][0]!r},{p['goal'][1]!r},{p['goal'][2] * 57.29577951308232!r}"]
        return ["plan", "--map", p["map"], "--start", deg[0], "--goal", deg[1], "--mu", repr(p["mu"]), *extra]

    def planner_argv(name: str) -> list[str]:
        p = problems[name]
        return [sys.executable, "-c", PLANNER_CODE, p["map"], json.dumps(list(p["start"])), json.dumps(list(p["goal"])),
                repr(p["mu"])]

    processes = {
        "rdkbook plan, field, terrain, μ = 10": [rdkbook, *plan_argv("field_20")],
        "rdkbook plan, field, carpet, μ = 0": [rdkbook, *plan_argv("field_20_carpet")],
        "rdkbook plan, Example 1, μ = 10": [rdkbook, *plan_argv("example_1")],
        "rdkbook plan, Example 1, carpet, μ = 0": [rdkbook, *plan_argv("example_1_carpet")],
        "Planner, field, terrain, μ = 10": planner_argv("field_20"),
        "Planner, Example 1, μ = 10": planner_argv("example_1"),
    }
    jit_env = {"NUMBA_CACHE_DIR": str(work / "numba-jit-only")}  # numba's cache alone, no ahead-of-time build
    processes["rdkbook plan, field, terrain, μ = 10, JIT"] = [rdkbook, *plan_argv("field_20")]
    process_env = {"rdkbook plan, field, terrain, μ = 10, JIT": jit_env}
    if exe is not None:
        processes["SBPL, field, carpet"] = sbpl_argv(exe, problems["field_20_carpet"]["sbpl"], RDK_FOOTPRINT)
        processes["SBPL, Example 1, carpet"] = sbpl_argv(exe, problems["example_1_carpet"]["sbpl"], RDK_FOOTPRINT)

    print("warming up (`rdkbook warmup`, bytecode caches: as after a user's first run) …", flush=True)
    _, proc = timed([rdkbook, "warmup", "--json"])
    report["warmup"] = json.loads(proc.stdout)
    timed([rdkbook, "warmup", "--jit-only"], jit_env)
    for name, argv in processes.items():
        timed(argv, process_env.get(name))
    y = ys.measure()
    print(f"yardstick: {y * 1e3:.1f} ms", flush=True)

    # ---------------------------------------------------------- whole processes, interleaved
    whole: dict[str, list[tuple[float, float]]] = {name: [] for name in processes}
    memory: dict[str, list[float]] = {name: [] for name in processes}
    sbpl_out: dict[str, list[dict]] = {name: [] for name in processes if name.startswith("SBPL")}
    for rep in range(args.repeat):
        for name, argv in processes.items():
            (elapsed, proc), yard = ys.around(lambda: timed(argv, process_env.get(name)))
            whole[name].append((elapsed, yard))
            if name.startswith("SBPL"):
                r = sbpl_result(proc)
                sbpl_out[name].append(r)
                memory[name].append(r["vm_hwm_kb"] / 1024)
            elif name.startswith("rdkbook plan"):
                _, mem = timed([sys.executable, "-c", CLI_MEMORY_CODE, *argv[1:]], process_env.get(name))
                memory[name].append(int(mem.stderr.split("VmHWM_kB")[-1].split()[0]) / 1024)
        print(f"  repetition {rep + 1}/{args.repeat} done", flush=True)
    report["whole"] = {name: {"s": median([t for t, _ in v]), "x": median([t / y for t, y in v]),
                              "vm_hwm_mb": median(memory[name])} for name, v in whole.items()}
    if exe is not None:
        report["sbpl"] = {name: {k: median([r[k] for r in v]) for k in ("cost", "expansions", "build_s", "search_s",
                                                                          "cold_s", "first_s", "first_expansions")}
                          for name, v in sbpl_out.items()}
        for name, v in sbpl_out.items():  # its cold query in the yardstick measured around its own process
            report["sbpl"][name]["cold_x"] = median([run["cold_s"] / y for run, (_, y) in zip(v, whole[name])])

    # ---------------------------------------------------------- Example 1's process, phase by phase
    phases = [ys.around(lambda: run_child(["phases", "example_1", "carpet", "0.0"])) for _ in range(args.repeat)]
    starts = [ys.around(lambda: timed([sys.executable, "-c", "pass"]))[0][0] for _ in range(args.repeat)]
    report["example_1_phases"] = {"interpreter start": median(starts),
                                  **{k: median([r["phases"][k] for r, _ in phases]) for k in phases[0][0]["phases"]}}
    report["example_1_phases_engine"] = phases[0][0]["engine"]

    # ---------------------------------------------------------- imports, cold queries, warm re-plan
    imports = [ys.around(lambda: run_child(["imports"])) for _ in range(args.repeat)]
    report["imports"] = {"s": median([r["imports_s"] for r, _ in imports]), "x": median([r["imports_s"] / y for r, y in imports]),
                         "mb": median([r["imports_mb"] for r, _ in imports]),
                         "numba_import_s": median([r["numba_import_s"] for r, _ in imports]),
                         "with_numba_mb": median([r["with_numba_mb"] for r, _ in imports]), "loaded": imports[0][0]["loaded"]}
    cold_cases = [("field_20", "carpet", 0.0), ("field_20", "terrain", MU), ("example_1", "carpet", 0.0)]
    if not args.skip_40:
        cold_cases += [("field_40", "carpet", 0.0), ("field_40", "terrain", MU)]
    if not args.skip_1cm:
        cold_cases += [("field_6_1cm", "terrain", MU)]
    report["cold"] = {}
    jit_runs = [ys.around(lambda: run_child(["field_20", "carpet", "0.0"], jit_env)) for _ in range(args.repeat)]
    report["cold_jit_kernel_load_s"] = median([run["kernel_load_s"] for run, _ in jit_runs])
    for case, kind, mu in cold_cases:
        reps = args.repeat if case == "field_20" else 1
        runs = [ys.around(lambda: run_child([case, kind, repr(mu)])) for _ in range(reps)]
        keys = [k for k, v in runs[0][0].items() if isinstance(v, float)]
        r = {k: median([run[k] for run, _ in runs]) for k in keys}
        r.update(expansions=runs[0][0]["expansions"], cells=runs[0][0]["cells"],
                 cold_x=median([run["cold_s"] / y for run, y in runs]), build_x=median([run["build_s"] / y for run, y in runs]),
                 cold_load_x=median([(run["cold_s"] + run["kernel_load_s"]) / y for run, y in runs]))
        report["cold"][f"{case}_{kind}"] = r
    if exe is not None and not args.skip_40:
        m, start, goal = field_40()
        problem = sbpl_lattice.write_problem(work / "field_40_carpet", "field_40_carpet", all_carpet(m), start, goal, prims)
        (elapsed, proc), yard = ys.around(lambda: timed(sbpl_argv(exe, problem, RDK_FOOTPRINT)))
        r = sbpl_result(proc)
        report["sbpl"]["SBPL, 40 × 40 m, carpet"] = {**r, "whole_s": elapsed, "cold_x": r["cold_s"] / yard,
                                                     "vm_hwm_mb": r["vm_hwm_kb"] / 1024}
    warm, yard = ys.around(lambda: run_child(["warm", "7"]))
    report["warm_example_1"] = {**warm, "x": warm["warm_new_mu_s"] / yard}

    # ---------------------------------------------------------- first compile
    if not args.skip_compile:
        cache = work / "numba-cold"
        (t_warm, proc), yard = ys.around(lambda: timed([rdkbook, "warmup", "--json"], {"NUMBA_CACHE_DIR": str(cache)}))
        first = timed([rdkbook, *plan_argv("field_20")], {"NUMBA_CACHE_DIR": str(work / "numba-cold-2")})
        report["compile"] = {"warmup_s": t_warm, "warmup_x": t_warm / yard, "kernels": len(json.loads(proc.stdout)["kernels"]),
                             "first_plan_cold_cache_s": first[0],
                             "first_plan_notice": first[1].stderr.strip().splitlines()[:1]}

    # ---------------------------------------------------------- eager / fast crossover
    if not args.skip_crossover:
        report["crossover"] = []
        for side in (4.0, 6.0, 8.0):
            m, start, goal = cut_out(side)
            path = save_map(m, work / f"cut_{side:g}.map")
            argv = ["plan", "--map", str(path), "--start", f"{start[0]},{start[1]},0", "--goal", f"{goal[0]},{goal[1]},0",
                    "--mu", repr(MU)]
            row = {"side_m": side, "cells": m.obstacle.size}
            for column, engine, env in (("eager", "eager", None), ("fast", "fast", None), ("fast_jit", "fast", jit_env)):
                runs = [ys.around(lambda: timed([rdkbook, *argv, "--engine", engine], env))
                        for _ in range(max(1, args.repeat - 1))]
                row[column] = median([t / y for (t, _), y in runs])
                row[f"{column}_s"] = median([t for (t, _), _ in runs])
            report["crossover"].append(row)

    report["yardstick_s"] = median(ys.values)
    report["yardstick_range"] = (min(ys.values), max(ys.values))
    report["load_average"] = {"median": median(ys.loads), "min": min(ys.loads), "max": max(ys.loads)}
    print_report(report)
    return report


def print_report(r: dict) -> None:
    y = r["yardstick_s"]
    w = r["whole"]
    print(f"\nyardstick around every process: median {y * 1e3:.1f} ms, {r['yardstick_range'][0] * 1e3:.1f}–"
          f"{r['yardstick_range'][1] * 1e3:.1f} ms over the run; the 1-minute load average at its measurements "
          f"median {r['load_average']['median']:.2f}, {r['load_average']['min']:.2f}–{r['load_average']['max']:.2f} "
          f"({os.cpu_count()} cores)")
    measured = r["sbpl_measured"]
    if not measured:
        print("SBPL NOT MEASURED in this run (no --sbpl): the SBPL figures below are OLD, issue 24's (SBPL 1.3.1 "
              "on the lattice of then: 1/2/4 steps, ±1/±2-heading corners with exits, costs the planner's times at "
              "μ = 0 on carpet).")
    print(f"\n{'whole process (exec to exit)':<44} {'median':>9} {'× yardstick':>12} {'VmHWM':>9}")
    for name, v in w.items():
        mem = f"{v['vm_hwm_mb']:.0f} MB" if v["vm_hwm_mb"] == v["vm_hwm_mb"] else ""
        print(f"{name:<44} {v['s']:>8.3f}s {v['x']:>11.1f}× {mem:>9}")
    if "example_1_phases" in r:
        ph = r["example_1_phases"]
        sbpl = r["whole"].get("SBPL, Example 1, carpet")
        print(f"\nExample 1 (carpet, μ = 0), `rdkbook plan`'s work phase by phase in fresh processes (median; "
              f"{r['example_1_phases_engine']} engine)" + (f"; SBPL's whole process {sbpl['s'] * 1e3:.0f} ms" if sbpl else ""))
        for name, t in ph.items():
            print(f"  {name:<30} {t * 1e3:>7.1f} ms")
        print(f"  {'sum':<30} {sum(ph.values()) * 1e3:>7.1f} ms")
    im = r["imports"]
    print(f"\nimports on the plan path: {im['s']:.3f} s ({im['x']:.1f}× yardstick), VmHWM {im['mb']:.0f} MB; loaded: "
          f"{', '.join(im['loaded'])}; numba's import (when the first kernel runs) {im['numba_import_s']:.3f} s, "
          f"VmHWM with it {im['with_numba_mb']:.0f} MB")
    print(f"\n{'cold query (fresh process, after imports)':<30} {'build':>7} {'cost+h':>7} {'ARA*':>7} {'cold':>7} "
          f"{'× yard':>7} {'+ kernels':>9} {'exp.':>8} {'cost':>9} {'VmHWM':>7}")
    for name, c in r["cold"].items():
        print(f"{name:<30} {c['build_s']:>7.3f} {c['costs_heuristic_s']:>7.3f} {c['search_s']:>7.3f} {c['cold_s']:>7.3f} "
              f"{c['cold_x']:>6.1f}× {c['kernel_load_s']:>8.3f}s {c['expansions']:>8} {c['cost']:>9.4f} "
              f"{c['vm_hwm_mb']:>5.0f}MB")
    if measured:
        print(f"\n{'SBPL (its driver)':<30} {'build':>7} {'search':>7} {'cold':>7} {'exp.':>8} {'cost [s]':>9}")
        for name, s in r["sbpl"].items():
            print(f"{name:<30} {s['build_s']:>7.3f} {s['search_s']:>7.3f} {s['cold_s']:>7.3f} {s['expansions']:>8} "
                  f"{s['cost'] * 1e-5:>9.4f}")
        for ours_key, sbpl_key in (("field_20_carpet", "SBPL, field, carpet"), ("example_1_carpet", "SBPL, Example 1, carpet"),
                                   ("field_40_carpet", "SBPL, 40 × 40 m, carpet")):
            if ours_key in r["cold"] and sbpl_key in r["sbpl"]:
                ours, theirs = r["cold"][ours_key]["cost"], r["sbpl"][sbpl_key]["cost"] * 1e-5
                print(f"optimal cost, {ours_key}, μ = 0: ours {ours:.5f} s, SBPL's {theirs:.5f} s "
                      f"({100 * (ours - theirs) / theirs:+.3f} %)")
    print(f"loading the kernels (a tiny plan, fresh process): {r['cold']['field_20_carpet']['kernel_load_s']:.3f} s from "
          f"the ahead-of-time build, {r['cold_jit_kernel_load_s']:.3f} s with numba's JIT and its cache "
          f"(warmup: {'ahead-of-time build ' + r['warmup']['ahead'] if r['warmup']['ahead'] else r['warmup']['ahead_error']})")
    wm = r["warm_example_1"]
    print(f"\nExample 1, warm planner ({wm['engine']}), new μ → ε = 1: {wm['warm_new_mu_s'] * 1e3:.1f} ms = "
          f"{wm['x']:.2f}× yardstick ({wm['expansions']} expansions)")
    if "compile" in r:
        c = r["compile"]
        print(f"first compile: `rdkbook warmup` on an empty cache {c['warmup_s']:.1f} s ({c['kernels']} kernels); the first "
              f"`rdkbook plan` on the field with an empty cache {c['first_plan_cold_cache_s']:.1f} s, telling: "
              f"{c['first_plan_notice']}")
    if "crossover" in r:
        print("\nengine crossover, whole `rdkbook plan` on field cut-outs, μ = 10 (× yardstick): " + "; ".join(
            f"{row['side_m']:g} m ({row['cells']} cells): eager {row['eager']:.0f}×, fast {row['fast']:.0f}× "
            f"(numba's JIT: {row['fast_jit']:.0f}×)" for row in r["crossover"]))
    targets(r)


def targets(r: dict) -> None:
    """Issue 24's targets: measured, ratio, floor, goal."""
    w, measured = r["whole"], r["sbpl_measured"]
    rows = []

    def against(ours: dict, key_measured: str, old: str) -> tuple[float, str]:
        """ours / SBPL's whole process: in yardsticks when SBPL ran in this run, else against its old seconds."""
        if measured:
            return ours["x"] / w[key_measured]["x"], "measured"
        return ours["s"] / SBPL_OLD[old], "OLD"

    field = ("SBPL, field, carpet", "field_whole_s")
    example = ("SBPL, Example 1, carpet", "example_1_whole_s")
    for label, name, against_, floor, goal in (
            ("whole `rdkbook plan`, field (carpet, μ=0)", "rdkbook plan, field, carpet, μ = 0", field, "≤ 0.75×", "≤ 0.5×"),
            ("  … field with its terrain, μ = 10", "rdkbook plan, field, terrain, μ = 10", field, "", ""),
            ("  … the same with numba's JIT (no warmup build)", "rdkbook plan, field, terrain, μ = 10, JIT", field, "", ""),
            ("whole `rdkbook plan`, Example 1 (carpet, μ=0)", "rdkbook plan, Example 1, carpet, μ = 0", example, "≤ 3×",
             "≤ 1.5×"),
            ("  … Example 1 with its terrain, μ = 10", "rdkbook plan, Example 1, μ = 10", example, "", "")):
        ratio, tag = against(w[name], *against_)
        rows.append((label, f"{w[name]['s']:.3f} s", ratio, floor, goal, tag))
    ours_ft, jit = w["rdkbook plan, field, terrain, μ = 10"], w["rdkbook plan, field, terrain, μ = 10, JIT"]
    im = r["imports"]
    rows.append(("imports on the plan path", f"{im['s']:.3f} s", None, "≤ 0.3 s", "—", ""))
    rows.append(("  … their memory (VmHWM)", f"{im['mb']:.0f} MB", None, "≤ 80 MB", "—", ""))
    rows.append(("peak memory, field query (VmHWM)", f"{ours_ft['vm_hwm_mb']:.0f} MB", None, "≤ 200 MB", "≤ 150 MB", ""))
    rows.append(("  … with numba's JIT (no warmup build)", f"{jit['vm_hwm_mb']:.0f} MB", None, "", "", ""))
    c = r["cold"]["field_20_carpet"]
    if measured:
        sbpl_field = r["sbpl"]["SBPL, field, carpet"]
        sb_cold_x = sbpl_field.get("cold_x", sbpl_field["cold_s"] / r["yardstick_s"])
        tag = "measured"
    else:
        sb_cold_x, tag = SBPL_OLD["field_cold_x"], "OLD"
    rows.append(("cold query, field (carpet, μ=0)", f"{c['cold_x']:.1f}×", c["cold_x"] / sb_cold_x, "≤ 0.25×", "≤ 0.15×", tag))
    rows.append(("  … with loading the kernels", f"{c['cold_load_x']:.1f}×", c["cold_load_x"] / sb_cold_x, "", "", tag))
    if "field_40_carpet" in r["cold"]:
        c40 = r["cold"]["field_40_carpet"]
        b40 = c40["build_x"] / c["build_x"]  # each in the yardstick measured around its own process
        rows.append(("40 × 40 m build / 20 × 20 m build (item 2)", f"{c40['build_s']:.2f} s", b40, "≤ 4.5×", "—", ""))
        rows.append(("  … 40 × 40 m cold query", f"{c40['cold_s']:.2f} s", None, "", "", ""))
        if measured and "SBPL, 40 × 40 m, carpet" in r["sbpl"]:
            s40 = r["sbpl"]["SBPL, 40 × 40 m, carpet"]
            rows.append(("  … 40 × 40 m against SBPL's (measured)", f"{s40['cold_s']:.2f} s", c40["cold_x"] / s40["cold_x"],
                         "", "", "measured"))
    wm = r["warm_example_1"]
    rows.append(("warm re-plan, Example 1, new μ", f"{wm['warm_new_mu_s'] * 1e3:.1f} ms", wm["x"], "≤ 0.3× yardstick", "—", ""))
    print(f"\n{'target':<48} {'measured':>10} {'ratio':>8} {'floor':>17} {'goal':>8} {'SBPL':>9}")
    for name, measured_s, ratio, floor, goal, tag in rows:
        ratio_s = "" if ratio is None else f"{ratio:.2f}×"
        print(f"{name:<48} {measured_s:>10} {ratio_s:>8} {floor:>17} {goal:>8} {tag:>9}")


if __name__ == "__main__":
    main()
