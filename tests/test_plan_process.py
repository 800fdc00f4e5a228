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


def _modules_after_plan(*argv: str) -> tuple[set[str], dict]:
    code = ("import contextlib, io, json, sys\nfrom rdkbook.cli import main\nout = io.StringIO()\n"
            f"with contextlib.redirect_stdout(out):\n    status = main({list(argv)!r})\n"
            "print(json.dumps({'status': status, 'plan': json.loads(out.getvalue()), 'modules': sorted(sys.modules)}))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    out = json.loads(proc.stdout.splitlines()[-1])
    assert out["status"] == 0 and out["plan"]["found"]
    return set(out["modules"]), out["plan"]


def test_a_small_map_s_plan_imports_neither_numba_nor_scipy_nor_pandas():
    modules, _ = _modules_after_plan("plan", *EXAMPLE, "--json")
    assert not ({"numba", "scipy", *NEVER} & modules), sorted({"numba", "scipy", *NEVER} & modules)
    assert {"numpy", "rdkbook.planning.lattice", "rdkbook.planning.search"} <= modules


def test_the_fast_engine_s_plan_imports_numba_and_not_pandas_matplotlib_or_dask():
    modules, _ = _modules_after_plan("plan", *EXAMPLE, "--engine", "fast", "--json")
    assert {"numba", "rdkbook.planning._kernels", "rdkbook.planning.fastsearch"} <= modules
    assert not (NEVER & modules), sorted(NEVER & modules)


def test_auto_picks_the_eager_engine_on_small_maps_only():
    assert engine_for(example_map()) == "eager" and engine_for(example_map(), "fast") == "fast"
    side = int(np.ceil(np.sqrt(AUTO_EAGER_CELLS))) + 1
    big = Map(np.zeros((side, side), dtype=bool), np.zeros((side, side), dtype=np.int8), ("carpet",), 0.05)
    assert engine_for(big) == "fast"
    assert Planner(example_map(), model=synthetic_model(), engine="auto").engine == "eager"
    with pytest.raises(ValueError, match="engine='slow' must be one of 'fast', 'eager', 'auto'"):
        engine_for(example_map(), "slow")


def test_every_engine_gives_the_command_line_the_same_plan():
    plans = {}
    for engine in ("auto", "fast", "eager"):
        _, plan = _modules_after_plan("plan", *EXAMPLE, "--engine", engine, "--json")
        plan.pop("planning_s")
        plans[engine] = plan
    assert plans["auto"] == plans["fast"] == plans["eager"]
    assert len(plans["auto"]["segments"]) > 3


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


def test_the_first_compile_is_reported_once(tmp_path):
    cache = tmp_path / "numba-cache"
    first = _rdkbook(["plan", *EXAMPLE, "--engine", "fast", "--json"], cache, tmp_path)
    assert first.returncode == 0 and first.stderr.splitlines() == [NOTICE]
    assert json.loads(first.stdout)["found"]
    again = _rdkbook(["plan", *EXAMPLE, "--engine", "fast", "--json"], cache, tmp_path)
    assert again.returncode == 0 and again.stderr == ""
    small = _rdkbook(["plan", *EXAMPLE, "--json"], tmp_path / "another-cache", tmp_path)  # eager: no numba
    assert small.returncode == 0 and small.stderr == "" and not (tmp_path / "another-cache").exists()


def test_warmup_compiles_every_kernel_so_that_plan_does_not(tmp_path):
    cache = tmp_path / "numba-cache"
    warm = _rdkbook(["warmup", "--json"], cache, tmp_path)
    assert warm.returncode == 0, warm.stderr
    report = json.loads(warm.stdout)
    assert report["compiled"] is True and report["cache"] == str(cache)
    from rdkbook import _jit

    called = [n for n in report["kernels"] if _jit._KERNELS[("rdkbook.planning._kernels", n)].options.get("inline") is None]
    assert {"improve_path", "expand", "expand_all", "grid_dijkstra", "any_in_runs", "squared_edt", "turn_code"} <= set(called)
    indexed = {p.name.split(".")[1].rsplit("-", 1)[0] for p in cache.rglob("*.nbi")}
    assert set(called) <= indexed, sorted(set(called) - indexed)  # every kernel called from Python is cached
    plan = _rdkbook(["plan", *EXAMPLE, "--engine", "fast"], cache, tmp_path)
    assert plan.returncode == 0 and plan.stderr == ""
    again = _rdkbook(["warmup"], cache, tmp_path)
    assert again.returncode == 0 and "loaded from the cache" in again.stdout and again.stderr == ""
