"""The laser localiser's cost inside an execution (issue 25): real-time factor of one execution with
``localisation="laser"`` beside the Gaussian's, and the yardstick of the same run.

Run: ``python benchmarks/bench_localiser.py``.  Target (issue 25): one execution stays at least 100×
real time.  Each case is a 30 m-long straight execution along a feature-rich corridor (about 75 s
simulated, 750 scans), in a fresh process: the whole process a user waits for (imports included) and
the execution alone (after one warm-up run, so numba's cached kernels are loaded).  Times are also
given as ratios to ``/work/shared/bench/yardstick.py`` (scipy's Dijkstra), measured in this run.
"""

from __future__ import annotations

import importlib.util
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

#: Beside the checkout (``/work/main`` → ``/work/shared``), else the machine's shared copy (a worktree).
YARDSTICK = next((p for p in (Path(__file__).resolve().parent.parent.parent / "shared" / "bench" / "yardstick.py",
                              Path("/work/shared/bench/yardstick.py")) if p.is_file()), None)
REPEATS = 3

CHILD = r"""
import json, sys, time
start = time.perf_counter()
from rdkbook.execution import execute_segments
from rdkbook.planning import map_from_boxes
from rdkbook.robot import Segment
walls = [(0.0, 31.0, 0.0, 0.5), (0.0, 31.0, 1.7, 2.2)] + [(x, x + 0.2, 0.5, 0.6) for x in range(1, 30, 2)]
world = map_from_boxes(31.0, 2.2, 0.05, ("carpet",), walls)
line = [Segment((0.5, 1.1), (30.5, 1.1), "slow")]
localisation = sys.argv[1]
e = execute_segments(line, world, (0.5, 1.1, 0.0), run=0, stream="bench", localisation=localisation, keep_trajectory=False)
warm = time.perf_counter()
e = execute_segments(line, world, (0.5, 1.1, 0.0), run=1, stream="bench", localisation=localisation, keep_trajectory=False)
done = time.perf_counter()
print(json.dumps({"sim_s": e.time, "process_s": warm - start, "execution_s": done - warm, "success": e.success,
                  "error_m": e.localisation_error}))
"""


def _yardstick() -> float:
    if YARDSTICK is None:
        raise SystemExit("no yardstick.py beside the checkout nor in /work/shared/bench")
    spec = importlib.util.spec_from_file_location("yardstick", YARDSTICK)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.yardstick()


def main() -> None:
    ruler = _yardstick()
    print(f"yardstick: {ruler * 1000:.1f} ms")
    for localisation in ("gaussian", "laser"):
        runs = [json.loads(subprocess.run([sys.executable, "-c", CHILD, localisation], capture_output=True, text=True,
                                          check=True).stdout) for _ in range(REPEATS)]
        factor = statistics.median(r["sim_s"] / r["execution_s"] for r in runs)
        process = statistics.median(r["process_s"] for r in runs)
        execution = statistics.median(r["execution_s"] for r in runs)
        print(f"  {localisation:<9} {runs[0]['sim_s']:.1f} s simulated: execution {execution:.2f} s "
              f"({execution / ruler:.1f} yardsticks) = {factor:.0f}× real time; first run in a fresh process, "
              f"imports included: {process:.2f} s ({process / ruler:.1f} yardsticks)"
              + (f"; largest localisation error {1000 * runs[0]['error_m']:.0f} mm" if localisation == "laser" else ""))
    print(f"yardstick again: {_yardstick() * 1000:.1f} ms")


if __name__ == "__main__":
    main()
