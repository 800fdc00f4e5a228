"""The whole `rdkbook plan` process (issue 24): what it imports, the engine it picks, the first compile
reported, `rdkbook warmup`.  What a process loads is read from its sys.modules, never timed."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rdkbook.cli import _plan_progress
from rdkbook.planning.maps import Map, example_map
from rdkbook.planning.planner import AUTO_EAGER_CELLS, Planner, engine_for, synthetic_model

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ["--map", "example_4x4", "--start", "0.4,0.875,0", "--goal", "3.6,0.875,0", "--mu", "5"]
NEVER = {"pandas", "matplotlib", "dask", "distributed", "tqdm", "scipy.stats", "scipy.ndimage", "IPython"}


def _modules_after_plan(*argv: str, env: dict | None = None, jit: bool = False) -> tuple[set[str], dict]:
    """The modules a process running ``rdkbook`` with ``argv`` has loaded at its end, and its JSON plan
    (``jit``: the kernels bound to numba's JIT even if there is an ahead-of-time build)."""
    code = ("import contextlib, io, json, sys\nfrom rdkbook.cli import main\nfrom rdkbook import _jit\nout = io.StringIO()\n"
            + ("_jit.load('rdkbook.planning._kernels', ahead=False)\n" if jit else "")
            + f"with contextlib.redirect_stdout(out):\n    status = main({list(argv)!r})\n"
            "print(json.dumps({'status': status, 'plan': json.loads(out.getvalue()), 'modules': sorted(sys.modules),"
            " 'bound': _jit.loaded('rdkbook.planning._kernels')}))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT,
                          env={**os.environ, **(env or {})})
    out = json.loads(proc.stdout.splitlines()[-1])
    assert out["status"] == 0 and out["plan"]["found"]
    return set(out["modules"]) | {f"bound:{out['bound']}"}, out["plan"]


@pytest.mark.parametrize("built", [False, True], ids=["numba only", "ahead-of-time build"])
def test_a_small_map_s_plan_imports_neither_numba_nor_scipy_nor_pandas(built, tmp_path):
    env = None
    if not built:  # a cache without a build: the eager engine
        env = {"NUMBA_CACHE_DIR": str(tmp_path)}
    elif not _default_build_exists():
        pytest.skip("no ahead-of-time build in the default cache (run `rdkbook warmup`)")
    modules, _ = _modules_after_plan("plan", *EXAMPLE, *_without_turn_paths(tmp_path), "--json", env=env)
    assert not ({"numba", "scipy", "pymunk", *NEVER} & modules), sorted({"numba", "scipy", "pymunk", *NEVER} & modules)
    assert {"numpy", "rdkbook.planning.lattice", "rdkbook.planning.search"} <= modules
    assert ("bound:ahead" if built else "bound:None") in modules  # the fast engine on its build, or the eager one


def _default_build_exists() -> bool:
    code = "from rdkbook import _jit; print(_jit.ahead_built('rdkbook.planning._kernels'))"
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() == "True"


def _without_turn_paths(tmp_path) -> list[str]:
    """``--success`` with the shipped table alone, without the turn paths beside it."""
    table = tmp_path / "success.csv"
    table.write_bytes((ROOT / "data" / "success.csv").read_bytes())
    return ["--success", str(table)]


def test_the_turn_paths_are_read_for_the_promise_without_pandas(tmp_path):
    """The shipped table's turn paths (8.8 MB) are read, without pandas, when the plan's promise
    replays the trials' runs (rdkbook.risk.turn_file.TurnPathsOnDemand), and only then."""
    with_paths, plan = _modules_after_plan("plan", *EXAMPLE, "--json")
    without, plan_without = _modules_after_plan("plan", *EXAMPLE, *_without_turn_paths(tmp_path), "--json")
    assert "rdkbook.risk.turn_file" in with_paths and "rdkbook.risk.turn_file" not in without
    assert not ({"pandas", *NEVER} & with_paths), sorted({"pandas", *NEVER} & with_paths)
    assert plan["p_success"] != plan_without["p_success"]  # the runs replayed change the promise


@pytest.mark.parametrize("engine", ["auto", "fast", "eager"])
def test_the_default_table_s_plan_imports_no_pandas(engine):
    """``rdkbook plan`` with the shipped success table and its turn paths (the default), any engine."""
    modules, plan = _modules_after_plan("plan", *EXAMPLE, "--engine", engine, "--json")
    assert not (NEVER & modules), sorted(NEVER & modules)
    # np.unique without indices imports numpy.ma (40–160 ms): sorted_unique instead.  numba's JIT dispatcher
    # imports it too (its typeof asks whether an argument is a MaskedArray), so it is ours to avoid only
    # where the kernels come from the ahead-of-time build or are not needed at all
    if "numba.core.dispatcher" not in modules:
        assert "numpy.ma" not in modules
    assert "rdkbook.risk.turn_file" in modules and plan["found"]


def test_the_fast_engine_s_plan_imports_neither_pandas_nor_matplotlib_nor_dask(tmp_path):
    modules, _ = _modules_after_plan("plan", *EXAMPLE, *_without_turn_paths(tmp_path), "--engine", "fast", "--json")
    assert {"rdkbook.planning._kernels", "rdkbook.planning.fastsearch"} <= modules
    assert not (NEVER & modules), sorted(NEVER & modules)
    # numba's JIT, or the ahead-of-time build of `rdkbook warmup` without numba
    assert ("numba" in modules) == ("bound:jit" in modules) and ({"bound:jit", "bound:ahead"} & modules)


@pytest.mark.parametrize("built", [False, True], ids=["numba only", "ahead-of-time build"])
def test_auto_picks_the_eager_engine_on_small_maps_without_a_build(built, monkeypatch, tmp_path):
    from rdkbook import _jit

    build = tmp_path / "kernels.ahead.so"
    if built:
        build.write_bytes(b"")
        build.with_suffix(".json").write_text("{}")
    monkeypatch.setattr(_jit, "ahead_path", lambda module: build)
    small = "fast" if built else "eager"
    assert engine_for(example_map()) == small and engine_for(example_map(), "fast") == "fast"
    assert engine_for(example_map(), "eager") == "eager"
    side = int(np.ceil(np.sqrt(AUTO_EAGER_CELLS))) + 1
    big = Map(np.zeros((side, side), dtype=bool), np.zeros((side, side), dtype=np.int8), ("carpet",), 0.05)
    assert engine_for(big) == "fast"
    assert Planner(example_map(), model=synthetic_model(), engine="auto").engine == small
    with pytest.raises(ValueError, match="engine='slow' must be one of 'fast', 'eager', 'auto'"):
        engine_for(example_map(), "slow")


def test_the_command_line_page_states_the_auto_engine_s_threshold():
    page = (ROOT / "docs" / "cli.md").read_text()
    assert f"maps of up to {AUTO_EAGER_CELLS:,} cells with the eager engine".replace(",", " ") in page


def test_every_engine_gives_the_command_line_the_same_plan():
    plans = {}
    for engine in ("auto", "fast", "eager"):
        _, plan = _modules_after_plan("plan", *EXAMPLE, "--engine", engine, "--json")
        plan.pop("planning_s")
        plans[engine] = plan
    assert plans["auto"] == plans["fast"] == plans["eager"]
    assert len(plans["auto"]["segments"]) > 3


@pytest.mark.parametrize("before, numpy_first, after", [(None, False, "1"), ("4", False, "4"), (None, True, "None")])
def test_plan_starts_numpy_without_blas_threads_unless_told(before, numpy_first, after):
    code = ("import contextlib, io, os, sys\n" + ("import numpy\n" if numpy_first else "")
            + "from rdkbook.cli import main\nwith contextlib.redirect_stdout(io.StringIO()):\n"
            f"    assert main({['plan', *EXAMPLE, '--json']!r}) == 0\n"
            "print(os.environ.get('OPENBLAS_NUM_THREADS'))")
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if before is not None:
        env["OPENBLAS_NUM_THREADS"] = before
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env, cwd=ROOT)
    assert out.stdout.strip() == after


#: A goal walled off from the start (the answer "no plan" whatever the machine's speed; a time budget
#: of 1e-9 s was not: on an idle machine a start on the goal was planned within it).
WALLED = ["--map", "walled.map", "--start", "0.025,0.025,0", "--goal", "0.225,0.025,0", "--mu", "1", "--robot", "point"]


@pytest.mark.parametrize("argv, status", [(["plan", *EXAMPLE, "--json"], 0),
                                          (["plan", *WALLED], None),
                                          (["course", "copy"], 0)])
def test_plan_s_process_ends_without_the_interpreter_s_teardown_its_output_whole(argv, status, tmp_path):
    """``run`` (the console script, ``python -m rdkbook``) ends ``plan``'s process once its output is
    flushed: an exit handler no longer runs, stdout (a pipe) is whole; other subcommands end as before."""
    code = ("import atexit, sys\natexit.register(lambda: print('teardown', file=sys.stderr))\n"
            f"sys.argv = ['rdkbook', *{argv!r}]\nfrom rdkbook.cli import run\nrun()")
    (tmp_path / "walled.map").write_text("resolution 0.05\nlegend # obstacle\nlegend . carpet\ngrid\n..#..\n..#..\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}  # stdout a buffered pipe, as a user's
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env,
                          timeout=280)
    quick = argv[0] == "plan"
    assert ("teardown" in proc.stderr) != quick, proc.stderr
    if argv[-1] == "--json":
        assert proc.returncode == status and json.loads(proc.stdout)["found"]
    elif quick:  # no plan, in words: exit 1, every line out
        assert proc.returncode == 1 and proc.stdout.splitlines()[-1].startswith("no plan: ")
    else:
        assert proc.returncode == 0 and (tmp_path / "copy").is_dir()


def test_a_progress_bar_appears_only_after_its_delay():
    slow = _plan_progress(delay=60.0)
    update = slow.__enter__()
    update("build", 1, 4)
    update("build", 2, 4)
    assert slow.bars == {}
    quick = _plan_progress(delay=0.0)
    update = quick.__enter__()
    update("search", 5000, None)
    try:
        assert list(quick.bars) == ["search"] and quick.bars["search"].n == 5000
    finally:
        quick.__exit__(None, None, None)


# ---------------------------------------------------------------------- the first compile, warmup
def _rdkbook(argv: list[str], cache: Path, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    return subprocess.run([sys.executable, "-m", "rdkbook", *argv], capture_output=True, text=True, env=env, cwd=cwd,
                          timeout=280)


NOTICE = ("rdkbook plan: compiling the planner once, about 10 s (numba keeps it for the next runs; "
          "`rdkbook warmup` compiles it ahead)")


@pytest.fixture(scope="module")
def planned_twice(tmp_path_factory):
    """``rdkbook plan --engine fast`` twice on an empty numba cache (the first compiles the planner's
    kernels into it, the second loads them), and the cache: the warmup test goes on from there, as a
    user who planned once and then runs ``rdkbook warmup`` (one cold compile of the plan's kernels
    for both tests instead of two)."""
    folder = tmp_path_factory.mktemp("first-compile")
    cache = folder / "numba-cache"
    first = _rdkbook(["plan", *EXAMPLE, "--engine", "fast", "--json"], cache, folder)
    again = _rdkbook(["plan", *EXAMPLE, "--engine", "fast", "--json"], cache, folder)
    return cache, first, again


def test_the_first_compile_is_reported_once(planned_twice, tmp_path):
    _, first, again = planned_twice
    assert first.returncode == 0 and first.stderr.splitlines() == [NOTICE]
    assert json.loads(first.stdout)["found"]
    assert again.returncode == 0 and again.stderr == ""
    small = _rdkbook(["plan", *EXAMPLE, "--json"], tmp_path / "another-cache", tmp_path)  # eager: no numba
    assert small.returncode == 0 and small.stderr == "" and not (tmp_path / "another-cache").exists()


@pytest.mark.timeout(900)  # numba's JIT of every kernel, then pycc's build: minutes on a busy machine
def test_warmup_compiles_every_kernel_so_that_plan_neither_compiles_nor_imports_numba(planned_twice, tmp_path):
    """One ahead-of-time build (pycc, the slow part): made by `warmup` in text mode, on the cache
    `rdkbook plan` compiled its kernels into, over an older build of the kernels, which it must
    remove; then `warmup --jit-only --json`, every kernel from numba's cache."""
    cache = planned_twice[0]
    assert not list(cache.glob("*.ahead-*"))  # plan makes no build
    from importlib.machinery import EXTENSION_SUFFIXES

    stale = cache / f"_kernels.ahead-0123456789abcdef{EXTENSION_SUFFIXES[0]}"
    for old in (stale, stale.with_suffix(".json")):  # a build for another source of the kernels, as _jit names it
        old.write_text("an older build")
    warm = _rdkbook(["warmup"], cache, tmp_path)
    assert warm.returncode == 0, warm.stderr
    built = [line for line in warm.stdout.splitlines() if line.startswith("ahead-of-time build: ")]
    assert len(built) == 1 and f"(cache: {cache})" in warm.stdout, warm.stdout
    ahead = Path(built[0].removeprefix("ahead-of-time build: ").split(";")[0])
    assert ahead.parent == cache and ahead.exists() and ahead.with_suffix(".json").exists()
    assert sorted(p.name for p in cache.glob("_kernels.ahead-*")) == sorted([ahead.name, ahead.with_suffix(".json").name])
    step = [line for line in warm.stdout.splitlines() if line.startswith("ahead-of-time build of the Monte Carlo step: ")]
    assert len(step) == 1, warm.stdout  # the batched engine's kernels too
    batch_build = Path(step[0].split(": ", 1)[1].split(";")[0])
    assert batch_build.parent == cache and batch_build.name.startswith("_batch_kernels.ahead-")
    assert batch_build.exists() and batch_build.with_suffix(".json").exists()
    stamps = {p.name: p.stat().st_mtime_ns for p in cache.glob("*.ahead-*")}
    again = _rdkbook(["warmup", "--json"], cache, tmp_path)  # both built for this source: nothing to do
    assert again.returncode == 0, again.stderr
    kept = json.loads(again.stdout)
    assert kept["already_built"] and kept["batch"]["already_built"]
    assert (kept["ahead"], kept["batch"]["ahead"]) == (str(ahead), str(batch_build))
    assert {p.name: p.stat().st_mtime_ns for p in cache.glob("*.ahead-*")} == stamps  # not rebuilt
    jit = _rdkbook(["warmup", "--jit-only", "--json"], cache, tmp_path)  # every kernel from numba's cache
    assert jit.returncode == 0, jit.stderr
    report = json.loads(jit.stdout)
    assert report["cache"] == str(cache) and report["ahead"] is None and report["ahead_error"] is None
    assert set(report) == {"kernels", "ahead", "ahead_error", "already_built", "batch", "seconds", "cache"}
    assert not report["already_built"] and report["batch"]["ahead"] is None
    assert {"leg_forces", "body_forces", "landings", "tick"} <= set(report["batch"]["kernels"])
    from rdkbook import _jit

    kernels = "rdkbook.planning._kernels"
    called = [n for n in report["kernels"] if _jit._KERNELS[(kernels, n)].options.get("inline") is None]
    assert {"improve_path", "expand", "expand_all", "grid_dijkstra", "any_in_runs", "squared_edt", "turn_code"} <= set(called)
    indexed = {p.name.split(".")[1].rsplit("-", 1)[0] for p in cache.rglob("*.nbi")}
    assert set(called) <= indexed, sorted(set(called) - indexed)  # numba's cache holds every kernel called
    assert sorted(p.name for p in cache.glob("_kernels.ahead-*")) == sorted([ahead.name, ahead.with_suffix(".json").name])
    from_python = {"expand", "expand_all", "turn_code", "edge_info", "improve_path", "start_search", "reset",
                   "lower_bound", "back_path", "reopen", "grid_dijkstra", "any_in_runs", "squared_edt", "d2_histogram",
                   "cover_codes", "turn_codes"}
    assert set(json.loads(ahead.with_suffix(".json").read_text())) == from_python  # every kernel Python calls

    env = {"NUMBA_CACHE_DIR": str(cache)}
    plan = _rdkbook(["plan", *EXAMPLE, "--engine", "fast"], cache, tmp_path)
    assert plan.returncode == 0 and plan.stderr == ""
    modules, ahead_plan = _modules_after_plan("plan", *EXAMPLE, "--engine", "fast", "--mu", "30", "--json", env=env)
    assert "bound:ahead" in modules and "numba" not in modules
    modules, jit_plan = _modules_after_plan("plan", *EXAMPLE, "--engine", "fast", "--mu", "30", "--json", env=env,
                                            jit=True)
    assert "bound:jit" in modules and "numba" in modules
    ahead_plan.pop("planning_s"), jit_plan.pop("planning_s")
    assert ahead_plan == jit_plan and len(ahead_plan["segments"]) > 3

    # arguments the build was not made for: numba compiles them, with the same answer
    code = ("import sys, numpy as np\nfrom rdkbook import _jit\nfrom rdkbook.planning import _kernels, _twins\n"
            "_jit.load('rdkbook.planning._kernels')\nbefore = _jit.loaded('rdkbook.planning._kernels')\n"
            "f = np.pad(np.random.default_rng(3).random((90, 300)) < 0.1, 1, constant_values=True)\n"
            "a = _kernels.squared_edt(f)\nb = _kernels.squared_edt(np.asfortranarray(f))\n"
            "print(before, _jit.loaded('rdkbook.planning._kernels'), 'numba' in sys.modules, "
            "np.array_equal(a, b), np.array_equal(a, _twins.squared_edt(f)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, **env}).stdout.split()
    assert out == ["ahead", "jit", "True", "True", "True"]

    # the batched Monte Carlo on the step's ahead-of-time build, without numba: the one-robot rollout's runs
    code = ("import json, sys\nsys.path.insert(0, 'tests')\nfrom rdkbook import _jit\n"
            "from rdkbook.execution.execute import monte_carlo\nfrom plans import plan_of\n"
            "from test_batched import WORLD\nimport math\n"
            "plan = plan_of(((0.5, 0.8, 0.0), (1.5, 0.8, 0.0), 'slow'), ((1.5, 0.8, 0.0), (1.5, 0.8, math.pi / 4), "
            "'turn_in_place'), ((1.5, 0.8, math.pi / 4), (2.3, 1.6, math.pi / 4), 'fast'))\n"
            "runs = {e: [(x.time, x.end_pose, x.collided) for x in monte_carlo(plan, WORLD, 6, seed=3, stream='aot', "
            "jobs=1, engine=e, batch=6)] for e in ('batched', 'robot')}\n"
            "print(json.dumps([_jit.loaded('rdkbook.execution._batch_kernels'), 'numba' in sys.modules, "
            "runs['batched'] == runs['robot']]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT,
                         env={**os.environ, **env, "PYTHONPATH": _with_path(ROOT / "tests" / "execution")})
    assert json.loads(out.stdout.splitlines()[-1]) == ["ahead", False, True]


def _with_path(folder: Path) -> str:
    """``PYTHONPATH`` with ``folder`` first (a checkout's copy on the path stays on it)."""
    return os.pathsep.join([str(folder), *filter(None, [os.environ.get("PYTHONPATH")])])


#: A module of one kernel, and the work that calls it (``_jit.warm_up``'s arguments).
TINY_KERNELS = """
from rdkbook._jit import njit


@njit(cache=True)
def scaled(x):
    return 2.0 * x


def work():
    scaled(1.5)
"""


@pytest.mark.timeout(900)
def test_warmup_keeps_a_build_of_the_same_source_and_builds_again_when_forced_or_edited(tmp_path):
    """``_jit.warm_up`` (what ``rdkbook warmup`` runs per module) on a one-kernel module: the first call
    builds, the second finds the build of this source and versions and compiles nothing, ``force``
    builds again, and an edited kernel is a new key whose build computes the edited kernel."""
    (tmp_path / "tiny_kernels.py").write_text(TINY_KERNELS)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": _with_path(tmp_path)}
    code = ("import json, sys\nfrom rdkbook import _jit\n"
            "print(json.dumps(_jit.warm_up('tiny_kernels', 'tiny_kernels:work', force=sys.argv[1] == 'force')))")

    def warm(force: str = "keep") -> dict:
        proc = subprocess.run([sys.executable, "-c", code, force], capture_output=True, text=True, cwd=tmp_path, env=env,
                              timeout=600)
        assert proc.returncode == 0, proc.stderr
        return json.loads(proc.stdout.splitlines()[-1])

    first = warm()
    assert not first["already_built"] and first["ahead_error"] is None and first["kernels"] == ["scaled"]
    build = Path(first["ahead"])
    stamp = build.stat().st_mtime_ns
    again = warm()
    assert again["already_built"] and again["ahead"] == first["ahead"] and build.stat().st_mtime_ns == stamp
    forced = warm("force")
    assert not forced["already_built"] and forced["ahead"] == first["ahead"] and build.stat().st_mtime_ns != stamp
    (tmp_path / "tiny_kernels.py").write_text(TINY_KERNELS.replace("2.0 * x", "3.0 * x"))
    edited = warm()
    assert not edited["already_built"] and edited["ahead"] != first["ahead"] and not build.exists()
    use = ("import sys\nfrom rdkbook import _jit\nimport tiny_kernels\nvalue = tiny_kernels.scaled(2.0)\n"
           "print(_jit.loaded('tiny_kernels'), 'numba' in sys.modules, value)")
    out = subprocess.run([sys.executable, "-c", use], capture_output=True, text=True, check=True, cwd=tmp_path, env=env)
    assert out.stdout.split() == ["ahead", "False", "6.0"]


def test_the_ahead_of_time_build_takes_only_the_types_it_was_made_for():
    from rdkbook._jit import _accepts

    array = ["array", np.dtype(np.int32).str, 2, "C"]
    good = np.zeros((3, 4), dtype=np.int32)
    assert _accepts(array, good)
    assert not _accepts(array, good.astype(np.int64)) and not _accepts(array, good[:, ::2])
    assert not _accepts(array, good.astype(">i4")) and not _accepts(array, good.astype(np.uint32))  # bytes as read
    assert not _accepts(array, good[0]) and not _accepts(array, good.tolist())
    assert _accepts(["array", np.dtype(np.int32).str, 2, "A"], good[:, ::2])
    i64, f64 = ["int", np.dtype(np.int64).str], ["float", np.dtype(np.float64).str]
    assert _accepts(i64, 3) and _accepts(i64, np.int64(3)) and not _accepts(i64, np.int32(3)) and not _accepts(i64, 3.0)
    assert _accepts(f64, 3.0) and not _accepts(f64, 3) and not _accepts(f64, np.float32(3))
    assert _accepts(["bool"], True) and _accepts(["bool"], np.bool_(False)) and not _accepts(["bool"], 1)
    pair = ["tuple", [array, ["bool"]]]
    assert _accepts(pair, (good, True)) and not _accepts(pair, (good,)) and not _accepts(pair, [good, True])
