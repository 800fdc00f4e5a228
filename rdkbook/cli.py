"""The ``rdkbook`` command (also ``python -m rdkbook``).

Subcommands print human-readable tables by default and exactly one JSON object with ``--json``.
Exit status: 0 success, 1 ``plan`` found no plan, 2 bad input (one line on stderr naming it), 130
interrupted (Ctrl-C; nothing half-written).  Shipped data (``data/``) are read-only: ``success`` and
``characterize`` write into the current directory unless ``--out`` names a file.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import time
from pathlib import Path

from . import __version__
from .paths import is_shipped, shipped, source_checkout

DEFAULT_TRIALS = shipped("trials.csv")
DEFAULT_SUCCESS = shipped("success.csv")
#: Where ``characterize`` and ``success`` write by default: in the current directory.
DEFAULT_TRIALS_OUT = "trials.csv"
DEFAULT_SUCCESS_OUT = "success.csv"
PLOT_FORMATS = ("png", "pdf", "svg")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr (exit status 2), naming the option."""

    def error(self, message: str):  # noqa: D102 - argparse's hook
        self.exit(2, f"{self.prog}: error: {message}\n")


# ---------------------------------------------------------------------- option types
def _int(value: str) -> int:
    try:
        return int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid int value: {value!r}") from None


def _seed(value: str) -> int:
    n = _int(value)
    if n < 0:
        raise argparse.ArgumentTypeError(f"{value!r} must be an integer ≥ 0 (a random seed)")
    return n


def _count(value: str) -> int:
    n = _int(value)
    if n < 1:
        raise argparse.ArgumentTypeError(f"{value!r} must be an integer ≥ 1")
    return n


def _float(value: str) -> float:
    try:
        x = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid float value: {value!r}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"{value!r} must be a finite number")
    return x


def _positive(value: str) -> float:
    x = _float(value)
    if x <= 0:
        raise argparse.ArgumentTypeError(f"{value!r} must be a number > 0")
    return x


def _non_negative(value: str) -> float:
    x = _float(value)
    if x < 0:
        raise argparse.ArgumentTypeError(f"{value!r} must be a number ≥ 0")
    return x


def _footprint(value: str):
    """``point`` or ``LENGTHxWIDTH`` in metres (e.g. ``0.5x0.4``) → :class:`rdkbook.planning.lattice.Footprint`."""
    from .planning.lattice import POINT, Footprint

    if value.strip().lower() == "point":
        return POINT
    m = re.fullmatch(r"\s*([0-9.eE+-]+)\s*[x×X*]\s*([0-9.eE+-]+)\s*", value)
    try:
        length, width = float(m.group(1)), float(m.group(2))  # type: ignore[union-attr]
    except (AttributeError, ValueError):
        raise argparse.ArgumentTypeError(
            f"{value!r} must be LENGTHxWIDTH in metres (e.g. 0.5x0.4) or 'point'") from None
    if not (math.isfinite(length) and math.isfinite(width) and length > 0 and width > 0):
        raise argparse.ArgumentTypeError(f"{value!r}: length and width must be positive metres "
                                         "(use 'point' for a point robot)")
    if length > 100 or width > 100:
        raise argparse.ArgumentTypeError(f"{value!r}: a footprint of more than 100 m; expected metres")
    return Footprint(length, width)


def _mus(value: str) -> tuple[float, ...]:
    """A comma-separated list of risk weights μ ≥ 0."""
    parts = [v.strip() for v in value.split(",")]
    if not value.strip() or any(not v for v in parts):
        raise argparse.ArgumentTypeError(f"{value!r} must be comma-separated numbers ≥ 0, e.g. 0,1,10,100")
    out = []
    for v in parts:
        x = _non_negative(v)
        out.append(x)
    return tuple(out)


def _names(value: str) -> tuple[str, ...]:
    """A comma-separated list of names, none empty."""
    names = tuple(n.strip() for n in value.split(","))
    if not value.strip() or any(not n for n in names):
        raise argparse.ArgumentTypeError(f"{value!r} must be comma-separated names, none empty")
    return names


_NEGATIVE_VALUE = re.compile(r"-[0-9.]")


def _join_negative_values(argv: list[str]) -> list[str]:
    """``--start -1,0,0`` → ``--start=-1,0,0``: argparse reads ``-1,0,0`` as an option otherwise."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] in ("--start", "--goal") and i + 1 < len(argv) and _NEGATIVE_VALUE.match(argv[i + 1]):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
            continue
        out.append(argv[i])
        i += 1
    return out


# ---------------------------------------------------------------------- helpers
def _warn(command: str, message: str) -> None:
    print(f"rdkbook {command}: warning: {message}", file=sys.stderr)


def _output_file(value: str | None, default: str, option: str = "--out") -> Path:
    """The file a command writes: ``value`` if given (it may name a shipped file: an explicit
    regeneration), else ``default`` in the current directory, which must not be shipped data."""
    path = Path(value if value is not None else default)
    if value is not None and not value.strip():
        raise ValueError(f"{option} '' names no file; expected a file name such as {default}")
    if path.is_dir():
        raise ValueError(f"{option} {value or default} is a directory; expected a file name such as "
                         f"{path / default}")
    if value is None and is_shipped(path):
        raise ValueError(f"the default output {path.resolve()} is shipped data, which no command overwrites "
                         f"by default; name the file with {option}")
    return path.absolute()


def _pose(value: str, what: str, command: str):
    """A command-line pose ``x,y,θ`` (θ in degrees), warning when θ looks like radians."""
    from .planning.planner import parse_pose

    pose = parse_pose(value, what)
    theta = float(value.split(",")[2])
    if 0 < abs(theta) <= 2 * math.pi and theta != round(theta):
        _warn(command, f"{what} θ = {theta:g} is read as degrees, as --{what} expects; if you meant radians, "
                       f"give {math.degrees(theta):.1f}")
    return pose


def _fmt_pose(pose) -> str:
    return f"({pose[0]:.3f}, {pose[1]:.3f}, {math.degrees(pose[2]):.1f}°)"


# ---------------------------------------------------------------------- commands
def _cmd_gaits(args: argparse.Namespace) -> int:
    from .robot.calibration import gaits_report
    from .robot.gait import PAPER_TABLE_I

    report = gaits_report(seed=args.seed)
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print("Gaits measured afresh in the simulator (carpet unless said) beside the paper (Table I, Fig. 3)")
    print(f"{'gait':<6} {'quantity':<24} {'simulated':>10} {'paper':>8}")
    paper_rocky = {"slow": 0.356, "fast": 0.591}
    for gait in ("slow", "fast"):
        r = report[gait]
        print(f"{gait:<6} {'speed v [m/s]':<24} {r['speed']:>10.3f} {PAPER_TABLE_I[gait]['speed']:>8.3f}")
        print(f"{'':<6} {'eta [rad/s per s]':<24} {r['eta']:>10.2f} {PAPER_TABLE_I[gait]['eta']:>8.2f}")
        print(f"{'':<6} {'min turn radius [m]':<24} {r['min_turn_radius']:>10.2f} {'~1':>8}")
        print(f"{'':<6} {'speed on rocky [m/s]':<24} {r['speed_rocky']:>10.3f} {paper_rocky[gait]:>8.3f}")
    tip = report["turn_in_place"]
    print(f"turn in place: yaw rate {tip['yaw_rate']:.3f} rad/s (a full turn in {tip['turn_time']:.1f} s), "
          f"centre drift {100 * tip['drift_per_turn']:.1f} cm per turn")
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    if not source_checkout():
        raise ValueError("reproduce needs the source checkout (the git repository with its data/ and "
                         "notebooks/); run it there: git clone the project, pip install -r environment.txt")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {args.out} is a file; expected a folder for the figures")
    from .course.reproduction import format_rows, reproduce, to_json

    result = reproduce(args.out, seed=args.seed, progress=not args.json and not args.quiet, fresh=args.fresh)
    if args.json:
        print(to_json(result))
    else:
        print(format_rows(result["rows"]))
        print(f"\n{len(result['figures'])} figures written to {args.out}/:")
        for path in result["figures"]:
            print(f"  {path}")
    return 0


def _cmd_regenerate(args: argparse.Namespace) -> int:
    if not source_checkout():
        raise ValueError("regenerate rewrites the repository's data/ folder; run it in the source checkout")
    from .course.regeneration import regenerate

    regenerate(args.jobs, report=lambda line: print(line, flush=True))
    return 0


def _cmd_characterize(args: argparse.Namespace) -> int:
    from .risk.trials import PAPER_TABLE_II, characterize, summarize_trials, write_trials

    out = _output_file(args.out, DEFAULT_TRIALS_OUT)
    kwargs = {"terrains": args.terrains} if args.terrains is not None else {}
    df = characterize(args.runs, seed=args.seed, jobs=args.jobs, progress=not args.json, **kwargs)
    path = write_trials(df, out)
    summary = summarize_trials(df)
    if args.json:
        print(json.dumps({**{k: summary[k] for k in ("runs", "speeds", "rms_cross_track")}, "out": str(path)},
                         indent=2))
        return 0
    print(f"{summary['runs']} runs per controller and terrain written to {path} ({len(df)} samples)")
    print("\nTable II: controller speeds [m/s], simulated (paper)")
    terrains_seen = list(next(iter(summary["speeds"].values())))
    print(f"{'':<6}" + "".join(f"{t:>18}" for t in terrains_seen))
    for c, row in summary["speeds"].items():
        cells = []
        for t in terrains_seen:
            paper = PAPER_TABLE_II.get(c, {}).get(t)
            cells.append(f"{row[t]:.3f}" + (f" ({paper:.3f})" if paper else "        "))
        print(f"{c:<6}" + "".join(f"{x:>18}" for x in cells))
    print("\nRMS cross-track error [cm] (Fig. 4)")
    print(f"{'':<6}" + "".join(f"{t:>10}" for t in terrains_seen))
    for c, row in summary["rms_cross_track"].items():
        print(f"{c:<6}" + "".join(f"{100 * row[t]:>10.2f}" for t in terrains_seen))
    return 0


def _cmd_success(args: argparse.Namespace) -> int:
    from .risk.success import JSON_DELTAS, estimate_success, write_success
    from .risk.trials import read_trials

    out = _output_file(args.out, DEFAULT_SUCCESS_OUT)
    trials = read_trials(args.trials)
    estimate = estimate_success(trials, length=args.length)
    path = write_success(estimate, out)
    model = estimate.model()
    if args.json:
        p = {c: {t: [round(float(v), 6) for v in model.p_length(c, t, JSON_DELTAS)] for t in model.terrains}
             for c in model.controllers}
        print(json.dumps({"length": model.length, "delta": list(JSON_DELTAS), "p": p, "out": str(path)}, indent=2))
        return 0
    print(f"P(S~(L = {model.length:g} m); δ) from {args.trials}, model (raw k/n), written to {path}")
    print(f"{'controller/terrain':<18}" + "".join(f"{'δ=' + format(d, 'g') + ' m':>16}" for d in JSON_DELTAS))
    for c in model.controllers:
        for t in model.terrains:
            curve = estimate.curve(c, t).set_index("delta_m")
            cells = []
            for d in JSON_DELTAS:
                row = curve.iloc[int((abs(curve.index - d)).argmin())]
                cells.append(f"{row['p_model']:.2f} ({int(row['n_stay'])}/{int(row['n_start'])})")
            print(f"{c + '/' + t:<18}" + "".join(f"{x:>16}" for x in cells))
    return 0


def _plot_output(value: str | None) -> Path | None:
    if value is None:
        return None
    path = Path(value)
    if path.is_dir():
        raise ValueError(f"--plot {value} is a directory; expected a file name such as {path / 'plan.png'}")
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in PLOT_FORMATS:
        raise ValueError(f"--plot {value}: expected a file ending in {', '.join('.' + f for f in PLOT_FORMATS)}")
    if not path.absolute().parent.is_dir():
        raise ValueError(f"--plot {value}: the folder {path.absolute().parent} does not exist")
    return path.absolute()


def _cmd_plan(args: argparse.Namespace) -> int:
    from .planning.lattice import POINT, RDK_FOOTPRINT, LatticeParams
    from .planning.maps import load_map, resolve_map
    from .planning.planner import Planner, engine_for, kernels_cold
    from .risk.success import load_success_model

    plot = _plot_output(args.plot)
    if args.footprint is not None and args.robot is not None:
        raise ValueError("give --footprint or --robot, not both (--robot point is --footprint point)")
    footprint = args.footprint if args.footprint is not None else (POINT if args.robot == "point" else RDK_FOOTPRINT)
    start = _pose(args.start, "start", "plan")
    goal = _pose(args.goal, "goal", "plan")
    path = resolve_map(args.map)
    m = load_map(path)
    model = load_success_model(args.success) if args.success is not None else load_success_model(DEFAULT_SUCCESS)
    params = LatticeParams(charge_turns=not args.free_turns, turn_margin=args.turn_margin,
                           **({"turn_rate": args.turn_rate} if args.turn_rate is not None else {}))
    budget = _time_budget(args.time_budget)
    if engine_for(m, args.engine) == "fast" and kernels_cold():
        print("rdkbook plan: compiling the planner once, about 10 s (numba keeps it for the next runs; "
              "`rdkbook warmup` compiles it ahead)", file=sys.stderr)
    t0 = time.perf_counter()
    with _plan_progress(enabled=not args.json) as progress:
        planner = Planner(m, footprint, model, params, args.margin, engine=args.engine, progress=progress,
                          terrain_order=args.terrain_order)
        if budget is not None:  # the budget covers building the lattice too
            budget = max(0.0, budget - (time.perf_counter() - t0))
        result = planner.plan(start, goal, args.mu, eps=args.eps, eps_step=args.eps_step, time_budget=budget)
    snapped = [(what, asked, got) for what, asked, got in (("start", start, result.start), ("goal", goal, result.goal))
               if max(abs(asked[0] - got[0]), abs(asked[1] - got[1]), abs(math.remainder(asked[2] - got[2], 2 * math.pi)))
               > 1e-9]
    if plot is not None:
        _write_plot(plot, planner, result, path)
    if args.json:
        d = result.to_dict()
        d["requested_start"] = [round(start[0], 6), round(start[1], 6), round(math.degrees(start[2]), 6)]
        d["requested_goal"] = [round(goal[0], 6), round(goal[1], 6), round(math.degrees(goal[2]), 6)]
        d["map"] = str(path)
        d["terrain_order"] = list(planner.map.terrains)
        d["plot"] = str(plot) if plot is not None else None
        print(json.dumps(d, indent=2))
        return 0 if result.found else 1
    print(f"plan on {path} from {_fmt_pose(result.start)} to {_fmt_pose(result.goal)}, μ = {result.mu:g}")
    for what, asked, got in snapped:
        print(f"{what} {_fmt_pose(asked)} snapped to the lattice state {_fmt_pose(got)} "
              f"(cell centres every {planner.map.resolution:g} m, headings every 22.5°)")
    if plot is not None:
        print(f"picture written to {plot}")
    if not result.found:
        print(f"no plan: {result.message} ({result.expansions} expansions, {result.planning_s:.3f} s)")
        return 1
    print(f"time {result.time:.2f} s, P(success) {result.p_success:.3f}, cost {result.cost:.3f}, "
          f"ε = {result.eps:g} (bound {result.bound:.3f}), {result.expansions} expansions, "
          f"{result.planning_s:.3f} s")
    print(f"{'#':>3} {'from (x, y, θ°)':>24} {'to (x, y, θ°)':>24} {'controller':>13} {'terrain':>9} "
          f"{'δ [m]':>7} {'l [m]':>6} {'t [s]':>6} {'P':>6}")
    for i, seg in enumerate(result.segments, start=1):
        a = f"({seg.start[0]:.3f}, {seg.start[1]:.3f}, {math.degrees(seg.start[2]):.1f})"
        b = f"({seg.end[0]:.3f}, {seg.end[1]:.3f}, {math.degrees(seg.end[2]):.1f})"
        print(f"{i:>3} {a:>24} {b:>24} {seg.controller:>13} {seg.terrain:>9} {seg.clearance:>7.3f} "
              f"{seg.length:>6.3f} {seg.time:>6.2f} {seg.p:>6.3f}")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from .execution.validation import validate, validation_json

    if args.generated is not None or args.map is not None:
        return _validate_maps(args)
    for option in ("start", "goal", "mu", "success"):
        if getattr(args, option) is not None:
            raise ValueError(f"--{option} is for --map FILE (validate on your own map); without --map, "
                             "validate checks Examples 1 and 3")
    runs = 200 if args.runs is None else args.runs
    v = validate(runs, fresh=args.fresh, seed=0 if args.seed is None else args.seed, jobs=args.jobs, model=args.model,
                 localisation=args.localisation)
    if args.json:
        print(json.dumps(validation_json(v), indent=2))
        return 0
    print(f"Predicted against executed, {v.plans[0].runs} executions per plan ({args.model} model, "
          f"{_LOCALISATION_WORDS[args.localisation]}); corners charged at {v.turn_rate:.3f} rad/s beyond θ_max")
    _print_plans(v.plans)
    _print_summary(v.summary())
    if v.turn_rate_plans:
        print("\nThe turn-rate study (Example 1's plans with faster turn-in-place gaits, 100 runs each):")
        print(f"{'rate':>9} {'plan':>6} {'μ':>8} {'P planned':>9} {'executed':>8} {'95 % interval':>15}  verdict")
        for r in v.turn_rate_plans:
            lo, hi = r["p_executed_ci"]
            print(f"{r['rate']:>5g} r/s {r['plan']:>6} {r['mu']:>8.3g} {r['p_predicted']:>9.3f} {r['p_executed']:>8.3f} "
                  f"{f'[{lo:.3f}, {hi:.3f}]':>15}  {r['verdict']}")
    if args.pieces:
        _print_pieces(v)
    return 0


def _validate_maps(args: argparse.Namespace) -> int:
    """``validate --generated N`` or ``validate --map FILE --start … --goal …``."""
    from .execution.generalisation import (GENERATED_MUS, TEST_SEEDS, generated_example, map_example,
                                           validate_maps)
    from .execution.validation import validation_json

    if args.generated is not None and args.map is not None:
        raise ValueError("give --generated N or --map FILE, not both")
    runs = 100 if args.runs is None else args.runs
    if args.generated is not None:
        for option in ("start", "goal", "success"):
            if getattr(args, option) is not None:
                raise ValueError(f"--{option} is for --map FILE; generated maps bring their own")
        first = TEST_SEEDS[0] if args.seed is None else args.seed
        seeds = list(range(first, first + args.generated))
        examples = [generated_example(s) for s in seeds]
        mus = GENERATED_MUS if args.mu is None else args.mu
    else:
        from .planning.maps import load_map, resolve_map
        from .planning.planner import parse_pose

        if args.start is None or args.goal is None:
            raise ValueError("--map FILE needs --start x,y,θ and --goal x,y,θ (metres, metres, degrees)")
        m = load_map(resolve_map(args.map))
        success = args.success
        if success is not None and not Path(success).is_file():
            raise ValueError(f"--success {success}: no such file (a success table, data/SUCCESS.md schema)")
        examples = [map_example(m, parse_pose(args.start, "start"), parse_pose(args.goal, "goal"),
                                name=Path(args.map).stem, success_table=str(Path(success).resolve()) if success
                                else "success.csv", localisation_sigma=0.0)]
        seeds = [None]
        mus = (0.0, 1.0, 10.0, 100.0) if args.mu is None else args.mu
    v = validate_maps(examples, runs=runs, mus=mus, model=args.model, jobs=args.jobs, fresh=args.fresh,
                      seeds=seeds, pieces=args.pieces or args.json, localisation=args.localisation)
    if args.json:
        print(json.dumps(validation_json(v), indent=2))
        return 0
    print(f"Predicted against executed, {runs} executions per plan ({args.model} model, "
          f"{_LOCALISATION_WORDS[args.localisation]}), {len(v.maps)} map{'s' if len(v.maps) != 1 else ''}")
    _print_plans(v.plans, by_map=True)
    print(f"\n{'map':<16} {'seed':>5} {'plans':>5} {'mean |ΔP|':>9} {'largest':>8} {'Spearman':>8}")
    for m in v.maps:
        rho = f"{m.spearman:.2f}" if math.isfinite(m.spearman) else "—"
        print(f"{m.name:<16} {m.seed if m.seed is not None else '—':>5} {len(m.plans):>5} {m.mean_abs_dp:>9.3f} "
              f"{m.max_abs_dp:>8.3f} {rho:>8}")
    s = v.summary()
    _print_summary(s)
    rho = s["spearman_min"]
    print(f"Spearman on maps with ≥ 3 plans: lowest {rho:.2f}, mean {s['spearman_mean']:.2f} (target ≥ "
          f"{s['targets']['spearman']}); safer plans executing significantly worse than faster ones: "
          f"{s['safety_violations']}" if math.isfinite(rho) else "no map has three plans or more")
    if args.pieces:
        _print_pieces(v)
    return 0


#: How ``--localisation`` reads in a report.
_LOCALISATION_WORDS = {"gaussian": "5 cm Gaussian localisation", "laser": "laser localiser",
                       "none": "no localisation error"}


def _print_plans(plans, by_map: bool = False) -> None:
    first = "map" if by_map else "example"
    laser = any(c.lost_runs is not None for c in plans)   # the laser localiser's: in how many runs it lost the robot
    print(f"{first:<16} {'plan':>6} {'risk':>6} {'μ':>8} {'P planned':>9} {'executed':>8} {'95 % interval':>15} "
          f"{'t planned':>9} {'executed':>8} {'length':>7} {'rough':>6}" + (f" {'lost':>5}" if laser else ""))
    for c in plans:
        lo, hi = c.p_executed_ci
        flag = "  optimistic" if c.optimistic else "  pessimistic" if c.pessimistic else ""
        lost = f" {c.lost_runs if c.lost_runs is not None else '—':>5}" if laser else ""
        print(f"{c.example:<16} {c.label:>6} {c.risk or '':>6} {c.mu:>8.3g} {c.p_predicted:>9.3f} {c.p_executed:>8.3f} "
              f"{f'[{lo:.3f}, {hi:.3f}]':>15} {c.time_planned_s:>9.2f} {c.time_executed_s:>8.2f} "
              f"{c.length_m:>7.2f} {c.rough_length_m:>6.2f}{lost}{flag}")


def _print_summary(s: dict) -> None:
    t = s["targets"]
    print(f"mean |ΔP| {s['mean_abs_dp']:.3f} (target ≤ {t['mean_abs_dp']}), largest {s['max_abs_dp']:.3f} "
          f"(≤ {t['max_abs_dp']}); mean log error {s['mean_log_error']:.2f} decades, largest "
          f"{s['max_log_error']:.2f}; largest time error {100 * s['max_time_error']:.1f} % "
          f"(≤ {100 * t['time_rel']:.0f} %); optimistic plans: {', '.join(s['optimistic']) or 'none'}; "
          f"pessimistic: {len(s['pessimistic'])}")
    if "lost_runs" in s:
        from .robot.localiser import LocaliserParams

        print(f"the laser localiser lost the robot (its estimate more than {100 * LocaliserParams().lost_distance:g} cm "
              f"from the truth at a scan) in {s['lost_runs']} of {s['localised_runs']} runs")
    q = s["pieces"]
    if q["at_risk"]:
        print(f"pieces at risk: {q['at_risk']}, mean |ΔP| {q['mean_abs_dp']:.3f}, largest {q['max_abs_dp']:.3f}, "
              f"optimistic {q['optimistic']}, pessimistic {q['pessimistic']}")


def _print_pieces(v) -> None:
    """``rdkbook validate --pieces``: every piece at risk (:meth:`rdkbook.execution.validation.Validation.pieces_frame`)."""
    print()
    print("Piece by piece — turn: arriving at a corner and turning in place (turn table); exit: the segment after "
          "it (post-corner table); straight: the rest of the line (steady table). Of the runs that reached a piece, "
          "how many passed it. An exit's 'in'/'out': its smallest sideways clearance on the inside and the outside "
          "of its turn (a corner pushes the robot outwards; δ is the nearest collision in any direction):")
    print(f"{'example':<10} {'plan':>6} {'line':>4} {'piece':>8} {'controller':>13} {'terrain':>8} {'δ [m]':>6} "
          f"{'in':>5} {'out':>5} {'l [m]':>6} {'P planned':>9} {'passed':>9} {'executed':>8} {'95 % interval':>15}")
    frame = v.pieces_frame()

    def side(value: float) -> str:
        return f"{value:>5.2f}" if math.isfinite(value) else f"{'—':>5}"

    for r in frame.itertuples():
        executed = f"{r.success_rate:.3f}" if r.runs else "—"
        print(f"{r.example:<10} {r.plan:>6} {r.line:>4} {r.kind:>8} {r.controller:>13} {r.terrain:>8} "
              f"{r.clearance_m:>6.3f} {side(r.inside_m)} {side(r.outside_m)} {r.length_m:>6.2f} {r.predicted_p:>9.3f} "
              f"{f'{r.passed}/{r.runs}':>9} {executed:>8} {f'[{r.success_low:.3f}, {r.success_high:.3f}]':>15}")
    reached = frame[frame.runs > 0]
    if len(reached):
        w = reached.loc[(reached.predicted_p - reached.success_rate).abs().idxmax()]
        print(f"largest piece |ΔP|: {w.example} {w.plan} line {w.line} ({w.kind}): "
              f"{w.predicted_p:.3f} planned, {w.success_rate:.3f} executed")


def _cmd_warmup(args: argparse.Namespace) -> int:
    from ._jit import cache_dir
    from .execution.batched import warm_up_batch
    from .planning.planner import warm_up

    if not args.json:
        print("compiling the planner's kernels and the batched Monte Carlo step: numba's JIT (about 10 s unless "
              "cached), then " + ("nothing more (--jit-only)" if args.jit_only else
                                  "their ahead-of-time builds (about 30 s each) unless they are already built")
              + " …", file=sys.stderr)
    t0 = time.perf_counter()
    result = warm_up(ahead=not args.jit_only, force=args.force)
    batch = warm_up_batch(ahead=not args.jit_only, force=args.force)
    elapsed = time.perf_counter() - t0
    where = cache_dir() or "numba's cache next to the installed code (__pycache__)"
    if args.json:
        print(json.dumps({**result, "batch": batch, "seconds": round(elapsed, 3), "cache": where}, indent=2))
        return 0
    if result["already_built"] and batch["already_built"]:
        print(f"nothing to compile: the ahead-of-time builds for this source and these library versions are there "
              f"(`rdkbook warmup --force` builds them again; cache: {where})")
    else:
        compiled = sum(len(r["kernels"]) for r in (result, batch) if not r["already_built"])
        kept = [what for what, r in (("the planner's", result), ("the Monte Carlo step's", batch)) if r["already_built"]]
        print(f"{compiled} kernels compiled in {elapsed:.1f} s (cache: {where})"
              + (f"; {kept[0]} ahead-of-time build was already there" if kept else ""))
    for what, r in (("", result), (" of the Monte Carlo step", batch)):
        if r["ahead"]:
            print(f"ahead-of-time build{what}: {r['ahead']}; " + ("`rdkbook plan` now loads it without numba" if not what
                                                                 else "a batched Monte Carlo loads it without numba"))
        elif r["ahead_error"]:
            print(f"no ahead-of-time build{what} ({r['ahead_error']}); the kernels load from numba's cache")
    return 0


def _cmd_course(args: argparse.Namespace) -> int:
    from .course.student_copy import copy_course

    copy = copy_course(args.dir, force=args.force, solutions=args.solutions)
    notebooks = [f for f in copy.files if f.suffix == ".ipynb"]
    print(f"{len(notebooks)} notebooks and {len(copy.files) - len(notebooks)} other files copied to {copy.folder}/")
    for f in copy.files:
        print(f"  {f}")
    print(f"open the course with: jupyter lab {copy.folder}")
    return 0


def _time_budget(value: float | None) -> float | None:
    """``--time-budget``: seconds for the whole query, building the lattice included."""
    import math

    if value is not None and not (math.isfinite(value) and value >= 0):
        raise ValueError(f"--time-budget {value!r} must be a number of seconds ≥ 0")
    return value


class _plan_progress:
    """A context giving ``progress(stage, done, total)`` for :func:`rdkbook.planning.planner.plan`: a tqdm bar
    on stderr for the build and one for the search, each shown only once it has run about 2 s (tqdm is
    imported then: a quick plan never loads it)."""

    def __init__(self, enabled: bool = True, delay: float = 2.0) -> None:
        self.enabled, self.delay, self.bars, self.started = enabled, delay, {}, {}

    def __enter__(self):
        if not self.enabled:
            return None
        return self.update

    def update(self, stage: str, done: int, total: int | None) -> None:
        bar = self.bars.get(stage)
        if bar is None:
            started = self.started.setdefault(stage, time.perf_counter())
            if time.perf_counter() - started < self.delay:
                return
            from tqdm import tqdm

            desc = {"build": "building the lattice", "search": "ARA* expansions"}.get(stage, stage)
            bar = self.bars[stage] = tqdm(total=total, desc=desc, file=sys.stderr, unit="" if total else " exp",
                                          leave=False)
        bar.update(done - bar.n)

    def __exit__(self, *exc) -> None:
        for bar in self.bars.values():
            bar.close()


def _write_plot(path: Path, planner, result, map_path: Path) -> None:
    """The plan on its map (paper colours, segments numbered as in the table), written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .io import write_atomic
    from .planning.lattice import TURN_CONTROLLER
    from .plots.planning import plot_map, plot_plan, plot_segment_numbers
    from .plots.tracking import CONTROLLER_COLOURS

    m = planner.map
    colours = {c: v for c, v in CONTROLLER_COLOURS.items() if c in planner.model.controllers}
    if not colours:  # a robot's own controllers: as in Fig. 7, the fastest red and the slowest blue
        model = planner.model
        by_speed = sorted(model.controllers, key=lambda c: -sum(model.speed(c, t) for t in model.terrains))
        colours = {by_speed[0]: CONTROLLER_COLOURS["fast"]}
        if len(by_speed) > 1:
            colours[by_speed[-1]] = CONTROLLER_COLOURS["slow"]
    own = iter(("tab:purple", "tab:orange", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:grey") * 4)
    for name in planner.model.controllers:
        colours.setdefault(name, next(own))
    fig, ax = plt.subplots(figsize=(7, 7 * min(2.0, max(0.5, m.height / m.width))), layout="constrained")
    plot_map(ax, m)
    plot_plan(ax, result, colours=colours)
    plot_segment_numbers(ax, result)
    ax.plot(*result.start[:2], "o", color="k", mec="w", ms=8, label="start")
    ax.plot(*result.goal[:2], "*", color="k", mec="w", ms=13, label="goal")
    for name in dict.fromkeys(s.controller for s in result.segments if s.controller != TURN_CONTROLLER):
        ax.plot([], [], color=colours[name], lw=2, label=f"{name} controller")
    title = (f"{map_path.stem}, μ = {result.mu:g}: time {result.time:.1f} s, P(success) {result.p_success:.3f}"
             if result.found else f"{map_path.stem}, μ = {result.mu:g}: no plan ({result.message})")
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8)
    try:
        write_atomic(path, lambda tmp: fig.savefig(tmp, format=path.suffix.lower().lstrip("."), dpi=120))
    finally:
        plt.close(fig)


# ---------------------------------------------------------------------- the parser
def _gaits_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=_seed, default=0, help="base seed of the simulations (default 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_gaits)


def _characterize_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--runs", type=_count, default=38, help="runs per controller and terrain (default 38)")
    p.add_argument("--terrains", type=_names, default=None,
                   help="comma-separated simulator terrains (default: all six)")
    p.add_argument("--seed", type=_seed, default=0, help="base seed (default 0)")
    p.add_argument("--jobs", type=_count, default=1, help="worker processes (the data do not depend on it)")
    p.add_argument("--out", default=None,
                   help=f"output CSV (default {DEFAULT_TRIALS_OUT} in the current directory; the shipped "
                        "data/trials.csv is rewritten only if you name it)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_characterize)


def _success_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--trials", default=str(DEFAULT_TRIALS), help="trial table (default: the shipped data/trials.csv)")
    p.add_argument("--length", type=_positive, default=1.0, help="characteristic length L in metres (default 1)")
    p.add_argument("--out", default=None,
                   help=f"output CSV (default {DEFAULT_SUCCESS_OUT} in the current directory; the shipped "
                        "data/success.csv is rewritten only if you name it)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_success)


def _reproduce_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="figures", help="output folder (default figures/)")
    p.add_argument("--seed", type=_seed, default=0, help="base seed (default 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--fresh", action="store_true",
                   help="recompute the cached Monte Carlo executions (data/executions_*.csv, a few minutes)")
    p.set_defaults(func=_cmd_reproduce)


def _regenerate_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--jobs", type=_count, default=1, help="worker processes (the data do not depend on it)")
    p.set_defaults(func=_cmd_regenerate)


def _validate_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--runs", type=_count, default=None,
                   help="executions per plan (default 200 for the examples, 100 on other maps)")
    p.add_argument("--fresh", action="store_true",
                   help="execute every plan again (nothing is written into data/)")
    p.add_argument("--seed", type=_seed, default=None,
                   help="the examples: base seed of the executions (default 0); with --generated: the first "
                        "map's seed (default 2000, the test set)")
    p.add_argument("--model", choices=("measured", "paper"), default="measured",
                   help="measured: every section priced as the trials measured it (default); paper: the paper's "
                        "model, every section from steady state and turns without risk")
    p.add_argument("--generated", type=_count, default=None, metavar="N",
                   help="validate on N generated maps (seeds --seed, --seed + 1, …), Example 3's set-up")
    p.add_argument("--map", default=None, metavar="FILE", help="validate on your own map (with --start, --goal)")
    p.add_argument("--start", default=None, help="with --map: start pose x,y,θ (metres, metres, degrees)")
    p.add_argument("--goal", default=None, help="with --map: goal pose x,y,θ (metres, metres, degrees)")
    p.add_argument("--mu", type=_mus, default=None,
                   help="with --map or --generated: the μ of the sweep, comma-separated (default 0,1,10,100 on "
                        "your map, 0,0.3,1,3,10,30,100,300 on generated ones)")
    p.add_argument("--success", default=None,
                   help="with --map: success table (default the shipped data/success.csv; executions steer by "
                        "ground truth)")
    p.add_argument("--jobs", type=_count, default=None, help="worker processes (default: all cores)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--localisation", choices=("laser", "gaussian", "none"), default="gaussian",
                   help="what the executed robot follows: the paper's 5 cm Gaussian error (default), the "
                        "simulated URG-04LX with Monte Carlo localisation, or the ground truth")
    p.add_argument("--pieces", action="store_true",
                   help="also check each plan piece by piece: every corner's turn and exit, and every straight stretch")
    p.set_defaults(func=_cmd_validate)


def _plan_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--map", required=True, help="map file (data/maps/*.map format) or a shipped map's name")
    p.add_argument("--start", required=True, help="start pose x,y,θ (metres, metres, degrees)")
    p.add_argument("--goal", required=True, help="goal pose x,y,θ (metres, metres, degrees)")
    p.add_argument("--mu", type=float, required=True, help="risk weight μ ≥ 0 of eq. 9")
    p.add_argument("--success", default=None,
                   help="success table (CSV, data/SUCCESS.md schema; default: the shipped data/success.csv)")
    p.add_argument("--footprint", type=_footprint, default=None,
                   help="the robot: LENGTHxWIDTH in metres (e.g. 0.5x0.4) or 'point' (default: the RDK, 0.50x0.40)")
    p.add_argument("--robot", choices=("rdk", "point"), default=None,
                   help="the RDK's 0.50 × 0.40 m footprint (default) or a point robot (see --footprint)")
    p.add_argument("--turn-rate", type=_positive, default=None,
                   help="yaw rate of turning in place [rad/s] (default: the simulated RDK's)")
    p.add_argument("--free-turns", action="store_true", help="turns in place cost nothing, as in the paper")
    p.add_argument("--turn-margin", type=_non_negative, default=0.0,
                   help="clearance [m] a turn in place keeps around its sweep (default 0: the sweep at the corner)")
    p.add_argument("--terrain-order", type=_names, default=None,
                   help="terrains smoothest first, e.g. carpet,grass,gravel: which one a segment touching "
                        "several is on (default: from the success table's data)")
    p.add_argument("--margin", type=_non_negative, default=0.0,
                   help="localisation buffer around obstacles [m] (§V-D)")
    p.add_argument("--eps", type=_float, default=3.0, help="ARA*'s first ε (default 3)")
    p.add_argument("--eps-step", type=_positive, default=0.5, help="how much each ARA* iteration lowers ε")
    p.add_argument("--time-budget", type=_positive, default=None,
                   help="seconds for the whole query, building the lattice included (ARA* stops with its best plan)")
    p.add_argument("--engine", choices=("auto", "fast", "eager"), default="auto",
                   help="the planner's engine: the compiled lazy lattice (fast), the eager reference (eager), or "
                        "auto (the default): fast, but eager on small maps until `rdkbook warmup` has built the "
                        "kernels ahead of time (eager needs no numba); the plans are the same")
    p.add_argument("--plot", default=None, help="draw the plan on its map into FILE.png (or .pdf, .svg)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_plan)


def _warmup_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--jit-only", action="store_true",
                   help="only fill numba's cache: no ahead-of-time build (which needs a C compiler)")
    p.add_argument("--force", action="store_true",
                   help="build the ahead-of-time kernels again even when a build for this source and these "
                        "library versions exists")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_warmup)


def _course_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("dir", metavar="DIR", help="folder for the copy (new or empty)")
    p.add_argument("--force", action="store_true", help="overwrite the course's files in a non-empty DIR")
    p.add_argument("--solutions", action="store_true", help="also copy the worked solutions (for teachers)")
    p.set_defaults(func=_cmd_course)


#: Every subcommand: its help and the function adding its options (in the order ``rdkbook --help`` lists them).
_SUBCOMMANDS = {
    "gaits": ("measure speed, η, turning radius and turn-in-place afresh (Table I, Fig. 3)", _gaits_options),
    "characterize": ("run the §III-D line-following trials into a trial table (Table II, Fig. 4)",
                     _characterize_options),
    "success": ("estimate P(S~(L); δ) per controller and terrain from trials (Fig. 6)", _success_options),
    "reproduce": ("regenerate every figure into figures/ and compare with the paper", _reproduce_options),
    "regenerate": ("rewrite every shipped data file in data/ from the code (about half an hour)", _regenerate_options),
    "validate": ("predicted against executed success and time: Examples 1 and 3, generated maps (--generated N) "
                 "or your own (--map FILE)", _validate_options),
    "plan": ("plan with ARA* on a map for a risk weight μ (§IV, Fig. 7)", _plan_options),
    "warmup": ("compile the planner's kernels and the batched Monte Carlo step now, once per install: into "
               "numba's cache and ahead of time, so that `rdkbook plan` neither compiles nor imports numba (a "
               "no-op once built)", _warmup_options),
    "course": ("copy the notebooks and the maps they read into DIR, a student's own copy", _course_options),
}


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The command line's parser: every subcommand with its options, or with ``command`` (a
    subcommand's name) that subcommand's options alone, the others listed with their help.

    ``main`` builds only the subcommand it is given: argparse makes a help formatter for every option
    it adds (the terminal's size and gettext's catalogue looked up each time), and adding all nine
    subcommands' options took about 7 ms of `rdkbook plan`'s process, more than its search on
    Example 1."""
    parser = _Parser(prog="rdkbook", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"rdkbook {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (summary, add_options) in _SUBCOMMANDS.items():
        p = sub.add_parser(name, help=summary)
        if command is None or command == name:
            add_options(p)
    parser.commands = sub.choices  # type: ignore[attr-defined]
    return parser


def _one_line(exc: BaseException) -> str:
    text = str(exc.args[0]) if isinstance(exc, (FileNotFoundError, KeyError)) and len(exc.args) == 1 else str(exc)
    return " ".join(text.split())


def _silence_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null so the interpreter's final flush stays quiet."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (see the module docstring)."""
    command = "rdkbook"
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["plan"] and "numpy" not in sys.modules:
        # planning calls no BLAS, and OpenBLAS's start of a thread per core is a good part of a small
        # map's whole process on a busy machine (bench_planner_scale measures it); a user's setting wins
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    try:
        parser = build_parser(_subcommand(argv))
        args, extra = parser.parse_known_args(_join_negative_values(argv))
        command = f"rdkbook {args.command}"
        if extra:  # named by the subcommand's parser, so the one line says which command refused them
            parser.commands[args.command].error(f"unrecognized arguments: {' '.join(extra)}")
        status = args.func(args)
        sys.stdout.flush()
        return status
    except KeyboardInterrupt:
        print(f"{command}: interrupted; nothing was written", file=sys.stderr)
        return 130
    except BrokenPipeError:
        _silence_stdout()
        print(f"{command}: error: the output pipe was closed before all output was written (broken pipe)",
              file=sys.stderr)
        return 2
    except (ValueError, FileNotFoundError) as exc:
        print(f"{command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except OSError as exc:
        name = exc.filename if exc.filename is not None else ""
        print(f"{command}: error: {name}: {exc.strerror or exc}", file=sys.stderr)
        return 2


def _subcommand(argv: list[str]) -> str | None:
    """The subcommand ``argv`` names, as argparse reads it (its first word that is not an option), or
    None when it names none of :data:`_SUBCOMMANDS`."""
    named = next((a for a in argv if not a.startswith("-")), None)
    return named if named in _SUBCOMMANDS else None


#: The subcommands whose process ends as soon as their output is flushed (:func:`run`).
QUICK_EXIT = ("plan",)


def run() -> None:
    """The ``rdkbook`` console script and ``python -m rdkbook``: :func:`main` on the process's
    arguments, then the process ends with its exit status.

    After a subcommand of :data:`QUICK_EXIT` the process ends without the interpreter's teardown
    (``os._exit`` once stdout and stderr are flushed): freeing every module's objects one by one took
    20–40 ms of Example 1's `rdkbook plan` process, for nothing left to do — ``plan`` has written its
    output and its picture (atomically) and starts no thread or process an exit handler would wait for."""
    status = main()
    if _subcommand(sys.argv[1:]) in QUICK_EXIT:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):  # a closed pipe: main has said so on stderr
                pass
        os._exit(status)
    sys.exit(status)


if __name__ == "__main__":
    run()
