"""The ``rdkbook`` command (also ``python -m rdkbook``).

Subcommands print human-readable tables by default and exactly one JSON object with ``--json``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

DEFAULT_TRIALS = Path(__file__).resolve().parent.parent / "data" / "trials.csv"
DEFAULT_SUCCESS = Path(__file__).resolve().parent.parent / "data" / "success.csv"


def _cmd_gaits(args: argparse.Namespace) -> int:
    from .calibration import gaits_report
    from .gait import PAPER_TABLE_I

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
    from .reproduce import format_rows, reproduce, to_json

    result = reproduce(args.out, seed=args.seed, progress=not args.json and not args.quiet, fresh=args.fresh)
    if args.json:
        print(to_json(result))
    else:
        print(format_rows(result["rows"]))
        print(f"\n{len(result['figures'])} figures written to {args.out}/:")
        for path in result["figures"]:
            print(f"  {path}")
    return 0


def _cmd_characterize(args: argparse.Namespace) -> int:
    from .trials import PAPER_TABLE_II, characterize, summarize_trials, write_trials

    terrains = tuple(args.terrains.split(",")) if args.terrains else None
    kwargs = {"terrains": terrains} if terrains else {}
    df = characterize(args.runs, seed=args.seed, jobs=args.jobs, progress=not args.json, **kwargs)
    path = write_trials(df, args.out)
    summary = summarize_trials(df)
    if args.json:
        print(json.dumps({k: summary[k] for k in ("runs", "speeds", "rms_cross_track")}, indent=2))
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
    from .success import JSON_DELTAS, estimate_success, write_success
    from .trials import read_trials

    trials = read_trials(args.trials)
    estimate = estimate_success(trials, length=args.length)
    path = write_success(estimate, args.out)
    model = estimate.model()
    if args.json:
        p = {c: {t: [round(float(v), 6) for v in model.p_length(c, t, JSON_DELTAS)] for t in model.terrains}
             for c in model.controllers}
        print(json.dumps({"length": model.length, "delta": list(JSON_DELTAS), "p": p}, indent=2))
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


def _cmd_plan(args: argparse.Namespace) -> int:
    import math

    from .lattice import POINT, RDK_FOOTPRINT, LatticeParams
    from .maps import MAP_DIR, load_map
    from .planner import plan

    path = Path(args.map)
    if not path.exists() and (MAP_DIR / f"{args.map}.map").exists():
        path = MAP_DIR / f"{args.map}.map"  # a shipped map by name, e.g. example_4x4
    with _plan_progress(enabled=not args.json) as progress:
        result = plan(load_map(path), args.start, args.goal, args.mu,
                      footprint=POINT if args.robot == "point" else RDK_FOOTPRINT,
                      params=LatticeParams(charge_turns=not args.free_turns), margin=args.margin,
                      eps=args.eps, eps_step=args.eps_step, time_budget=_time_budget(args.time_budget),
                      progress=progress)
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
        return 0
    x, y, th = result.start
    gx, gy, gth = result.goal
    print(f"plan on {path} from ({x:.3f}, {y:.3f}, {math.degrees(th):.1f}°) to ({gx:.3f}, {gy:.3f}, "
          f"{math.degrees(gth):.1f}°), μ = {result.mu:g}")
    if not result.found:
        print(f"no plan: {result.message} ({result.expansions} expansions, {result.planning_s:.3f} s)")
        return 0
    print(f"time {result.time:.2f} s, P(success) {result.p_success:.3f}, cost {result.cost:.3f}, "
          f"ε = {result.eps:g} (bound {result.bound:.3f}), {result.expansions} expansions, "
          f"{result.planning_s:.3f} s")
    print(f"{'from (x, y, θ°)':>24} {'to (x, y, θ°)':>24} {'controller':>13} {'terrain':>9} "
          f"{'δ [m]':>7} {'l [m]':>6} {'t [s]':>6} {'P':>6}")
    for seg in result.segments:
        a = f"({seg.start[0]:.3f}, {seg.start[1]:.3f}, {math.degrees(seg.start[2]):.1f})"
        b = f"({seg.end[0]:.3f}, {seg.end[1]:.3f}, {math.degrees(seg.end[2]):.1f})"
        print(f"{a:>24} {b:>24} {seg.controller:>13} {seg.terrain:>9} {seg.clearance:>7.3f} "
              f"{seg.length:>6.3f} {seg.time:>6.2f} {seg.p:>6.3f}")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from .validation import validate, validation_json

    if args.runs < 1:
        raise ValueError(f"--runs {args.runs} must be a positive number of executions per plan")
    v = validate(args.runs, fresh=args.fresh, seed=args.seed, jobs=args.jobs)
    if args.json:
        print(json.dumps(validation_json(v), indent=2))
        return 0
    print(f"Predicted against executed, {v.plans[0].runs} executions per plan; corners charged at "
          f"{v.turn_rate:.3f} rad/s beyond θ_max")
    print(f"{'example':<10} {'plan':>6} {'μ':>8} {'P planned':>9} {'executed':>8} {'95 % interval':>15} "
          f"{'t planned':>9} {'executed':>8} {'length':>7} {'rough':>6}")
    for c in v.plans:
        lo, hi = c.p_executed_ci
        flag = "  optimistic" if c.optimistic else ""
        print(f"{c.example:<10} {c.label:>6} {c.mu:>8.3g} {c.p_predicted:>9.3f} {c.p_executed:>8.3f} "
              f"{f'[{lo:.3f}, {hi:.3f}]':>15} {c.time_planned_s:>9.2f} {c.time_executed_s:>8.2f} "
              f"{c.length_m:>7.2f} {c.rough_length_m:>6.2f}{flag}")
    s = v.summary()
    print(f"mean |ΔP| {s['mean_abs_dp']:.3f} (target ≤ {s['targets']['mean_abs_dp']}), largest "
          f"{s['max_abs_dp']:.3f} (≤ {s['targets']['max_abs_dp']}); largest time error "
          f"{100 * s['max_time_error']:.1f} % (≤ {100 * s['targets']['time_rel']:.0f} %); optimistic plans: "
          f"{', '.join(s['optimistic']) or 'none'}")
    return 0


def _cmd_course(args: argparse.Namespace) -> int:
    from .course import copy_course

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
    """A context giving ``progress(stage, done, total)`` for :func:`rdkbook.planner.plan`: a tqdm bar
    on stderr for the build and one for the search, each shown only once it has run about 2 s."""

    def __init__(self, enabled: bool = True, delay: float = 2.0) -> None:
        self.enabled, self.delay, self.bars = enabled, delay, {}

    def __enter__(self):
        if not self.enabled:
            return None
        return self.update

    def update(self, stage: str, done: int, total: int | None) -> None:
        from tqdm import tqdm

        bar = self.bars.get(stage)
        if bar is None:
            desc = {"build": "building the lattice", "search": "ARA* expansions"}.get(stage, stage)
            bar = self.bars[stage] = tqdm(total=total, desc=desc, file=sys.stderr, delay=self.delay,
                                          unit="" if total else " exp", leave=False)
        bar.update(done - bar.n)

    def __exit__(self, *exc) -> None:
        for bar in self.bars.values():
            bar.close()


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="rdkbook", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("gaits", help="measure speed, η, turning radius and turn-in-place afresh (Table I, Fig. 3)")
    p.add_argument("--seed", type=int, default=0, help="base seed of the simulations (default 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_gaits)

    p = sub.add_parser("characterize", help="run the §III-D line-following trials and write data/trials.csv (Table II, Fig. 4)")
    p.add_argument("--runs", type=int, default=38, help="runs per controller and terrain (default 38)")
    p.add_argument("--terrains", default=None, help="comma-separated terrains (default: all six)")
    p.add_argument("--seed", type=int, default=0, help="base seed (default 0)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (the data do not depend on it)")
    p.add_argument("--out", default=str(DEFAULT_TRIALS), help="output CSV (default data/trials.csv)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_characterize)

    p = sub.add_parser("success", help="estimate P(S~(L); δ) per controller and terrain from trials (Fig. 6) into data/success.csv")
    p.add_argument("--trials", default=str(DEFAULT_TRIALS), help="trial table (default data/trials.csv)")
    p.add_argument("--length", type=float, default=1.0, help="characteristic length L in metres (default 1)")
    p.add_argument("--out", default=str(DEFAULT_SUCCESS), help="output CSV (default data/success.csv)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_success)

    p = sub.add_parser("reproduce", help="regenerate every figure into figures/ and compare with the paper")
    p.add_argument("--out", default="figures", help="output folder (default figures/)")
    p.add_argument("--seed", type=int, default=0, help="base seed (default 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--fresh", action="store_true",
                   help="recompute the cached Monte Carlo executions (data/executions_*.csv, a few minutes)")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("validate", help="predicted against executed success and time for Examples 1 and 3")
    p.add_argument("--runs", type=int, default=200, help="executions per plan (default 200)")
    p.add_argument("--fresh", action="store_true",
                   help="execute every plan again (nothing is written into data/)")
    p.add_argument("--seed", type=int, default=0, help="base seed (default 0)")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("plan", help="plan with ARA* on a map for a risk weight μ (§IV, Fig. 7)")
    p.add_argument("--map", required=True, help="map file (data/maps/*.map format) or a shipped map's name")
    p.add_argument("--start", required=True, help="start pose x,y,θ (metres, metres, degrees)")
    p.add_argument("--goal", required=True, help="goal pose x,y,θ (metres, metres, degrees)")
    p.add_argument("--mu", type=float, required=True, help="risk weight μ ≥ 0 of eq. 9")
    p.add_argument("--robot", choices=("rdk", "point"), default="rdk",
                   help="the RDK's 0.50 × 0.40 m footprint (default) or a point robot")
    p.add_argument("--margin", type=float, default=0.0, help="localisation buffer around obstacles [m] (§V-D)")
    p.add_argument("--free-turns", action="store_true", help="turns in place cost nothing, as in the paper")
    p.add_argument("--eps", type=float, default=3.0, help="ARA*'s first ε (default 3)")
    p.add_argument("--eps-step", type=float, default=0.5, help="how much each ARA* iteration lowers ε")
    p.add_argument("--time-budget", type=float, default=None,
                   help="seconds for the whole query, building the lattice included (ARA* stops with its best plan)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_plan)

    p = sub.add_parser("course", help="copy the notebooks and the maps they read into DIR, a student's own copy")
    p.add_argument("dir", metavar="DIR", help="folder for the copy (new or empty)")
    p.add_argument("--force", action="store_true", help="overwrite the course's files in a non-empty DIR")
    p.add_argument("--solutions", action="store_true", help="also copy the worked solutions (for teachers)")
    p.set_defaults(func=_cmd_course)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError) as exc:
        print(f"rdkbook {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
