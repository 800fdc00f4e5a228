"""Characterisation trials (paper §III-D, Table II, Fig. 4) and the trial-table schema."""

import json

import numpy as np
import pandas as pd
import pytest

from rdkbook.cli import main
from rdkbook.risk.success import cut_sections, raw_success
from rdkbook.risk.trials import (
    COLUMNS,
    DEFAULT_TRIALS_PATH,
    characterize,
    read_trials,
    representative_runs,
    summarize_trials,
    validate_trials,
    write_trials,
)


@pytest.fixture(scope="module")
def shipped():
    return read_trials(DEFAULT_TRIALS_PATH)


@pytest.fixture(scope="module")
def summary(shipped):
    return summarize_trials(shipped)


def test_shipped_data_has_38_runs_of_every_combination(shipped, summary):
    assert summary["runs"] == 38
    for protocol in ("steady", "corner", "switch", "arc", "zigzag", "start", "enter", "longarc"):
        runs = shipped[shipped["protocol"] == protocol]
        combos = runs.groupby(["controller", "terrain"])["run"].nunique()
        assert len(combos) == 12 and (combos == 38).all(), protocol


def test_table_ii_within_five_percent(summary):
    paper = {("slow", "carpet"): 0.391, ("slow", "rocky"): 0.356, ("fast", "carpet"): 0.623, ("fast", "rocky"): 0.591}
    for (c, t), v in paper.items():
        assert summary["speeds"][c][t] == pytest.approx(v, rel=0.05), (c, t)


def test_tracking_degrades_with_speed_and_terrain(summary):
    rms = summary["rms_cross_track"]
    for t in rms["slow"]:
        assert rms["fast"][t] > rms["slow"][t], t
    for c in ("slow", "fast"):
        assert rms[c]["rocky"] > rms[c]["carpet"]
        graded = [rms[c][t] for t in ("easy", "tough", "tougher", "toughest")]
        assert graded == sorted(graded) and len(set(graded)) == 4


def test_magnitudes_give_the_planner_a_trade_off(shipped):
    sections = cut_sections(shipped, 1.0)
    n_start, n_stay = raw_success(sections, "slow", "carpet", 0.10)
    assert n_stay / n_start >= 0.95
    n_start, n_stay = raw_success(sections, "fast", "rocky", 0.10)
    assert n_stay / n_start <= 0.7


def test_same_seed_same_bytes_and_independent_of_jobs(tmp_path):
    # one run of each protocol, controller and terrain: 28 runs, which two jobs share out unlike one
    a = characterize(1, terrains=("carpet", "rocky"), seed=4)
    b = characterize(1, terrains=("carpet", "rocky"), seed=4, jobs=2)
    c = characterize(1, terrains=("carpet", "rocky"), seed=5)
    pa, pb = write_trials(a, tmp_path / "a.csv"), write_trials(b, tmp_path / "b.csv")
    assert pa.read_bytes() == pb.read_bytes()
    assert not a.equals(c)
    back = read_trials(pa)
    assert list(back.columns) == list(COLUMNS) + ["protocol"] and len(back) == len(a)


def test_write_is_atomic_and_readable(tmp_path):
    df = characterize(1, terrains=("easy",))
    path = write_trials(df, tmp_path / "sub" / "t.csv")
    assert path.exists() and not list(path.parent.glob("*.tmp"))
    assert oct(path.stat().st_mode)[-3:] == "644"


def test_representative_runs_span_the_spread(shipped):
    runs = representative_runs(shipped, "fast", "rocky", 10)
    assert len(set(runs)) == 10
    g = shipped[(shipped.controller == "fast") & (shipped.terrain == "rocky")]
    rms = g.groupby("run")["cross_track_m"].apply(lambda e: np.sqrt(np.mean(e**2)))
    picked = rms.loc[runs].to_numpy()
    assert np.all(np.diff(picked) >= 0)  # ordered from tidiest to wildest
    assert picked[0] <= rms.quantile(0.1) and picked[-1] >= rms.quantile(0.9)


def _table():
    return characterize(2, terrains=("carpet",), controllers=("slow",))


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d.drop(columns=["cross_track_m"]), "missing column.*cross_track_m"),
        (lambda d: d.rename(columns={"x_m": "x_cm"}), "'x_cm' has the wrong unit: expected 'x_m' in m"),
        (lambda d: d.assign(heading_error_rad=np.degrees(d.heading_error_rad) + 200), "degrees"),
        (lambda d: d.assign(cross_track_m=d.cross_track_m * 1000 + 500), "mm or cm"),
        (lambda d: d.iloc[::-1].reset_index(drop=True), "not strictly increasing in run"),
        (lambda d: d.iloc[0:0], "no rows"),
        (lambda d: d.assign(time_s=d.time_s.astype(object).where(d.index != 3, "soon")), "non-numeric value 'soon' at row 3"),
    ],
)
def test_schema_validation_names_the_problem(mutate, message):
    with pytest.raises(ValueError, match=message):
        validate_trials(mutate(_table()))


def test_read_missing_file_says_how_to_make_it(tmp_path):
    with pytest.raises(FileNotFoundError, match="rdkbook characterize"):
        read_trials(tmp_path / "none.csv")


def test_characterize_json_contract(tmp_path, capsys):
    out = tmp_path / "trials.csv"
    assert main(["characterize", "--runs", "2", "--terrains", "carpet,rocky", "--out", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["runs"] == 2
    assert set(data["speeds"]) == {"slow", "fast"} and set(data["speeds"]["slow"]) == {"carpet", "rocky"}
    assert set(data["rms_cross_track"]["fast"]) == {"carpet", "rocky"}
    assert isinstance(pd.read_csv(out), pd.DataFrame)


def test_characterize_bad_input(capsys):
    assert main(["characterize", "--terrains", "lava", "--out", "/tmp/never.csv"]) == 2
    assert "unknown terrain 'lava'" in capsys.readouterr().err


def test_the_gait_phase_at_a_corner_and_landing_on_it():
    """Walking one gait (the ablation, ``land_on_corners=False``), the distance walked from rest sets
    the gait phase at the corner, and from the corner runs' 1 m it is an unlucky one; landing on the
    corner (the follower mixes slow and fast steps; the default of trials and executions) makes the
    1 m run-up stand for any distance."""
    from rdkbook.course.analysis import corner_overshoot
    from rdkbook.risk.trials import TrialSpec, run_trial

    one_gait = corner_overshoot((1.0, 0.78))
    assert one_gait[1.0] > 1.3 * one_gait[0.78]
    landed = corner_overshoot((1.0, 0.78), land_on_corners=True)
    assert abs(landed[1.0] / landed[0.78] - 1) < 0.15
    assert landed[1.0] < 0.8 * one_gait[1.0]
    with pytest.raises(ValueError, match="run_up"):
        run_trial(TrialSpec("fast", "carpet", 40, 0, 2.0, "corner", 0.5, run_up=-1.0))


def test_an_enter_run_walks_its_run_up_on_the_other_ground(monkeypatch):
    """The same run (the same stream) entering rocks from carpet and, with its run-up ground made
    rocks too, walking rocks all along: the run-ups differ, and so does where they cross the line's
    start; the ground each run-up is walked on is carpet, or rocks for a carpet run."""
    from rdkbook.risk import trials
    from rdkbook.risk.trials import TrialSpec, entered_from, run_trial

    assert entered_from("rocky") == "carpet" and entered_from("tough") == "carpet"
    assert entered_from("carpet") == "rocky"
    with pytest.raises(ValueError, match="unknown terrain"):
        entered_from("ice")
    enter = run_trial(TrialSpec("fast", "rocky", 7, 0, 1.0, "enter"))
    assert enter["protocol"].unique().tolist() == ["enter"]
    assert enter["along_m"].iloc[0] < 0 <= enter["along_m"].iloc[1]
    again = run_trial(TrialSpec("fast", "rocky", 7, 0, 1.0, "enter"))
    pd.testing.assert_frame_equal(enter, again)  # seeded: the same bytes
    monkeypatch.setattr(trials, "entered_from", lambda terrain: terrain)
    on_rock = run_trial(TrialSpec("fast", "rocky", 7, 0, 1.0, "enter"))
    assert not np.isclose(enter["cross_track_m"].iloc[1], on_rock["cross_track_m"].iloc[1])


def test_coming_onto_rocks_from_carpet_the_robot_is_better_centred_than_in_their_middle(shipped):
    """What the enter trials measure (the first L on new ground): with the RDK's outline, of the fast
    sections entering rocks from carpet more start and stay within 8 cm of the line than of the
    sections in the middle of the rocks, and of those coming onto carpet off the rocks fewer than in
    the middle of the carpet (the robot brings the other ground's error with it)."""
    sections = cut_sections(shipped, 1.0)

    def within(terrain, start):
        n_stay = raw_success(sections, "fast", terrain, 0.08, start)[1]
        total = np.sum((sections.controller == "fast") & (sections.terrain == terrain) & (sections.start == start))
        return n_stay / total

    assert within("rocky", "enter") > within("rocky", "steady") + 0.1
    assert within("carpet", "enter") < within("carpet", "steady") - 0.1


def test_the_longer_the_arc_of_corners_before_a_line_the_further_out_the_robot_walks_it(shipped):
    """What the long-arc trials measure: on carpet, of the sections after a lone corner, after the
    third corner of an arc and after the fifth, fewer and fewer start and stay within 15 cm of the line
    (with the RDK's outline): the robot drifts further out with every same-way corner 0.5 m before."""
    from rdkbook.risk.trials import CHAIN_GAP, EARLIER_CORNERS

    assert EARLIER_CORNERS == {"arc": 2, "zigzag": 2, "longarc": 4} and CHAIN_GAP == 0.5
    sections = cut_sections(shipped, 1.0)
    for controller in ("fast", "slow"):
        share = []
        for start in ("corner", "arc", "longarc"):
            n_stay = raw_success(sections, controller, "carpet", 0.15, start)[1]
            total = np.sum((sections.controller == controller) & (sections.terrain == "carpet") & (sections.start == start))
            share.append(n_stay / total)
        assert share[0] > share[1] + 0.2 and share[1] > share[2] + 0.2, (controller, share)


def test_a_long_arc_run_turns_four_corners_the_same_way_before_its_line(monkeypatch):
    """The longarc run's walk before its line, as the follower is given it: a 1 m run-up, then four
    legs of 0.5 m, the heading stepping the same way by the earlier turn (22.5°) at each corner, the
    last leg arriving at the line's start 22.5° off it (and the arc run: two such legs)."""
    import math

    from rdkbook.risk import trials
    from rdkbook.risk.trials import TrialSpec, run_trial

    given = []
    real = trials.follow_segments

    def spy(robot, segments, **kwargs):
        given.append(list(segments))
        return real(robot, segments, **kwargs)

    monkeypatch.setattr(trials, "follow_segments", spy)
    d = math.radians(22.5)
    for protocol, legs in (("longarc", 4), ("arc", 2)):
        run_trial(TrialSpec("slow", "carpet", 0, 0, 1.0, protocol, d, earlier_turn=d))
        segments = given[-1]
        assert len(segments) == legs + 2 and segments[0].controller == "run-up"
        lengths = [math.dist(s.start, s.end) for s in segments]
        headings = [math.atan2(s.end[1] - s.start[1], s.end[0] - s.start[0]) for s in segments]
        assert lengths[0] == pytest.approx(1.0) and lengths[1:-1] == pytest.approx([0.5] * legs)
        assert headings[:-1] == pytest.approx([d * (legs + 1 - k) for k in range(legs + 1)])
        assert segments[-2].end == pytest.approx((0.0, 0.0)) and headings[-1] == pytest.approx(0.0)
