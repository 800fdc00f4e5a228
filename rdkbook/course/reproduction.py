"""``rdkbook reproduce``: regenerate every figure into ``figures/`` and compare numbers with the paper.

Each *step* ``step(outdir, seed, fresh)`` computes what one part of the paper shows (a figure, a table), saves its figures and
returns rows ``(quantity, reproduced, paper, unit)``.  The steps grow with the course; all run from
the shipped data and fresh simulations with fixed seeds, so the output is the same every time.
"""

from __future__ import annotations

import contextvars
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

__all__ = ["Row", "STEPS", "reproduce", "format_rows"]


@dataclass(frozen=True)
class Row:
    """One reproduced number beside the paper's (``paper`` is ``None`` where the paper gives none)."""

    quantity: str
    reproduced: float
    paper: float | None
    unit: str

    def as_dict(self) -> dict:
        return {"quantity": self.quantity, "reproduced": self.reproduced, "paper": self.paper, "unit": self.unit}


#: The μ sweeps one :func:`reproduce` run has planned, by :func:`_sweep_key` (None outside a run).
_SWEEPS: contextvars.ContextVar[dict | None] = contextvars.ContextVar("rdkbook_reproduce_sweeps", default=None)


def _sweep_key(example, model: str) -> str:
    """The value of everything a μ sweep of ``example`` with ``model`` (a kind of
    :data:`rdkbook.planning.examples.MODELS`) reads, as a hash: both maps' grids, terrains and
    resolution, start, goal, footprint, lattice parameters, margin and success table, and the kind."""
    h = hashlib.sha256()
    for m in (example.map, example.world):
        h.update(np.ascontiguousarray(m.obstacle).tobytes())
        h.update(np.ascontiguousarray(m.terrain).tobytes())
        h.update(repr((tuple(m.terrains), float(m.resolution), m.shape)).encode())
    h.update(repr((example.start, example.goal, example.footprint, example.params, example.margin,
                   example.success_table, model)).encode())
    return h.hexdigest()


def _sweep(example, model: str = "measured"):
    """:func:`rdkbook.execution.results.example_plans` of ``example`` planned with ``model``.

    Within one :func:`reproduce` run a sweep is planned once and shared by the steps that show it
    (Fig. 7 and the story plan Example 1 with the paper's model, Fig. 9 and the story Example 3):
    keyed by the example's value (:func:`_sweep_key`), and the success tables it plans with are
    shipped data that no step writes.  Outside a run it is planned every time."""
    from ..execution.results import example_plans

    memo = _SWEEPS.get()
    key = _sweep_key(example, model) if memo is not None else None
    if memo is not None and key in memo:
        return memo[key]
    plans = example_plans(example, planner=example.planner(model=model))
    if memo is not None:
        memo[key] = plans
    return plans


def _figure(fig, outdir: Path, name: str) -> Path:
    path = outdir / name
    fig.savefig(path, dpi=120, bbox_inches="tight", metadata={"Software": None})
    return path


def step_structure(outdir: Path, seed: int, fresh: bool = False) -> tuple[list[Row], list[Path]]:
    """Fig. 1: the hierarchical planning and control structure."""
    import matplotlib.pyplot as plt

    from ..plots import plot_control_structure

    fig, ax = plt.subplots(figsize=(7, 5))
    plot_control_structure(ax)
    path = _figure(fig, outdir, "fig1_control_structure.png")
    plt.close(fig)
    return [], [path]


def step_gaits(outdir: Path, seed: int, fresh: bool = False) -> tuple[list[Row], list[Path]]:
    """Fig. 2, Fig. 3 (left), Table I and the rocky speeds of Table II from fresh simulations."""
    import matplotlib.pyplot as plt

    from ..plots import plot_achievable_motion, plot_leg_angles, plot_leg_trajectory
    from ..robot.calibration import gaits_report, sweep_gait_sets
    from ..robot.gait import PAPER_TABLE_I, SLOW

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [2, 1]})
    plot_leg_angles(a1, SLOW)
    plot_leg_trajectory(a2, SLOW)
    paths = [_figure(fig, outdir, "fig2_gait.png")]
    plt.close(fig)

    sweep = sweep_gait_sets(seed=seed)
    report = gaits_report(seed=seed)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    plot_achievable_motion(ax, sweep, turn_in_place=report["turn_in_place"]["yaw_rate"])
    paths.append(_figure(fig, outdir, "fig3_left_achievable_motion.png"))
    plt.close(fig)

    paper_rocky = {"slow": 0.356, "fast": 0.591}
    rows = []
    for gait in ("slow", "fast"):
        r = report[gait]
        rows += [
            Row(f"Table I  {gait} speed v (carpet)", r["speed"], PAPER_TABLE_I[gait]["speed"], "m/s"),
            Row(f"Table I  {gait} turning gain η", r["eta"], PAPER_TABLE_I[gait]["eta"], "rad/s per s"),
            Row(f"Table II {gait} gait on rocky, open loop", r["speed_rocky"], paper_rocky[gait], "m/s"),
            Row(f"Fig. 3   {gait} smallest turning radius", r["min_turn_radius"], 1.0, "m"),
        ]
    rows.append(Row("Fig. 3   smallest radius over the whole sweep",
                    min(m.turn_radius for m in sweep if m.speed > 0), 1.0, "m"))
    tip = report["turn_in_place"]
    rows += [
        Row("turn in place yaw rate", tip["yaw_rate"], None, "rad/s"),
        Row("turn in place centre drift per turn", tip["drift_per_turn"], None, "m"),
    ]
    return rows, paths


def step_tracking(outdir: Path, seed: int, fresh: bool = False) -> tuple[list[Row], list[Path]]:
    """Fig. 3 (right), Fig. 4 and Table II from the shipped trial table ``data/trials.csv``."""
    import matplotlib.pyplot as plt

    from ..plots import plot_line_following_geometry, plot_runs
    from ..risk.trials import PAPER_TABLE_II, offset_trial, read_trials, representative_runs, summarize_trials
    from ..robot.controller import Segment

    step = offset_trial("slow", offset=0.25, heading=0.2, length=3.0, seed=seed)
    pose = tuple(step.iloc[30][["x_m", "y_m", "theta_rad"]])
    fig, ax = plt.subplots(figsize=(7, 3.5))
    plot_line_following_geometry(ax, Segment((0.0, 0.0), (3.0, 0.0)), pose)
    paths = [_figure(fig, outdir, "fig3_right_line_following.png")]
    plt.close(fig)

    trials = read_trials()
    fig, axes = plt.subplots(2, 2, figsize=(12, 5.5), sharex=True)
    for ax, (c, t) in zip(axes.flat, [("slow", "carpet"), ("slow", "rocky"), ("fast", "carpet"), ("fast", "rocky")]):
        plot_runs(ax, trials, c, t, representative_runs(trials, c, t, 10))
        ax.set_ylim(-0.4, 0.4)
        ax.set_title(f"{c}/{t}: κ = {1 if c == 'slow' else 2}, ρ = {1 if t == 'carpet' else 2}")
    fig.suptitle("Fig. 4  Ten representative trajectories (runs at the 5th, 15th, …, 95th percentile of RMS error)")
    fig.tight_layout()
    paths.append(_figure(fig, outdir, "fig4_representative_runs.png"))
    plt.close(fig)

    summary = summarize_trials(trials)
    rows = []
    for c in ("slow", "fast"):
        for t in ("carpet", "rocky"):
            rows.append(Row(f"Table II {c} controller on {t}", summary["speeds"][c][t], PAPER_TABLE_II[c][t], "m/s"))
    for c in ("slow", "fast"):
        for t in ("carpet", "rocky"):
            rows.append(Row(f"Fig. 4   RMS cross-track, {c}/{t}", summary["rms_cross_track"][c][t], None, "m"))
    return rows, paths


def step_success(outdir: Path, seed: int, fresh: bool = False) -> tuple[list[Row], list[Path]]:
    """Figs. 5 and 6, the cost against clearance and the checks of eqs. 5–8, from ``data/trials.csv``."""
    import matplotlib.pyplot as plt

    from ..plots import plot_chain_check, plot_corridor, plot_cost_vs_clearance, plot_length_check, plot_success_curve
    from ..risk.approximations import chain_check, length_scaling_check
    from ..risk.corridor import corridor_example
    from ..risk.success import controller_crossover, estimate_success
    from ..risk.trials import read_trials

    paths = []
    fig, ax = plt.subplots(figsize=(8, 5))
    plot_corridor(ax, corridor_example(seed))
    paths.append(_figure(fig, outdir, "fig5_corridor.png"))
    plt.close(fig)

    trials = read_trials()
    estimate = estimate_success(trials)
    model = estimate.model()
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    combos = [("slow", "carpet"), ("slow", "rocky"), ("fast", "carpet"), ("fast", "rocky")]
    for ax, (c, t) in zip(axes.flat, combos):
        plot_success_curve(ax, estimate, c, t)
    fig.suptitle("Fig. 6  P(S̃(1 m)) against δ")
    fig.tight_layout()
    paths.append(_figure(fig, outdir, "fig6_success_probability.png"))
    plt.close(fig)

    mu = 5.0
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, terrain in zip(axes, ("carpet", "rocky")):
        plot_cost_vs_clearance(ax, model, mu, terrain)
    fig.tight_layout()
    paths.append(_figure(fig, outdir, "cost_against_clearance.png"))
    plt.close(fig)

    lengths = length_scaling_check(trials)
    chain = chain_check(trials, seed=seed)
    def worst(df, a, b):  # the controller/terrain with the largest |a − b|: the one the table's row quotes
        return df.assign(d=(df[a] - df[b]).abs()).groupby(["controller", "terrain"])["d"].max().idxmax()

    def two(first, second, fallback=("fast", "rocky")):
        return (first, second) if second != first else (first, fallback if fallback != first else ("slow", "rocky"))

    enough = lengths["n"] >= 20
    top = two(worst(lengths[enough & (lengths["length_m"] == 0.5)], "p_direct", "p_scaled"),
              worst(lengths[enough & (lengths["length_m"] == 2.0)], "p_direct", "p_scaled"))
    bottom = two(worst(chain, "p_direct", "p_pooled"), ("fast", "rocky"))
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for ax, (c, t) in zip(axes[0], top):
        plot_length_check(ax, lengths, c, t)
    for ax, (c, t) in zip(axes[1], bottom):
        plot_chain_check(ax, chain, c, t)
    fig.suptitle("eqs. 5–8 checked where they are worst (the reproduced table's maxima) and on fast/rocky")
    fig.tight_layout()
    paths.append(_figure(fig, outdir, "approximation_checks.png"))
    plt.close(fig)

    rows = []
    for c, t in combos:
        rows.append(Row(f"Fig. 6   P(S~(1 m); δ = 10 cm), {c}/{t}", float(model.p_length(c, t, 0.10)), None, "—"))
    for t in ("carpet", "rocky"):
        cross = controller_crossover(model, mu, t)
        rows.append(Row(f"eq. 9    slow beats fast below δ (μ = {mu:g}, {t})", float(cross or 0.0), None, "m"))
    for length in (0.5, 2.0):
        g = lengths[(lengths["length_m"] == length) & (lengths["n"] >= 20)]
        rows.append(Row(f"eq. 8    max |direct − scaled|, l = {length:g} m", float((g["p_direct"] - g["p_scaled"]).abs().max()),
                        None, "—"))
    rows.append(Row("eq. 7    max |direct − pooled product|, 2 m runs", float((chain["p_direct"] - chain["p_pooled"]).abs().max()),
                    None, "—"))
    return rows, paths


def _plans_grid(example_plans, title: str, outdir: Path, name: str, turning: bool = False) -> Path:
    import math

    import matplotlib.pyplot as plt

    from ..planning.examples import turning_time
    from ..plots import plot_plans_panel

    n = len(example_plans.plans)
    cols = 3
    rows = math.ceil(n / cols)
    world = example_plans.example.world
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 4.2 * rows * world.height / world.width + 0.4))
    for k, ax in enumerate(axes.flat):
        if k >= n:
            ax.set_axis_off()
            continue
        plan = example_plans.plans[k]
        plot_plans_panel(ax, world, [plan], numbers=[k + 1], legend=(k == 0), lw=1.6,
                         turning=[turning_time(plan)] if turning else None)
        ax.set_title(ax.get_title() + f"\nμ = {example_plans.mus[k]:.3g}", fontsize=9)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = _figure(fig, outdir, name)
    plt.close(fig)
    return path


def step_example_1(outdir: Path, seed: int, fresh: bool = False) -> tuple[list[Row], list[Path]]:
    """Fig. 7: the distinct plans of Example 1's μ sweep with the paper's model (§V-B), each with its
    planned and executed success and time (200 executions per plan, cached; ``fresh`` recomputes and
    rewrites them).  The figure shows the paper's five plans (:func:`rdkbook.course.story.fig7_indices`)
    and names the others; each paper value is paired with its own plan."""
    import matplotlib.pyplot as plt

    from ..execution.results import execution_study, study_summary
    from ..planning.examples import example_1, turning_time
    from ..plots import plot_plans_panel
    from .story import STORY_MODEL, fig7_indices

    ex = example_1()
    plans = _sweep(ex, STORY_MODEL)
    chosen = fig7_indices(plans)
    fig, axes = plt.subplots(2, 3, figsize=(12.6, 9.4))
    for ax, (paper, i) in zip(axes.flat, chosen.items()):
        plan = plans.plans[i]
        plot_plans_panel(ax, ex.world, [plan], numbers=[i + 1], legend=(paper == 1), lw=1.6,
                         turning=[turning_time(plan)])
        ax.set_title(f"the paper's ({paper}): " + ax.get_title() + f"\nμ = {plans.mus[i]:.3g}", fontsize=9)
    for ax in list(axes.flat)[len(chosen):]:
        ax.set_axis_off()
    others = [f"({i + 1})" for i in range(len(plans.plans)) if i not in chosen.values()]
    axes.flat[-1].text(0.0, 0.5, ("the sweep's other plans, " + ", ".join(others) + ", lie between these\n"
                                  "in time and P (same openings, other clearances)") if others else
                       "the sweep finds no other plans", transform=axes.flat[-1].transAxes, fontsize=9, va="center")
    fig.suptitle("Fig. 7  Example 1: planned trajectories from fastest (1) to safest (5); "
                 "black obstacles, white carpet, yellow rocky, red fast, blue slow", fontsize=10)
    fig.tight_layout()
    paths = [_figure(fig, outdir, "fig7_example_1_plans.png")]
    plt.close(fig)
    summary = study_summary(execution_study(plans, runs=200, seed=seed, fresh=fresh, write=fresh))
    # the paper gives two of Fig. 7's probabilities: (4) "around 75 percent" and (5) "100 percent"
    paper_p = {4: 0.75, 5: 1.0}
    paper_of = {i: paper for paper, i in chosen.items()}
    rows = [Row("Fig. 7   number of distinct plans (μ sweep, the paper's model)", float(len(plans.plans)), 5.0, "—")]
    for i, (mu, p) in enumerate(zip(plans.mus, plans.plans)):
        r = summary.loc[i + 1]
        name = f"plan ({i + 1})" + (f" = the paper's ({paper_of[i]})" if i in paper_of else "")
        rows.append(Row(f"Fig. 7   {name} P(success), from μ = {mu:.3g}", p.p_success,
                        paper_p.get(paper_of.get(i)), "—"))
        rows.append(Row(f"Fig. 7   {name} executed success ({int(r['runs'])} runs)", r["success_rate"],
                        paper_p.get(paper_of.get(i)), "—"))
        rows.append(Row(f"Fig. 7   {name} planned time", p.time, None, "s"))
        rows.append(Row(f"Fig. 7   {name} executed time", r["executed_time_s"], None, "s"))
    return rows, paths


def step_example_2(outdir: Path, seed: int, fresh: bool = False) -> tuple[list[Row], list[Path]]:
    """Fig. 8: many trajectories of Example 2 (§V-C) and their P against time."""
    import matplotlib.pyplot as plt

    from ..execution.results import example_plans
    from ..planning.examples import example_2
    from ..plots import plot_plans_panel, plot_time_probability

    plans = example_plans(example_2())
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 5.8), gridspec_kw={"width_ratios": [1.5, 1]})
    plot_plans_panel(a1, plans.example.world, list(plans.plans), lw=1.4, legend="below",
                     title="Example 2: plans (1)–({}) of a μ sweep\n(white easy, yellow tough, green tougher, cyan toughest)"
                     .format(len(plans.plans)))
    plot_time_probability(a2, list(plans.plans), time=lambda p: p.time, xlabel="planned time [s] (corners included)")
    a2.set_title("P(success) against time")
    fig.suptitle("Fig. 8  Multiple trajectories for a complex scenario with four terrain types")
    fig.tight_layout()
    path = _figure(fig, outdir, "fig8_example_2.png")
    plt.close(fig)
    rows = [Row("Fig. 8   number of distinct plans (μ sweep)", float(len(plans.plans)), None, "—")]
    for i, p in enumerate(plans.plans):
        rows.append(Row(f"Fig. 8   plan ({i + 1}) P(success)", p.p_success, None, "—"))
    return rows, [path]


def step_example_3(outdir: Path, seed: int, fresh: bool = False) -> tuple[list[Row], list[Path]]:
    """Fig. 9: Example 3's high/medium/low-risk plans, executed on the simulator (§V-D); and the
    calibration and Pareto figures (beyond the paper)."""
    import matplotlib.pyplot as plt

    from ..execution.execute import execute_plan
    from ..execution.results import execution_study, risk_levels, study_summary
    from ..planning.examples import example_1, example_3
    from ..plots import plot_calibration, plot_executions, plot_pareto, plot_plans_panel

    from .story import STORY_MODEL

    ex = example_3()
    plans = _sweep(ex, STORY_MODEL)
    levels = risk_levels(plans)
    chosen = [levels["high"], levels["medium"], levels["low"]]
    summary = study_summary(execution_study(plans, runs=200, seed=seed, fresh=fresh, write=fresh))
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.4))
    for k, (ax, idx) in enumerate(zip(axes.flat, chosen)):
        risk = ("high", "medium", "low")[k]
        plot_plans_panel(ax, ex.world, [plans.plans[idx]], numbers=[k + 1], legend=(k == 0))
        ax.set_title(f"({k + 1}) {risk} risk: " + ax.get_title()[4:], fontsize=9)
    executed = [[execute_plan(plans.plans[idx], ex.world, seed=seed + 1000 * idx, run=r,
                              localisation_sigma=ex.localisation_sigma) for r in range(3)] for idx in chosen]
    plot_executions(axes[1, 1], ex.world, [[e.trajectory for e in runs] for runs in executed],
                    labels=["(1) high risk", "(2) medium risk", "(3) low risk"],
                    collided=[[e.collided for e in runs] for runs in executed])
    axes[1, 1].set_title("(4) executed: 3 runs of each plan (5 cm localisation error)", fontsize=9)
    fig.suptitle("Fig. 9  Example 3: planned trajectories from high (1) to low risk (3) and their execution")
    fig.tight_layout()
    paths = [_figure(fig, outdir, "fig9_example_3.png")]
    plt.close(fig)
    from .gallery import write_example_3_gif

    paths.append(write_example_3_gif(outdir, seed))

    ex1 = _sweep(example_1())
    summary1 = study_summary(execution_study(ex1, runs=200, seed=seed))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 5))
    plot_calibration(a1, summary1, label="Example 1 (ground truth pose)", color="tab:blue")
    plot_calibration(a1, summary, label="Example 3 (5 cm laser localisation)", color="tab:red")
    a1.legend(fontsize=9, loc="upper left")
    a1.set_title("Predicted against executed (200 runs per plan, 95 % intervals)")
    plot_pareto(a2, ex1.sweep, list(ex1.plans), label="Example 1", color="tab:blue")
    plot_pareto(a2, plans.sweep, list(plans.plans), label="Example 3", color="tab:red")
    a2.legend(fontsize=9, loc="lower right")
    a2.set_title("Time–safety fronts of the μ sweeps")
    fig.tight_layout()
    paths.append(_figure(fig, outdir, "calibration_and_pareto.png"))
    plt.close(fig)

    paper_time = {"high": 28.0, "medium": 30.5, "low": 33.0}
    rows = []
    for risk, idx in zip(("high", "medium", "low"), chosen):
        r = summary.loc[idx + 1]
        rows += [
            Row(f"Fig. 9   {risk} risk: planned P(success)", r["predicted_p"], None, "—"),
            Row(f"Fig. 9   {risk} risk: executed success rate ({int(r['runs'])} runs)", r["success_rate"],
                1.0 if risk == "low" else None, "—"),
            Row(f"Fig. 9   {risk} risk: planned time", r["predicted_time_s"], None, "s"),
            Row(f"Fig. 9   {risk} risk: executed time", r["executed_time_s"], paper_time[risk], "s"),
        ]
    high = summary.loc[chosen[0] + 1, "executed_time_s"]
    for risk, idx in zip(("medium", "low"), chosen[1:]):
        rows.append(Row(f"Fig. 9   {risk}/high executed time", summary.loc[idx + 1, "executed_time_s"] / high,
                        paper_time[risk] / paper_time["high"], "—"))
    both = [(summary1, "Example 1"), (summary.loc[[i + 1 for i in chosen]], "Example 3")]
    dp = np.concatenate([(s["predicted_p"] - s["success_rate"]).to_numpy() for s, _ in both])
    dt = np.concatenate([((s["predicted_time_s"] - s["executed_time_s"]) / s["executed_time_s"]).to_numpy() for s, _ in both])
    rows.append(Row("eq. 7    Examples 1+3: mean |P(predicted) − P(executed)|", float(np.abs(dp).mean()), None, "—"))
    rows.append(Row("eq. 7    Examples 1+3: largest |P(predicted) − P(executed)|", float(np.abs(dp).max()), None, "—"))
    rows.append(Row("eq. 9    Examples 1+3: largest |t(planned) − t(executed)| / t", float(np.nanmax(np.abs(dt))), None, "—"))
    return rows, paths


def step_sensitivity(outdir: Path, seed: int, fresh: bool = False) -> tuple[list[Row], list[Path]]:
    """How Example 1's plans and their calibration change with the turn-in-place rate
    (:func:`rdkbook.execution.sensitivity.turn_rate_study`; cached, ``fresh`` recomputes and rewrites it)."""
    from ..execution.sensitivity import turn_rate_study

    table = turn_rate_study(runs=100, seed=seed, fresh=fresh, write=fresh)
    rows = []
    for rate, g in table.groupby("rate"):
        dp = (g["p_predicted"] - g["p_executed"]).abs()
        dt = ((g["time_planned_s"] - g["time_executed_s"]) / g["time_executed_s"]).abs()
        rows += [Row(f"turn rate {rate:g} rad/s: measured ω", float(g["turn_rate"].iloc[0]), None, "rad/s"),
                 Row(f"turn rate {rate:g} rad/s: Example 1 distinct plans", float(len(g)), None, "—"),
                 Row(f"turn rate {rate:g} rad/s: mean |P(predicted) − P(executed)|", float(dp.mean()), None, "—"),
                 Row(f"turn rate {rate:g} rad/s: largest |Δt| / t", float(dt.max()), None, "—"),
                 Row(f"turn rate {rate:g} rad/s: safest plan's planned time", float(g["time_planned_s"].iloc[-1]), None, "s")]
    return rows, []


def step_generalisation(outdir: Path, seed: int, fresh: bool = False) -> tuple[list[Row], list[Path]]:
    """The promises on the test set of generated maps (beyond the paper), the paper's model and the
    measured one (:func:`rdkbook.execution.generalisation.validate_maps`; cached executions, live plans),
    and the calibration figure of both."""
    import matplotlib.pyplot as plt

    from ..execution.generalisation import TEST_SEEDS, generated_example, validate_maps
    from ..plots import plot_calibration

    test = [generated_example(s) for s in TEST_SEEDS]
    rows, checked = [], {}
    for model in ("paper", "measured"):
        v = validate_maps(test, model=model, seeds=TEST_SEEDS, seed=seed, fresh=fresh, write=fresh, pieces=False)
        checked[model] = v
        s = v.summary()
        rows += [Row(f"test set, {model} model: plans executed", float(s["plans_checked"]), None, "—"),
                 Row(f"test set, {model} model: mean |P(predicted) − P(executed)|", float(s["mean_abs_dp"]), None, "—"),
                 Row(f"test set, {model} model: largest |P(predicted) − P(executed)|", float(s["max_abs_dp"]), None, "—"),
                 Row(f"test set, {model} model: plans optimistic beyond their interval", float(len(s["optimistic"])),
                     None, "—"),
                 Row(f"test set, {model} model: mean Spearman(predicted, executed)", float(s["spearman_mean"]), None, "—")]
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.5))
    for ax, (model, v) in zip(axes, checked.items()):
        plot_calibration(ax, v.frame(), label=model)
        ax.set_title(f"{model} model on the {len(TEST_SEEDS)} test maps", fontsize=10)
    fig.tight_layout()
    path = _figure(fig, outdir, "generalisation_test_set.png")
    plt.close(fig)
    return rows, [path]


STEPS: list[tuple[str, Callable[[Path, int, bool], tuple[list[Row], list[Path]]]]] = [
    ("Fig. 1 control structure", step_structure),
    ("Figs. 2-3, Tables I-II gaits", step_gaits),
    ("Figs. 3-4, Table II tracking", step_tracking),
    ("Figs. 5-6, eqs. 5-9 success", step_success),
    ("Fig. 7 example 1", step_example_1),
    ("Fig. 8 example 2", step_example_2),
    ("Fig. 9 example 3, executions", step_example_3),
    ("turn-rate sensitivity", step_sensitivity),
    ("generated maps: the test set", step_generalisation),
]


def reproduce(outdir: str | Path = "figures", seed: int = 0, progress: bool = True, fresh: bool = False) -> dict:
    """Run every step; return ``{"rows": [...], "figures": [...], "story": {...}}`` (the paper's story,
    :func:`rdkbook.course.story.paper_story`).

    Parameters
    ----------
    outdir : path
        Where the figures go (created if missing).
    seed : int
        Base seed of every simulation.
    progress : bool
        Show a progress bar on stderr.
    fresh : bool
        Recompute the cached Monte Carlo studies (``data/executions_*.csv``) instead of reading them.
    """
    import matplotlib

    matplotlib.use("Agg")
    from tqdm.auto import tqdm

    from ..planning.examples import example_1, example_3
    from .story import STORY_MODEL, paper_story

    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    rows: list[Row] = []
    figures: list[Path] = []
    token = _SWEEPS.set({})  # the steps share the sweeps they plan alike (:func:`_sweep`), in this run only
    try:
        for name, step in tqdm(STEPS, desc="reproduce", disable=not progress, unit="step"):
            r, f = step(out, seed, fresh)
            rows += r
            figures += f
        story = paper_story(seed, fig7=_sweep(example_1(), STORY_MODEL), fig9=_sweep(example_3(), STORY_MODEL))
    finally:
        _SWEEPS.reset(token)
    return {"rows": [r.as_dict() for r in rows], "figures": [str(p) for p in figures], "story": story}


def format_rows(rows: list[dict]) -> str:
    """A plain-text table of reproduced numbers beside the paper's."""
    width = max(len(r["quantity"]) for r in rows) if rows else 10
    lines = [f"{'quantity':<{width}}  {'reproduced':>10}  {'paper':>8}  unit", "-" * (width + 32)]
    for r in rows:
        paper = "—" if r["paper"] is None else f"{r['paper']:.3g}"
        lines.append(f"{r['quantity']:<{width}}  {r['reproduced']:>10.3f}  {paper:>8}  {r['unit']}")
    return "\n".join(lines)


def to_json(result: dict) -> str:
    return json.dumps(result, indent=2)
