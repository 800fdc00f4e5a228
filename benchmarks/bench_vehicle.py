"""Real-time factor of the simulated RDK: simulated seconds per wall-clock second, one vehicle.

Run: ``python benchmarks/bench_vehicle.py``.  Target (issue 2): at least 100× on a 2-core machine.
Prints the median of 7 repetitions of 60 simulated seconds per case.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from rdkbook.seeding import generator
from rdkbook.robot import FAST, SLOW, TURN_IN_PLACE, GaitCommand, GaitMode, CARPET, ROCKY, Hexapod, Obstacle

SIM_SECONDS = 60.0
REPEATS = 7


def one_run(command: GaitCommand, terrain, obstacles=()) -> float:
    robot = Hexapod(generator("benchmark", "vehicle", 0), terrain=terrain, obstacles=obstacles)
    n = int(round(SIM_SECONDS / (command.gait.period / 2)))
    start = time.perf_counter()
    for _ in range(n):
        robot.half_cycle(command)
    return SIM_SECONDS / (time.perf_counter() - start)


def main() -> None:
    walls = [Obstacle.box(-5.0 + 2 * i, 3.0, -4.5 + 2 * i, 3.5) for i in range(6)]
    cases = {
        "slow gait, carpet": (GaitCommand(SLOW, 0.03), CARPET, ()),
        "fast gait, rocky": (GaitCommand(FAST, 0.02), ROCKY, ()),
        "turn in place, carpet": (GaitCommand(TURN_IN_PLACE, mode=GaitMode.TURN), CARPET, ()),
        "fast gait, 6 obstacles": (GaitCommand(FAST, 0.02), CARPET, walls),
    }
    print(f"real-time factor (simulated s / wall s), median of {REPEATS} × {SIM_SECONDS:.0f} s simulated")
    for name, (cmd, terrain, obstacles) in cases.items():
        factors = [one_run(cmd, terrain, obstacles) for _ in range(REPEATS)]
        print(f"  {name:<24} {statistics.median(factors):7.0f}×   (min {min(factors):.0f}×, max {max(factors):.0f}×)")


if __name__ == "__main__":
    main()
