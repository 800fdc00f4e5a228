"""From trials to probabilities and costs (paper §IV-B/C, eqs. 5–9, Fig. 6)."""

import hashlib
import json
import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rdkbook.risk.approximations import chain_check, length_scaling_check
from rdkbook.cli import main
from rdkbook.risk.corridor import corridor_example, point_polygon_distance
from rdkbook.risk.success import (
    DEFAULT_SUCCESS_PATH,
    JSON_DELTAS,
    SuccessModel,
    clopper_pearson,
    controller_crossover,
    cut_sections,
    estimate_success,
    fit_success_curve,
    isotonic_increasing,
    raw_success,
    read_success,
    segment_costs,
    trajectory_success,
    write_success,
)
from rdkbook.risk.trials import COLUMNS, read_trials


def synthetic_trials(profiles, controller="slow", terrain="carpet", step=0.1):
    """A trial table whose runs have hand-chosen |e| profiles at along = 0, step, 2 step, …"""
    rows = []
    for run, errors in enumerate(profiles):
        for i, e in enumerate(errors):
            rows.append({"run": run, "controller": controller, "terrain": terrain, "time_s": 0.25 * i,
                         "x_m": i * step, "y_m": e, "theta_rad": 0.0, "along_m": i * step,
                         "cross_track_m": e, "heading_error_rad": 0.0})
    return pd.DataFrame(rows, columns=list(COLUMNS))


# three runs of 2 m sampled every 0.5 m (5 samples): sections [0, 1] and [1, 2]
PROFILES = [
    [0.0, 0.01, 0.02, 0.03, 0.01],   # section 1: start 0, max .02; section 2: start .02, max .03
    [0.0, 0.05, 0.01, 0.0, 0.0],     # section 1: start 0, max .05; section 2: start .01, max .01
    [0.0, -0.02, -0.08, -0.2, 0.0],  # section 1: start 0, max .08; section 2: start .08, max .2
]


def test_sections_by_hand():
    sections = cut_sections(synthetic_trials(PROFILES, step=0.5), 1.0)
    assert len(sections.run) == 6
    order = np.lexsort((sections.index, sections.run))
    assert np.allclose(sections.start_error[order], [0, 0.02, 0, 0.01, 0, 0.08])
    assert np.allclose(sections.max_error[order], [0.02, 0.03, 0.05, 0.01, 0.08, 0.2])


def test_raw_success_by_hand():
    sections = cut_sections(synthetic_trials(PROFILES, step=0.5), 1.0)
    n_start, n_stay = raw_success(sections, "slow", "carpet", [0.015, 0.025, 0.06, 0.1, 0.3])
    # δ = 0.015: starts {0,0,0,.01} = 4; stays (max < δ): {.01} = 1
    # δ = 0.025: starts 5 (adds .02); stays {.02, .01} = 2
    # δ = 0.06: starts 5; stays {.02,.03,.05,.01} = 4
    # δ = 0.1: starts 6; stays 5 (all but .2); δ = 0.3: 6 and 6
    assert n_start.tolist() == [4, 5, 5, 6, 6]
    assert n_stay.tolist() == [1, 2, 4, 5, 6]


def test_estimate_has_counts_intervals_and_speeds():
    est = estimate_success(synthetic_trials(PROFILES, step=0.5), delta=[0.015, 0.025, 0.06, 0.1, 0.3])
    c = est.curve("slow", "carpet")
    assert c["p_raw"].round(4).tolist() == [0.25, 0.4, 0.8, round(5 / 6, 4), 1.0]
    assert (c["p_low"] <= c["p_raw"]).all() and (c["p_raw"] <= c["p_high"]).all()
    assert c["speed_m_s"].iloc[0] == pytest.approx(0.5 / 0.25)  # 0.5 m per 0.25 s (Table II speed)


def test_clopper_pearson_matches_scipy_binomtest():
    from scipy.stats import binomtest

    for k, n in [(0, 10), (3, 10), (10, 10), (41, 63)]:
        lo, hi = clopper_pearson(k, n)
        ci = binomtest(k, n).proportion_ci(0.95, method="exact")
        assert float(lo) == pytest.approx(ci.low, abs=1e-9) and float(hi) == pytest.approx(ci.high, abs=1e-9)
    assert clopper_pearson(0, 0) == (0.0, 1.0)


def test_model_below_the_smallest_success_is_linear_not_zero():
    delta = np.array([0.01, 0.02, 0.03, 0.04])
    p = fit_success_curve(delta, n_start=[3, 5, 8, 8], n_stay=[0, 0, 4, 8])
    assert p.tolist() == pytest.approx([0.5 / 3, 1.0 / 3, 0.5, 1.0])
    model = SuccessModel(1.0, delta, {("slow", "carpet"): p}, {("slow", "carpet"): 0.4})
    assert np.all(np.isfinite(model.log_p("slow", "carpet", [0.001, 0.005], [1.0, 1.0])))
    assert model.log_p("slow", "carpet", [0.0, -0.1], [1.0, 1.0]).tolist() == [-math.inf, -math.inf]


def test_fit_needs_some_success():
    with pytest.raises(ValueError, match="no section stayed"):
        fit_success_curve([0.01, 0.02], [2, 3], [0, 0])


counts = st.lists(st.tuples(st.integers(0, 40), st.integers(0, 40)), min_size=2, max_size=30)


@settings(max_examples=60, deadline=None)
@given(counts)
def test_fitted_model_is_monotone_and_a_probability(pairs):
    n_start = np.array([max(a, b) for a, b in pairs])
    n_stay = np.minimum([min(a, b) for a, b in pairs], n_start)
    n_stay = np.maximum.accumulate(n_stay)
    n_start = np.maximum(np.maximum.accumulate(n_start), n_stay)
    if n_stay.max() == 0:
        n_stay[-1] = n_start[-1] = 1
    delta = np.linspace(0.01, 0.3, len(pairs))
    p = fit_success_curve(delta, n_start, n_stay)
    assert np.all(np.diff(p) >= -1e-12)
    assert p.min() >= 0 and p.max() <= 1
    assert p[0] > 0  # never a silent log(0) for δ > 0


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0, 1), min_size=1, max_size=40), st.lists(st.floats(0.1, 10), min_size=40, max_size=40))
def test_isotonic_is_non_decreasing_and_keeps_the_weighted_mean(y, w):
    w = np.array(w[: len(y)])
    fit = isotonic_increasing(y, w)
    assert np.all(np.diff(fit) >= -1e-12)
    assert np.dot(fit, w) == pytest.approx(np.dot(y, w), rel=1e-9, abs=1e-9)


def _model():
    return SuccessModel.synthetic(
        {("slow", "carpet"): 0.03, ("fast", "carpet"): 0.08, ("slow", "rocky"): 0.06, ("fast", "rocky"): 0.15},
        {("slow", "carpet"): 0.39, ("fast", "carpet"): 0.62, ("slow", "rocky"): 0.356, ("fast", "rocky"): 0.591},
    )


@settings(max_examples=80, deadline=None)
@given(st.floats(0.001, 0.6), st.floats(0.01, 5.0), st.floats(0.01, 5.0))
def test_eq8_exact_at_L_and_multiplicative_in_length(delta, l1, l2):
    m = _model()
    p_L = m.p_length("fast", "rocky", delta)
    assert math.exp(float(m.log_p("fast", "rocky", delta, m.length))) == pytest.approx(float(p_L), rel=1e-12)
    joint = m.log_p("fast", "rocky", delta, l1 + l2)
    assert float(joint) == pytest.approx(float(m.log_p("fast", "rocky", delta, l1) + m.log_p("fast", "rocky", delta, l2)), rel=1e-9, abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.0, 0.6), st.floats(0.0, 0.6))
def test_model_monotone_in_delta(a, b):
    m = _model()
    lo, hi = sorted((a, b))
    assert float(m.p_length("slow", "rocky", lo)) <= float(m.p_length("slow", "rocky", hi)) + 1e-15


def test_segment_costs_by_hand_and_controller_choice_flips_at_crossover():
    m = _model()
    mu, length, terrain = 4.0, 1.0, "rocky"
    cross = controller_crossover(m, mu, terrain, length)
    assert cross is not None and 0.02 < cross < 0.5
    below, above = cross - 0.01, cross + 0.01
    costs = segment_costs(m, mu, np.array([length, length]), np.array([1, 1]), np.array([below, above]))
    names = [m.controllers[i] for i in costs.controller]
    assert names == ["slow", "fast"]
    j_slow = length / 0.356 - mu * float(m.log_p("slow", "rocky", below, length))
    assert costs.cost[0] == pytest.approx(j_slow)
    assert costs.time[1] == pytest.approx(length / 0.591)


def test_mu_zero_is_minimum_time_and_mu_validated():
    m = _model()
    c = segment_costs(m, 0.0, np.array([1.0]), np.array([0]), np.array([0.01]))
    assert m.controllers[c.controller[0]] == "fast" and c.cost[0] == pytest.approx(1 / 0.62)
    for bad in (-1.0, float("nan"), "many"):
        with pytest.raises(ValueError, match="μ"):
            segment_costs(m, bad, np.array([1.0]), np.array([0]), np.array([0.1]))


def test_trajectory_success_in_log_space():
    log_p, p = trajectory_success([math.log(0.9), math.log(0.5), 0.0])
    assert p == pytest.approx(0.45) and log_p == pytest.approx(math.log(0.45))
    assert trajectory_success([-800.0, -800.0])[1] == 0.0


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda t: estimate_success(t.drop(columns=["along_m"])), "missing column"),
        (lambda t: estimate_success(t.iloc[0:0]), "no rows"),
        (lambda t: estimate_success(t, length=5.0), "shorter than L"),
        (lambda t: estimate_success(t, length=0.0), "L=0.0"),
        (lambda t: estimate_success(t, length=-1.0), "positive"),
        (lambda t: estimate_success(t, delta=[0.01, float("nan")]), "NaN"),
    ],
)
def test_bad_inputs_name_the_problem(call, message):
    with pytest.raises(ValueError, match=message):
        call(synthetic_trials(PROFILES, step=0.5))


def test_shipped_success_table_is_the_one_the_trials_give(tmp_path, shipped_estimate):
    shipped = read_success(DEFAULT_SUCCESS_PATH)
    fresh = shipped_estimate
    path = write_success(fresh, tmp_path / "s.csv")
    fresh_digest = hashlib.sha256(path.read_bytes()).hexdigest()
    shipped_digest = hashlib.sha256(DEFAULT_SUCCESS_PATH.read_bytes()).hexdigest()
    assert fresh_digest == shipped_digest, "data/success.csv is stale: run `rdkbook success`"
    model = shipped.model()
    assert set(model.terrains) == {"carpet", "rocky", "easy", "tough", "tougher", "toughest"}
    assert model.p_length("slow", "carpet", 0.1) >= 0.95 and model.p_length("fast", "rocky", 0.1) <= 0.7


def test_success_json_contract(tmp_path, capsys):
    """``rdkbook success --json`` on the first four runs of every protocol, controller and terrain of
    the shipped trials: the contract is the JSON's shape, which needs every controller and terrain but
    not every run (all 266 runs of each are the costly part; the table they give is pinned by
    test_shipped_success_table_is_the_one_the_trials_give).  Without --trials it reads the shipped ones."""
    from rdkbook.cli import build_parser
    from rdkbook.risk.trials import DEFAULT_TRIALS_PATH, read_trials, write_trials

    assert build_parser().parse_args(["success"]).trials == str(DEFAULT_TRIALS_PATH)
    trials = read_trials()
    first = trials.groupby("protocol")["run"].rank(method="dense") <= 4
    few = write_trials(trials[first], tmp_path / "few.csv")
    assert main(["success", "--trials", str(few), "--out", str(tmp_path / "s.csv"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["length"] == 1.0 and data["delta"] == list(JSON_DELTAS)
    assert set(data["p"]) == {"slow", "fast"}
    for c in data["p"]:
        assert set(data["p"][c]) == {"carpet", "rocky", "easy", "tough", "tougher", "toughest"}
        for probs in data["p"][c].values():
            assert len(probs) == 6 and probs == sorted(probs) and 0 <= probs[0] and probs[-1] <= 1


def test_success_cli_bad_input(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("run,controller\n0,slow\n")
    assert main(["success", "--trials", str(bad), "--out", str(tmp_path / "o.csv")]) == 2
    assert "missing column" in capsys.readouterr().err


def test_eq8_scaling_to_half_a_section_on_hand_made_runs():
    """Errors that grow linearly from the line: over 0.5 m more runs stay within δ than over 1 m, and
    eq. 8 scales the 1 m estimate by the exponent l/L = 0.5 (a larger probability, not P²)."""
    rows = []
    for run, slope in enumerate(np.linspace(0.02, 0.2, 30)):
        for i in range(11):
            e = slope * 0.1 * i
            rows.append({"run": run, "controller": "slow", "terrain": "carpet", "time_s": 0.25 * i,
                         "x_m": 0.1 * i, "y_m": e, "theta_rad": 0.0, "along_m": 0.1 * i, "cross_track_m": e,
                         "heading_error_rad": 0.0})
    table = pd.DataFrame(rows, columns=list(COLUMNS))
    n, k = raw_success(cut_sections(table, 1.0, footprint=(0, 0)), "slow", "carpet", [0.05])
    p_one = k[0] / n[0]
    assert p_one == pytest.approx(np.mean(np.linspace(0.02, 0.2, 30) < 0.05))
    checks = length_scaling_check(table, base_length=1.0, lengths=(0.5,), delta=(0.05,)).iloc[0]
    assert checks["p_scaled"] == pytest.approx(p_one ** 0.5)
    assert checks["p_direct"] > p_one


def test_eq7_bootstrap_intervals_are_those_of_the_resampled_runs_listed_one_by_one():
    """chain_check's intervals for the products: percentiles over resamples of the runs (the seeded
    stream of ``generator("approximations", seed)``), each resample's products counted from its runs
    listed one by one, repeats included, here in plain Python.  Runs that end 0–24 cm off the line,
    the second section's start where the first ended; a wrong count of a run drawn twice, a resample
    read across the wrong axis or another stream moves the percentiles."""
    ends = np.linspace(0.0, 0.24, 25)
    rows = []
    for run, e in enumerate(ends):
        for i in range(21):
            rows.append({"run": run, "controller": "slow", "terrain": "carpet", "time_s": 0.25 * i,
                         "x_m": 0.1 * i, "y_m": e * min(1.0, i / 10), "theta_rad": 0.0, "along_m": 0.1 * i,
                         "cross_track_m": e * min(1.0, i / 10), "heading_error_rad": 0.0})
    df = pd.DataFrame(rows, columns=list(COLUMNS))
    delta = (0.05, 0.12, 0.3)
    chain = chain_check(df, delta=delta, seed=4, resamples=60)
    sections = cut_sections(df, 1.0)
    start = {(r, i): s for r, i, s in zip(sections.run, sections.index, sections.start_error)}
    worst = {(r, i): w for r, i, w in zip(sections.run, sections.index, sections.max_error)}
    from rdkbook.seeding import generator

    draws = generator("approximations", 4).integers(0, len(ends), size=(60, len(ends)))
    products, pooled = [], []
    for d in delta:
        per, pool = [], []
        for draw in draws:
            began = [sum(start[r, i] < d for r in draw) for i in (0, 1)]
            stayed = [sum(worst[r, i] < d for r in draw) for i in (0, 1)]
            p = [k / n if n else math.nan for k, n in zip(stayed, began)]
            per.append(p[0] * p[1])
            pool.append((sum(stayed) / max(sum(began), 1)) ** 2)
        products.append(per)
        pooled.append(pool)
    for column, values in (("product", products), ("pooled", pooled)):
        low, high = np.nanpercentile(np.array(values).T, [2.5, 97.5], axis=0)
        assert chain[f"{column}_low"].to_numpy() == pytest.approx(low, abs=1e-12), column
        assert chain[f"{column}_high"].to_numpy() == pytest.approx(high, abs=1e-12), column
    assert chain["product_low"].iloc[1] < chain["p_product"].iloc[1] < chain["product_high"].iloc[1]


def test_corridor_geometry_and_run():
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    d = point_polygon_distance([(0.5, 0.5), (2, 0.5), (2, 2), (-0.5, 0.5)], square)
    assert d.tolist() == pytest.approx([0.0, 1.0, math.sqrt(2), 0.5])
    run = corridor_example(seed=0)
    assert run.clearance.min() == pytest.approx(0.45, abs=0.01)
    assert np.all(np.isfinite(run.error))
    assert run.stayed_in_corridor == bool(np.all(np.abs(run.error) < run.clearance))


def test_a_corner_outlasts_its_exit():
    """The known limitation notebook 04 states: on carpet the second half-metre after a corner still
    deviates more than a line's middle, yet the planner prices it with the steady table; on rocks,
    whose middle of a line is rough anyway, it no longer does."""
    from rdkbook.risk.success import corner_transient
    from rdkbook.risk.trials import read_trials

    trials = read_trials()
    table = corner_transient(trials).set_index(["controller", "terrain"])
    for key in [("slow", "carpet"), ("fast", "carpet"), ("slow", "rocky"), ("fast", "rocky")]:
        row = table.loc[key]
        if key[1] == "carpet":
            assert row["corner_second"] > 1.5 * row["steady"], key
        else:
            assert row["corner_second"] < 1.1 * row["steady"], key
        assert row["corner_first"] >= 0.8 * row["corner_second"], key
    assert table.loc[("slow", "carpet"), "corner_second"] > 2 * table.loc[("slow", "carpet"), "steady"]
    # a stretch further from the corner is calmer: the transient decays
    late = corner_transient(trials, split=1.0, length=1.8).set_index(["controller", "terrain"])
    assert late.loc[("slow", "carpet"), "corner_second"] < table.loc[("slow", "carpet"), "corner_first"]
    with pytest.raises(ValueError, match="split"):
        corner_transient(trials, split=1.0, length=0.5)


def test_a_process_reads_a_table_once_and_an_edited_table_again(tmp_path):
    """load_success_model keeps a model by its files' identity: the same table twice is one read; a
    table rewritten with other numbers gives the other model."""
    import os
    import shutil

    from rdkbook.risk.success import load_success_model, turns_path

    path = tmp_path / "s.csv"
    shutil.copy(DEFAULT_SUCCESS_PATH, path)
    first = load_success_model(path)
    assert load_success_model(path) is first
    table = pd.read_csv(path)
    table["p_model"] = table["p_model"] * 0.5
    table.to_csv(path, index=False)
    os.utime(path, ns=(1, 1))  # whatever the clock's resolution, the file is not the one read before
    halved = load_success_model(path)
    assert halved is not first
    assert halved.p_length("fast", "rocky", 0.1) == pytest.approx(0.5 * first.p_length("fast", "rocky", 0.1))
    assert not turns_path(path).exists() and halved.turn_paths is None and first.turn_paths is None


def test_writing_a_success_table_needs_a_path_so_the_shipped_one_is_never_a_default(shipped_estimate):
    from rdkbook.risk.success import write_success

    with pytest.raises(TypeError):
        write_success(shipped_estimate)
