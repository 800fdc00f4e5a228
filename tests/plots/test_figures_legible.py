"""Figures legible at the size JupyterLab and GitHub show them: text ≥ 9 pt, labels that do not
overlap, and the items of issue 12 drawn (Fig. 3 left turn in place, Fig. 5 corridor, Fig. 9
collisions, numbered plans, the expansion map's colourbar)."""

from __future__ import annotations

import json
import re
from pathlib import Path
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from matplotlib.text import Text  # noqa: E402

from rdkbook.robot.gait import SLOW  # noqa: E402
from rdkbook.plots import (  # noqa: E402
    plot_achievable_motion,
    plot_calibration,
    plot_control_structure,
    plot_executions,
    plot_expanded,
    plot_leg_angles,
    plot_leg_trajectory,
)
from rdkbook.plots.success import corridor_outline  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
MIN_PT = 9.0
SMALL = re.compile(r"\b(?:fontsize|labelsize)\s*=\s*(?:([0-8](?:\.\d+)?)\b|[\"'](?:xx-small|x-small|small)[\"'])"
                   r"|\.set_(?:font)?size\(\s*[0-8](?:\.\d+)?\s*\)")


def _sources():
    for path in sorted((ROOT / "rdkbook" / "plots").glob("*.py")) + sorted((ROOT / "rdkbook" / "course").glob("*.py")):
        yield path.name, path.read_text()
    for path in sorted((ROOT / "notebooks").rglob("*.ipynb")):
        for i, cell in enumerate(json.loads(path.read_text())["cells"]):
            if cell["cell_type"] == "code":
                yield f"{path.name} cell {i}", "".join(cell["source"])


def test_no_code_asks_for_text_below_9_pt():
    small = [(where, m.group(0)) for where, text in _sources() for m in SMALL.finditer(text)]
    assert not small, f"text below {MIN_PT:g} pt: {small[:10]}"


def test_the_scan_sees_small_text():
    assert SMALL.search("ax.legend(fontsize=7)") and SMALL.search("ax.text(0, 0, 'a', fontsize='small')")
    assert SMALL.search("ax.xaxis.label.set_size(8)") and not SMALL.search("ax.legend(fontsize=9)")


def _texts(fig):
    fig.canvas.draw()
    return [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]


@pytest.mark.parametrize("draw", [
    lambda ax: plot_control_structure(ax),
    lambda ax: plot_leg_angles(ax, SLOW),
    lambda ax: plot_leg_trajectory(ax, SLOW),
], ids=["fig1", "fig2-angles", "fig2-trajectory"])  # fmt: skip
def test_every_text_of_a_figure_is_at_least_9_pt(draw):
    fig, ax = plt.subplots(figsize=(8, 5))
    draw(ax)
    ax.legend() if ax.get_legend_handles_labels()[0] else None
    sizes = {t.get_text(): t.get_fontsize() for t in _texts(fig)}
    plt.close(fig)
    assert sizes and min(sizes.values()) >= MIN_PT, {k: v for k, v in sizes.items() if v < MIN_PT}


def _summary(points):
    rows = [{"plan": k + 1, "predicted_p": p, "success_rate": s, "success_low": max(0.0, s - 0.05),
             "success_high": min(1.0, s + 0.05)} for k, (p, s) in enumerate(points)]
    return pd.DataFrame(rows).set_index("plan")


CLUSTERED = [  # two studies with plans bunched near P ≈ 0.75, as Example 3's are
    [(0.002, 0.065), (0.24, 0.115), (0.645, 0.425), (0.776, 0.505), (0.823, 0.62), (0.997, 0.99)],
    [(0.472, 0.5), (0.731, 0.745), (0.78, 0.72), (0.80, 0.765), (0.999, 0.995), (0.76, 0.74)],
]


def _label_boxes(fig, ax):
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    return [(t.get_text(), Text.get_window_extent(t, renderer)) for t in ax.texts if re.fullmatch(r"\(\d+\)", t.get_text())]


@pytest.mark.parametrize("studies", [CLUSTERED, "cached"], ids=["clustered", "cached-studies"])
def test_calibration_labels_do_not_overlap(studies):
    if studies == "cached":
        from rdkbook.execution.results import DATA_DIR, study_summary

        summaries = [study_summary(pd.read_csv(DATA_DIR / f"executions_example_{n}.csv")) for n in (1, 3)]
    else:
        summaries = [_summary(points) for points in studies]
    fig, ax = plt.subplots(figsize=(6.8, 6.8))
    for summary, colour in zip(summaries, ("tab:blue", "tab:red")):
        plot_calibration(ax, summary, label="study", color=colour)
    boxes = _label_boxes(fig, ax)
    plt.close(fig)
    assert len(boxes) == sum(len(s) for s in summaries)
    overlaps = [(a, b) for i, (a, ba) in enumerate(boxes) for b, bb in boxes[i + 1:] if ba.overlaps(bb)]
    assert not overlaps, f"calibration labels overlap: {overlaps}"
    for _, box in boxes:
        assert box.height >= MIN_PT * fig.dpi / 72 * 0.9  # at least 9 pt tall


def test_calibration_labels_stay_near_their_points():
    fig, ax = plt.subplots(figsize=(6.8, 6.8))
    summary = _summary(CLUSTERED[1])
    plot_calibration(ax, summary, color="tab:red")
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for t in ax.texts:
        anchor = ax.transData.transform(t.xy)
        box = Text.get_window_extent(t, renderer)
        centre = np.array([(box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2])
        assert np.hypot(*(centre - anchor)) < 60 * fig.dpi / 72  # within 60 pt of its point
    plt.close(fig)


def test_plot_calibration_places_its_labels_as_place_label_does_one_by_one():
    """plot_calibration measures what its labels must avoid once and adds each label it places
    (rdkbook.plots.examples._LabelPlacer): the labels land where place_label, measuring the axes
    afresh for every label, puts them -- two studies on one axes, one of them crowded."""
    from rdkbook.plots.examples import place_label

    rng = np.random.default_rng(7)
    crowded = list(zip(np.clip(rng.normal(0.75, 0.08, 30), 0, 1), np.clip(rng.normal(0.7, 0.1, 30), 0, 1)))
    summaries = [_summary(CLUSTERED[0]), _summary(crowded)]
    placed = []
    for one_by_one in (False, True):
        fig, ax = plt.subplots(figsize=(6.8, 6.8))
        for summary, colour in zip(summaries, ("tab:blue", "tab:red")):
            plot_calibration(ax, summary, color=colour, annotate=not one_by_one)
            if one_by_one:
                for plan, row in summary.iterrows():
                    place_label(ax, f"({plan})", (row.predicted_p, row.success_rate), color=colour)
        placed.append([(t.get_text(), tuple(t.xyann), t.arrowprops is not None) for t in ax.texts])
        plt.close(fig)
    assert len(placed[0]) == 36 and len({xy for _, xy, _ in placed[0]}) > 4
    assert placed[0] == placed[1]


def test_corridor_outline_does_not_cross_itself_at_a_corner():
    # an L-shaped path with a 0.3 m corridor: the inner offset curve γ − δn would cross itself
    s = np.linspace(0, 1, 200)
    path = np.vstack([np.column_stack([s, 0 * s]), np.column_stack([1 + 0 * s[1:], s[1:]])])
    fig, ax = plt.subplots()
    lines = corridor_outline(ax, path, np.full(len(path), 0.3), resolution=0.01)
    plt.close(fig)
    assert len(lines) == 1  # one closed outline
    xy = lines[0].get_xydata()
    # every point of the outline is 0.3 m from the path (± the grid), none inside the corridor
    d = np.min(np.hypot(xy[:, None, 0] - path[None, :, 0], xy[:, None, 1] - path[None, :, 1]), axis=1)
    assert np.allclose(d, 0.3, atol=0.015)
    # the inner corner is a single point of the outline near (0.7, 0.3), not a loop
    inner = xy[(xy[:, 0] > 0.6) & (xy[:, 0] < 0.8) & (xy[:, 1] > 0.2) & (xy[:, 1] < 0.4)]
    assert len(inner) > 0 and np.allclose(inner.mean(axis=0), (0.7, 0.3), atol=0.03)


def test_fig9_executions_mark_the_runs_that_touched():
    from rdkbook.planning.maps import example_map

    world = example_map()
    t = np.linspace(0, 1, 5)
    run = lambda y: SimpleNamespace(t=t, x=1 + t, y=y + 0 * t, theta=0 * t)  # noqa: E731
    fig, ax = plt.subplots()
    plot_executions(ax, world, [[run(1.0), run(1.2)], [run(2.0)]], collided=[[False, True], [True]])
    marks = [line for line in ax.lines if line.get_marker() == "x"]
    plt.close(fig)
    assert len(marks) == 1
    assert sorted(map(tuple, marks[0].get_xydata())) == [(2.0, 1.2), (2.0, 2.0)]


def test_fig3_left_shows_the_turn_in_place_point():
    from rdkbook.robot.calibration import GaitMeasurement

    fields = GaitMeasurement.__dataclass_fields__
    assert {"gait", "speed", "yaw_rate"} <= set(fields)
    fig, ax = plt.subplots()
    sweep = [SimpleNamespace(gait="slow", speed=v, yaw_rate=w, turn_radius=abs(v / w) if w else np.inf)
             for v, w in ((0.3, 0.1), (0.35, -0.1), (0.38, 0.0), (-0.3, 0.1), (-0.3, -0.1), (-0.35, 0.0))]
    artists = plot_achievable_motion(ax, sweep, turn_in_place=0.21)
    stars = [a for a in artists if hasattr(a, "get_offsets") and "turn in place" in (a.get_label() or "")]
    plt.close(fig)
    assert len(stars) == 1 and np.allclose(sorted(stars[0].get_offsets()[:, 1]), [-0.21, 0.21])
    assert np.allclose(stars[0].get_offsets()[:, 0], 0.0)


def test_expansion_map_has_a_colourbar():
    from rdkbook.planning.maps import example_map

    m = example_map()
    fig, ax = plt.subplots()
    artists = plot_expanded(ax, m, [0, 1, 2])
    n_axes = len(fig.axes)
    plt.close(fig)
    assert n_axes == 2 and "headings" in artists[-1].ax.get_ylabel()


def test_fig2_labels_stay_inside_their_axes():
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4), gridspec_kw={"width_ratios": [2, 1]})
    plot_leg_angles(a1, SLOW)
    plot_leg_trajectory(a2, SLOW)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    frame = a1.get_window_extent(renderer)
    for t in a1.texts:
        box = t.get_window_extent(renderer)
        assert frame.x0 <= box.x0 and box.x1 <= frame.x1, f"{t.get_text()!r} sticks out of its panel"
    plt.close(fig)


def test_fig3_right_labels_clear_the_robot():
    from rdkbook.plots import plot_line_following_geometry
    from rdkbook.plots.robot import draw_robot
    from rdkbook.robot.controller import Segment

    # a pose like the figure's: 23 cm left of the line, turned away from it (rdkbook reproduce)
    pose = (0.53, 0.23, -0.15)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    artists = plot_line_following_geometry(ax, Segment((0.0, 0.0), (3.0, 0.0)), pose)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    labels = [a for a in artists if isinstance(a, Text)]
    assert {t.get_text().split(" =")[0] for t in labels} == {"e", "θ_error"}
    robot = draw_robot(ax, pose)  # the same drawing, to measure what the robot covers
    fig.canvas.draw()
    covered = [a.get_window_extent(renderer) for a in robot]
    for label in labels:
        box = label.get_window_extent(renderer)
        assert not any(box.overlaps(c) for c in covered), f"{label.get_text()!r} overlaps the robot"
    plt.close(fig)


def test_a_plans_panel_legend_below_leaves_the_map_clear():
    from rdkbook.planning.examples import example_2
    from rdkbook.plots import plot_plans_panel

    ex = example_2()
    planner = ex.planner()
    plans = [planner.plan(ex.start, ex.goal, mu) for mu in (0.0, 40.0)]
    fig, ax = plt.subplots(figsize=(8, 5.8))
    plot_plans_panel(ax, ex.world, plans, legend="below")
    fig.canvas.draw()
    legend, frame = ax.get_legend().get_window_extent(), ax.get_window_extent()
    assert legend.y1 <= frame.y0 + 1e-6  # wholly under the map: it can hide no plan and no number
    plt.close(fig)
