"""P(S̃) conditioned on the localisation error σ_loc (beyond the paper: its §VI, issue 25 item 4).

The paper's Example 3 steers its characterisation trials by a position estimate "accurate to
approximately 5 cm" (§V-D), and so does ``data/success_laser.csv``: one table, whatever the robot can
see.  The laser localiser of :mod:`rdkbook.robot.localiser` is 0.5–2 cm off beside feature-rich walls
and several centimetres off in the open (:mod:`rdkbook.planning.localisation_error`).  This module
runs the same trials at several localisation errors and interpolates between them:

- :data:`LOCALISATION_LEVELS` — the errors [m] the trials were steered with: 0.5, 1, 2, 3.5 and 5 cm.
  They span the σ_loc the study maps predict (0.45 cm beside walls to 7 cm in the middle of a 10 m
  room), about evenly in log σ (ratios 2, 2, 1.75, 1.43); above 5 cm nothing is within about 3 m of
  the robot, where every table is at its plateau, so the 5 cm table serves (σ is clamped to the levels).
- :func:`level_trials` — the §III-D characterisation (:func:`rdkbook.risk.trials.characterize`, 38 runs
  of every protocol, carpet and rocky as Example 3) steered with one level's error.  The runs draw from
  the ``trial`` domain with the same keys at every level (common random numbers): the levels differ in
  the scale of the localisation error alone, so their tables differ by the error and not by the luck of
  the draw, and the 5 cm level *is* ``data/trials_laser.csv`` (:data:`SHIPPED_LEVEL`).
- :func:`regenerate_levels` (``python -m rdkbook.risk.localised_success --ship``, or ``--out DIR`` for a
  folder of one's own) — the one command that writes the other levels' tables, new files beside the shipped one (:func:`level_table`); it never
  writes ``success_laser.csv``.
- :class:`LocalisedSuccess` — the levels' models, and P at any σ: **log P is interpolated linearly in
  log σ** between the two levels around σ (:meth:`LocalisedSuccess.weights`), i.e.
  ``P(σ) = P(σ_a)^(1−w) P(σ_b)^w`` with ``w = log(σ/σ_a) / log(σ_b/σ_a)``; constant beyond the first
  and last level.  A geometric mean of non-decreasing tables is non-decreasing, so every interpolated
  table is a valid :class:`rdkbook.risk.success.SuccessModel` table; a 0 at either level stays 0.
- :func:`monotone_in_sigma` — the levels' P of one stretch made non-increasing in σ (isotonic least
  squares, :func:`scipy.optimize.isotonic_regression`): a larger localisation error cannot help, so
  where the levels' promises rise with σ the difference is the trials' noise (38 runs a protocol at
  every level), and the levels that disagree are pooled.  Beside walls, where σ_loc is 0.5–1 cm, the
  tables of the small levels differ by noise alone, and one level's 38 runs decide a promise that
  five levels' runs can (:class:`rdkbook.planning.localised_planner.LocalisedPlanner`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .success import SuccessModel

__all__ = ["LOCALISATION_LEVELS", "SHIPPED_LEVEL", "LASER_TRIAL_TERRAINS", "level_table", "level_trials",
           "regenerate_levels", "LocalisedSuccess", "load_localised_success", "interpolation_weights",
           "monotone_in_sigma"]

#: The localisation errors [m] of the trials (module docstring).
LOCALISATION_LEVELS: tuple[float, ...] = (0.005, 0.01, 0.02, 0.035, 0.05)
#: The level whose table is shipped already: ``success_laser.csv`` (the paper's 5 cm, Example 3).
SHIPPED_LEVEL = 0.05
#: The terrains of the laser trials (Example 3's; :data:`rdkbook.course.regeneration.LASER_TERRAINS`).
LASER_TRIAL_TERRAINS: tuple[str, ...] = ("carpet", "rocky")


def _check_level(sigma: float) -> float:
    sigma = float(sigma)
    if not (math.isfinite(sigma) and sigma > 0):
        raise ValueError(f"localisation error σ={sigma!r} m must be a positive number")
    return sigma


def level_table(sigma: float) -> str:
    """The file name in ``data/`` of the success table of the trials steered with error ``sigma`` [m]:
    ``success_laser.csv`` for :data:`SHIPPED_LEVEL`, else ``success_laser_sigma<mm>mm.csv`` (σ in
    millimetres, e.g. ``success_laser_sigma5mm.csv`` for 0.5 cm)."""
    sigma = _check_level(sigma)
    if math.isclose(sigma, SHIPPED_LEVEL, rel_tol=0, abs_tol=1e-12):
        return "success_laser.csv"
    mm = round(sigma * 1000.0, 3)
    return f"success_laser_sigma{mm:g}mm.csv"


def level_trials(sigma: float, runs: int = 38, *, seed: int = 0, jobs: int = 1, controllers=("slow", "fast"),
                 terrains=LASER_TRIAL_TERRAINS, protocols=None):
    """The characterisation trials (:func:`rdkbook.risk.trials.characterize`) steered by a position
    estimate with error ``sigma`` [m], on Example 3's terrains; every protocol unless ``protocols``.
    The same streams at every ``sigma`` (module docstring)."""
    from .trials import characterize

    kwargs = {} if protocols is None else {"protocols": tuple(protocols)}
    return characterize(runs, controllers, terrains, seed=seed, jobs=jobs, localisation_sigma=_check_level(sigma),
                        **kwargs)


def regenerate_levels(folder: str | Path | None = None, *, levels: Sequence[float] = LOCALISATION_LEVELS,
                      runs: int = 38, seed: int = 0, jobs: int = 1,
                      report: Callable[[str], None] = print) -> list[Path]:
    """Run :func:`level_trials` at every level but :data:`SHIPPED_LEVEL` and write its success table
    (:func:`rdkbook.risk.success.write_success`, with its turn paths) as :func:`level_table` in
    ``folder`` (default ``data/``).  The tables come from the trials as written (4 decimals, a
    temporary file), as the shipped tables do; the trials themselves are not kept.  Returns the paths."""
    import tempfile
    import time

    from ..paths import data_dir
    from .success import estimate_success, write_success
    from .trials import read_trials, write_trials

    folder = data_dir() if folder is None else Path(folder)
    written = []
    for sigma in levels:
        if level_table(sigma) == "success_laser.csv":
            continue  # the shipped table: rewritten only by `rdkbook regenerate`
        t0 = time.perf_counter()
        trials = level_trials(sigma, runs, seed=seed, jobs=jobs)
        with tempfile.TemporaryDirectory() as tmp:
            trials = read_trials(write_trials(trials, Path(tmp) / "trials.csv"))
        path = write_success(estimate_success(trials), folder / level_table(sigma))
        written.append(path)
        report(f"{path.name}: σ = {100 * sigma:g} cm, {trials.groupby(['protocol', 'controller', 'terrain', 'run']).ngroups}"
               f" trials ({time.perf_counter() - t0:.0f} s)")
    return written


def interpolation_weights(levels, sigma) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each σ of ``sigma`` [m], the two levels around it and the weight of the upper one: ``(lower,
    upper, w)`` with ``log P(σ) = (1 − w) log P(levels[lower]) + w log P(levels[upper])`` and ``w``
    linear in log σ; σ below the first level (or above the last) takes that level (``w`` 0 or 1)."""
    levels = np.asarray(levels, dtype=float)
    sigma = np.asarray(sigma, dtype=float)
    if np.any(~np.isfinite(sigma)) or np.any(sigma <= 0):
        raise ValueError("σ_loc must be positive and finite to pick a success table")
    x = np.log(np.clip(sigma, levels[0], levels[-1]))
    grid = np.log(levels)
    upper = np.clip(np.searchsorted(grid, x, side="right"), 1, len(levels) - 1) if len(levels) > 1 else np.zeros(x.shape, int)
    lower = np.maximum(upper - 1, 0)
    span = grid[upper] - grid[lower]
    w = np.where(span > 0, (x - grid[lower]) / np.where(span > 0, span, 1.0), 0.0)
    return lower, upper, np.clip(w, 0.0, 1.0)


def monotone_in_sigma(p) -> np.ndarray:
    """The P of one stretch at each level (``(len(levels),)``, σ increasing), made non-increasing in
    σ: the least-squares isotonic fit (:func:`scipy.optimize.isotonic_regression`, the pool-adjacent-
    violators algorithm, every level weighted alike: each is the same number of trials).  P already
    non-increasing comes back unchanged; levels that rise with σ are replaced by their mean."""
    from scipy.optimize import isotonic_regression

    p = np.asarray(p, dtype=float)
    if p.ndim != 1 or p.size == 0 or np.any(~np.isfinite(p)) or np.any((p < 0) | (p > 1)):
        raise ValueError(f"P by level {p!r}: expected a non-empty 1-d sequence of probabilities")
    return np.clip(isotonic_regression(p, increasing=False).x, 0.0, 1.0)


def _geometric(a, b, w: float) -> np.ndarray:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if w <= 0:
        return a.copy()
    if w >= 1:
        return b.copy()
    with np.errstate(divide="ignore"):
        out = np.exp((1.0 - w) * np.log(a) + w * np.log(b))
    return np.clip(out, 0.0, 1.0)


@dataclass(frozen=True, eq=False)
class LocalisedSuccess:
    """Success models of trials steered with several localisation errors, and P between them.

    Attributes
    ----------
    levels : tuple of float
        The errors [m], strictly increasing.
    models : tuple of SuccessModel
        One per level, with the same controllers, terrains and δ grids.
    """

    levels: tuple[float, ...]
    models: tuple[SuccessModel, ...]

    def __post_init__(self) -> None:
        levels = tuple(_check_level(s) for s in self.levels)
        if not levels or any(b <= a for a, b in zip(levels, levels[1:])):
            raise ValueError(f"levels {levels!r} must be a non-empty, strictly increasing sequence of errors")
        if len(self.models) != len(levels):
            raise ValueError(f"{len(self.models)} models for {len(levels)} levels")
        first = self.models[0]
        for m in self.models[1:]:
            if (m.controllers, m.terrains) != (first.controllers, first.terrains) or not np.array_equal(m.delta, first.delta):
                raise ValueError("the levels' success models must share controllers, terrains and δ grid")
        object.__setattr__(self, "levels", levels)

    def weights(self, sigma) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:func:`interpolation_weights` on :attr:`levels`."""
        return interpolation_weights(self.levels, sigma)

    def level_weights(self, sigma) -> np.ndarray:
        """``(len(levels),)`` weights of each level's ``log P`` at ``sigma`` [m] (two non-zero, summing to 1);
        for an array of σ along a stretch, the mean of their weights (``log P`` of a stretch is the
        length-weighted sum of its parts', eq. 8)."""
        lower, upper, w = self.weights(np.atleast_1d(np.asarray(sigma, dtype=float)))
        out = np.zeros(len(self.levels))
        np.add.at(out, lower, 1.0 - w)
        np.add.at(out, upper, w)
        return out / lower.size

    def log_p(self, controller: str, terrain: str, clearance, length, sigma, corner: bool = False) -> np.ndarray:
        """``log P(S̃(l); δ | σ)`` (eq. 8 at σ): the levels' :meth:`SuccessModel.log_p` interpolated in log σ."""
        lower, upper, w = self.weights(sigma)
        logs = np.array([m.log_p(controller, terrain, clearance, length, corner) for m in self.models])
        idx = np.arange(np.broadcast(np.asarray(clearance), np.asarray(length), np.asarray(sigma)).size)
        shape = np.broadcast(np.asarray(clearance), np.asarray(length), np.asarray(sigma)).shape
        logs = np.broadcast_to(logs, (len(self.models), *shape)).reshape(len(self.models), -1)
        lo = np.broadcast_to(lower, shape).ravel()
        hi = np.broadcast_to(upper, shape).ravel()
        ww = np.broadcast_to(w, shape).ravel()
        a, b = logs[lo, idx], logs[hi, idx]
        with np.errstate(invalid="ignore"):
            out = np.where(ww == 0, a, np.where(ww == 1, b, (1 - ww) * a + ww * b))
        return out.reshape(shape)

    def at(self, sigma: float, *, sided: bool = True) -> SuccessModel:
        """The success model at one error ``sigma`` [m]: every table (steady, corner, turn, switch and,
        with ``sided``, the two-sided and entry tables) interpolated in log σ, the speeds too; the turn
        paths (recorded runs, which cannot be averaged) are the nearer level's in log σ."""
        lower, upper, w = (int(v) if i < 2 else float(v) for i, v in enumerate(self.weights(float(sigma))))
        a, b = self.models[lower], self.models[upper]

        def mix(ta: dict | None, tb: dict | None) -> dict | None:
            if not ta:
                return None
            return {k: _geometric(ta[k], tb[k], w) for k in ta}

        def speeds(sa: dict, sb: dict) -> dict:
            return {k: float(math.exp((1 - w) * math.log(sa[k]) + w * math.log(sb[k]))) for k in sa}

        nearer = b if w >= 0.5 else a
        keep = sided and a.has_sided
        return SuccessModel(a.length, a.delta, mix(a.p, b.p), speeds(a.speeds, b.speeds), mix(a.corner_p, b.corner_p),
                            speeds(a.corner_speeds, b.corner_speeds), mix(a.turn_p, b.turn_p),
                            mix(a.switch_p, b.switch_p), mix(a.sided, b.sided) if keep else None,
                            a.sided_delta if keep else None, nearer.turn_paths,
                            mix(a.sided_entry, b.sided_entry) if keep else None)


def load_localised_success(levels: Sequence[float] = LOCALISATION_LEVELS,
                           folder: str | Path | None = None) -> LocalisedSuccess:
    """The levels' shipped tables (:func:`level_table` in ``folder``, default ``data/``) as a
    :class:`LocalisedSuccess`; a missing table names the command that writes it."""
    from ..paths import data_dir
    from .success import load_success_model

    folder = data_dir() if folder is None else Path(folder)
    models = []
    for sigma in levels:
        path = folder / level_table(sigma)
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no success table for σ = {100 * sigma:g} cm; write it with "
                                    f"`python -m rdkbook.risk.localised_success --ship` (or `--out DIR`)")
        models.append(load_success_model(path))
    return LocalisedSuccess(tuple(levels), tuple(models))


def main(argv=None) -> int:
    """``python -m rdkbook.risk.localised_success [--jobs J] (--out DIR | --ship)``: write the levels'
    success tables (:func:`regenerate_levels`) into ``DIR``, or, with ``--ship`` (the explicit
    regeneration), into the shipped ``data/``; neither given is an error, not a write into data/."""
    import argparse
    import sys

    prog = "python -m rdkbook.risk.localised_success"
    parser = argparse.ArgumentParser(prog=prog, exit_on_error=False,
                                     description="success tables of trials steered with several localisation errors")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (the tables do not depend on it)")
    parser.add_argument("--out", default=None, help="the folder to write into")
    parser.add_argument("--ship", action="store_true", help="regenerate the shipped tables in data/")
    try:
        args, unknown = parser.parse_known_args(argv)
        if unknown:
            raise argparse.ArgumentError(None, f"unrecognised arguments: {' '.join(unknown)}")
        if args.jobs < 1:
            raise argparse.ArgumentError(None, f"--jobs {args.jobs}: expected a positive integer")
        if args.out is not None and not Path(args.out).is_dir():
            raise argparse.ArgumentError(None, f"--out {args.out}: expected an existing folder")
        if (args.out is None) == (not args.ship):
            raise argparse.ArgumentError(None, "give --out DIR (a folder of your own) or --ship (rewrite the "
                                               "shipped tables in data/), one of them")
    except argparse.ArgumentError as error:
        print(f"{prog}: error: {error}", file=sys.stderr)
        return 2
    regenerate_levels(args.out, jobs=args.jobs)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
