"""numba loaded only when a kernel runs, and the numpy twins that stand in for it on small maps (issue 24):
they return exactly what the compiled kernels return."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rdkbook import _jit
from rdkbook.planning import _kernels, _twins
from rdkbook.planning.lattice import footprint_kernel

KERNELS = "rdkbook.planning._kernels"


def compiled(name: str):
    """A kernel bound to compiled code (numba's JIT or the ahead-of-time build, whichever this process has)."""
    _jit.load(KERNELS)
    return getattr(_kernels, name)


def _runs_and_csum(grid: np.ndarray, kernel: np.ndarray, level: int, outside: int):
    """The arguments rdkbook.planning.lattice._dilate_max gives any_in_runs for one level."""
    ny, nx = grid.shape
    size = kernel.shape[0]
    radius = size // 2
    runs = []
    for u in range(size):
        row = np.concatenate([[False], kernel[u].astype(bool), [False]])
        edges = np.flatnonzero(row[1:] != row[:-1])
        runs += [(u, a, b) for a, b in zip(edges[::2], edges[1::2])]
    marked = np.pad(grid >= level, radius, constant_values=outside >= level)
    csum = np.zeros((ny + 2 * radius, nx + 2 * radius + 1), dtype=np.int32)
    np.cumsum(marked, axis=1, out=csum[:, 1:])
    return csum, np.array(runs, dtype=np.int64).reshape(-1, 3), ny, nx


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), ny=st.integers(1, 60), nx=st.integers(1, 60),
       fill=st.floats(0.0, 0.5), angle=st.floats(-3.2, 3.2), size=st.sampled_from([(0.5, 0.4), (0.2, 0.05), (0.0, 0.0)]),
       outside=st.integers(0, 2))
def test_the_dilation_twin_is_the_kernel(seed, ny, nx, fill, angle, size, outside):
    from rdkbook.planning.lattice import Footprint

    rng = np.random.default_rng(seed)
    grid = (rng.random((ny, nx)) < fill).astype(np.uint8) * rng.integers(1, 3, (ny, nx)).astype(np.uint8)
    kernel = footprint_kernel(Footprint(*size), angle, 0.05)
    for level in (1, 2):
        args = _runs_and_csum(grid, kernel, level, outside)
        ours, theirs = _twins.any_in_runs(*args), compiled("any_in_runs")(*args)
        assert ours.dtype == theirs.dtype and np.array_equal(ours, theirs)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), ny=st.integers(1, 70), nx=st.integers(1, 70), fill=st.floats(0.0, 0.6))
def test_the_distance_twin_is_the_kernel(seed, ny, nx, fill):
    rng = np.random.default_rng(seed)
    feature = np.pad(rng.random((ny, nx)) < fill, 1, constant_values=True)  # as the callers pad it
    ours, theirs = _twins.squared_edt(feature), compiled("squared_edt")(feature)
    assert ours.dtype == theirs.dtype and np.array_equal(ours, theirs)


def test_the_twins_take_only_small_grids():
    small, wide = np.zeros((50, 50), dtype=bool), np.zeros((10, _twins.TWIN_WIDTH + 1), dtype=bool)
    big = np.zeros((250, 200), dtype=bool)
    fits = _jit._KERNELS[(KERNELS, "squared_edt")].twin[1]
    assert fits(small) and not fits(wide) and not fits(big)


_FRESH = r"""
import json, sys
import numpy as np
from rdkbook.planning import _kernels
from rdkbook.planning.lattice import RDK_FOOTPRINT, configuration_space
from rdkbook.planning.maps import EXAMPLE_GOAL, EXAMPLE_START, example_map
from rdkbook.planning.planner import Planner, synthetic_model
from rdkbook import _jit
out = {"after_import": "numba" in sys.modules}
m = example_map()
twin = configuration_space(m, RDK_FOOTPRINT)
plan = Planner(m, model=synthetic_model(), engine="eager").plan(EXAMPLE_START, EXAMPLE_GOAL, 5.0)
out["after_eager_plan"] = "numba" in sys.modules
out["kernel_type"] = type(_kernels.squared_edt).__name__
_jit.load("rdkbook.planning._kernels", ahead=False)
out["after_load"] = "numba" in sys.modules
out["loaded_type"] = type(_kernels.squared_edt).__name__
numba = configuration_space(m, RDK_FOOTPRINT)
out["same_cspace"] = all(np.array_equal(getattr(twin, a), getattr(numba, a)) for a in ("collision", "distance2", "terrain"))
out["same_plan"] = Planner(m, model=synthetic_model(), engine="eager").plan(EXAMPLE_START, EXAMPLE_GOAL, 5.0).to_dict()
out["plan"] = plan.to_dict()
print(json.dumps(out))
"""


def test_a_small_map_is_planned_without_numba_and_the_same_with_it():
    out = json.loads(subprocess.run([sys.executable, "-c", _FRESH], capture_output=True, text=True,
                                    check=True).stdout.splitlines()[-1])
    assert out["after_import"] is False and out["after_eager_plan"] is False
    assert out["kernel_type"] == "Kernel" and out["after_load"] is True and out["loaded_type"] == "CPUDispatcher"
    assert out["same_cspace"]
    out["same_plan"].pop("planning_s"), out["plan"].pop("planning_s")
    assert out["same_plan"] == out["plan"] and out["plan"]["found"]


def test_a_kernel_held_from_before_the_load_runs_the_compiled_code():
    code = ("import sys\nfrom rdkbook.planning._kernels import squared_edt\nimport numpy as np\n"
            "f = np.pad(np.zeros((300, 300), dtype=bool), 1, constant_values=True)\n"  # too wide for the twin
            "d = squared_edt(f)\n"
            "from rdkbook import _jit\nfrom rdkbook.planning import _kernels\n"
            "print(_jit.loaded('rdkbook.planning._kernels'), 'numba' in sys.modules, type(_kernels.squared_edt).__name__, "
            "int(d.max()))")
    mode, numba, kind, top = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                            check=True).stdout.split()
    assert top == str(150 * 150)  # the centre, 150 cells from the ring
    assert (mode, numba, kind) in (("jit", "True", "CPUDispatcher"), ("ahead", "False", "Kernel"))
