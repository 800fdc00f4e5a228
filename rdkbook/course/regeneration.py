"""``rdkbook regenerate``: every shipped data file rewritten from the code, in dependency order.

Shipped data are read-only to every other command.  This is the one explicit regeneration: it runs
the experiments of the paper again with the shipped seeds and rewrites ``data/``:

1. the maps (``data/maps/*.map``, :func:`rdkbook.planning.maps.write_example_maps`);
2. the characterisation trials (§III-D): ``trials.csv`` (every controller and terrain, every
   protocol of :data:`rdkbook.risk.trials.PROTOCOLS` but ``rest``) and ``trials_laser.csv`` (carpet and rocky, the
   controllers steering by the 5 cm laser localisation of §V-D);
3. the success tables (§IV-B): ``success.csv`` (the RDK's outline), ``success_point.csv`` (a point
   robot, Example 2) and ``success_laser.csv`` (from the laser trials, Example 3), and the laser
   tables at the other localisation errors of chapter 10 (``success_laser_sigma*mm.csv``,
   :func:`rdkbook.risk.localised_success.regenerate_levels`);
4. the cached studies (§V-D): the execution studies of Examples 1 and 3 (the plans of both models,
   :data:`rdkbook.planning.examples.MODELS`), the turn-rate study, and the executions of the
   generated maps, the development and the test set (:data:`rdkbook.execution.generalisation.TEST_SEEDS`,
   both models, 100 runs a plan), and chapter 10's laser-localised study of the obstacle buffers
   (:func:`rdkbook.execution.localisation_study.buffer_study`, the longest step: about half an hour of
   one core).

Same code, same seeds: the same bytes.  It takes about half an hour on two cores.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

__all__ = ["regenerate", "LASER_TERRAINS"]

#: The terrains of the laser-localised trials (Example 3's terrains).
LASER_TERRAINS = ("carpet", "rocky")


def regenerate(jobs: int = 1, *, report: Callable[[str], None] = print, seed: int = 0) -> list[Path]:
    """Rewrite every shipped data file (module docstring); returns the paths written.

    Parameters
    ----------
    jobs : int
        Worker processes for the trials and the executions (the data do not depend on it).
    report : callable
        Called with one line per file written.
    seed : int
        The base seed of every experiment (the shipped data use 0).
    """
    import pandas as pd

    from ..execution.generalisation import (DEVELOPMENT_SEEDS, GENERATED_STUDY_PATH, TEST_SEEDS, generated_example,
                                            validate_maps)
    from ..execution.results import execution_study, example_plans
    from ..io import write_csv_atomic
    from ..planning.examples import MODELS
    from ..execution.localisation_study import LOCALISATION_STUDY_PATH, buffer_study
    from ..execution.sensitivity import SENSITIVITY_PATH, turn_rate_study
    from ..paths import data_dir
    from ..planning.examples import example_1, example_3
    from ..planning.maps import write_example_maps
    from ..risk.localised_success import regenerate_levels
    from ..risk.success import estimate_success, write_success
    from ..risk.trials import characterize, read_trials, write_trials
    from ..robot.controller import LOCALISATION_SIGMA

    data = data_dir()
    written: list[Path] = []

    def done(path, t0: float) -> None:
        written.append(Path(path))
        report(f"{Path(path).relative_to(data.parent) if data.parent in Path(path).parents else path}"
               f"  ({time.perf_counter() - t0:.0f} s)")

    t0 = time.perf_counter()
    for path in write_example_maps(data / "maps"):
        done(path, t0)
    t0 = time.perf_counter()
    done(write_trials(characterize(38, seed=seed, jobs=jobs), data / "trials.csv"), t0)
    t0 = time.perf_counter()
    laser = characterize(38, terrains=LASER_TERRAINS, seed=seed, jobs=jobs, localisation_sigma=LOCALISATION_SIGMA)
    done(write_trials(laser, data / "trials_laser.csv"), t0)
    # the success tables come from the trials as written (4 decimals), as `rdkbook success` reads them
    trials, laser = read_trials(data / "trials.csv"), read_trials(data / "trials_laser.csv")
    for name, table, footprint in (("success.csv", trials, None), ("success_point.csv", trials, (0.0, 0.0)),
                                   ("success_laser.csv", laser, None)):
        t0 = time.perf_counter()
        done(write_success(estimate_success(table, footprint=footprint), data / name), t0)
    t0 = time.perf_counter()
    for path in regenerate_levels(data, seed=seed, jobs=jobs, report=lambda line: None):
        done(path, t0)
        t0 = time.perf_counter()
    for example in (example_1(), example_3()):
        t0 = time.perf_counter()
        tables = []
        for kind in MODELS:  # the plans of both models, in one cache
            plans = example_plans(example, planner=example.planner(model=kind))
            tables.append(execution_study(plans, runs=200, seed=seed, fresh=True, jobs=jobs))
        table = pd.concat(tables, ignore_index=True).drop_duplicates(["study_key", "run"])
        write_csv_atomic(table, data / f"executions_{example.name}.csv", "%.6g")
        done(data / f"executions_{example.name}.csv", t0)
    t0 = time.perf_counter()
    turn_rate_study(runs=100, seed=seed, fresh=True, write=True, jobs=jobs)
    done(SENSITIVITY_PATH, t0)
    t0 = time.perf_counter()
    GENERATED_STUDY_PATH.unlink(missing_ok=True)
    seeds = DEVELOPMENT_SEEDS + TEST_SEEDS
    examples = [generated_example(s) for s in seeds]
    for kind in MODELS:  # the second keeps the first's executions and adds its own
        validate_maps(examples, runs=100, seed=seed, model=kind, jobs=jobs, write=True, seeds=seeds, pieces=False)
    done(GENERATED_STUDY_PATH, t0)
    t0 = time.perf_counter()
    LOCALISATION_STUDY_PATH.unlink(missing_ok=True)
    buffer_study(seed=seed, jobs=jobs, path=LOCALISATION_STUDY_PATH)
    done(LOCALISATION_STUDY_PATH, t0)
    return written
