"""Wall time of the default characterisation (38 runs × 2 controllers × 6 terrains for every protocol
of :func:`rdkbook.risk.characterize`; the run count is printed).

Run: ``python benchmarks/bench_characterize.py``.  Target (issue 3): ≤ 60 s on a 2-core machine.
Prints the median of 3 repetitions for 1 and 2 worker processes.
"""

from __future__ import annotations

import statistics
import time

from rdkbook.risk import characterize


def main() -> None:
    for jobs in (1, 2):
        times = []
        for _ in range(3):
            start = time.perf_counter()
            df = characterize(jobs=jobs)
            times.append(time.perf_counter() - start)
        runs = df.groupby(["controller", "terrain", "run"]).ngroups
        print(f"jobs={jobs}: {statistics.median(times):6.2f} s  ({runs} runs, {len(df)} samples; min {min(times):.2f} s)")


if __name__ == "__main__":
    main()
