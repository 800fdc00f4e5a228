"""The planning figures draw what they are given (rdkbook.plots.planning)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.colors import to_rgb, to_rgba  # noqa: E402

from rdkbook.planning.heuristic import heuristic_grid  # noqa: E402
from rdkbook.planning.lattice import HEADING_ANGLES, RDK_FOOTPRINT, TURN_CONTROLLER, footprint_kernel  # noqa: E402
from rdkbook.planning.maps import EXAMPLE_GOAL, EXAMPLE_START, example_map  # noqa: E402
from rdkbook.planning.planner import Plan, Planner, Segment, synthetic_model  # noqa: E402
from rdkbook.plots import (  # noqa: E402
    map_image,
    plot_anytime,
    plot_expanded,
    plot_field,
    plot_footprint_kernel,
    plot_map,
    plot_plan,
    plot_plans_compared,
    plot_primitives,
)
from rdkbook.robot.terrain import TERRAINS  # noqa: E402


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


@pytest.fixture(scope="module")
def planner():
    return Planner(example_map(), model=synthetic_model())


def test_map_image_uses_the_legend_colours():
    m = example_map()
    image = map_image(m)
    assert image.shape == (80, 80, 3)
    assert tuple(image[0, 40]) == (0.0, 0.0, 0.0)                        # block A
    assert tuple(image[17, 30]) == to_rgb(TERRAINS["rocky"].colour)       # the rocky stretch of gap 1
    assert tuple(image[17, 5]) == to_rgb(TERRAINS["carpet"].colour)


def test_plot_map(ax):
    artists = plot_map(ax, example_map())
    assert ax.images and ax.images[0].get_extent() == [0, 4.0, 0, 4.0]
    assert {a.get_label() for a in artists[1:]} == {"carpet", "rocky", "obstacle"}


def test_plot_plan_colours_segments_by_controller(ax, planner):
    p = planner.plan(EXAMPLE_START, EXAMPLE_GOAL, 100.0)
    artists = plot_plan(ax, p, footprints=4, footprint=RDK_FOOTPRINT)
    straight = [s for s in p.segments if s.controller != TURN_CONTROLLER]
    lines = ax.get_lines()
    assert len(lines) == len(straight)
    for line, seg in zip(lines, straight):
        assert np.allclose(line.get_xydata(), [seg.start[:2], seg.end[:2]])
        assert to_rgba(line.get_color()) == to_rgba({"fast": "tab:red", "slow": "tab:blue"}[seg.controller])
    assert len(ax.patches) == 4 and len(ax.collections) == 1   # footprints, turn dots
    assert len(artists) == len(straight) + 1 + 4


def test_plot_primitives(ax):
    artists = plot_primitives(ax)
    ends = {tuple(np.round(line.get_xydata()[-1]).astype(int)) for line in ax.get_lines()[:-1]}
    assert (8, 4) in ends and (-4, -8) in ends and len(ends) == 48
    assert artists


def test_plot_footprint_kernel(ax):
    plot_footprint_kernel(ax, RDK_FOOTPRINT, HEADING_ANGLES[1], 0.05)
    shown = np.asarray(ax.images[0].get_array())
    assert np.isfinite(shown).sum() == footprint_kernel(RDK_FOOTPRINT, HEADING_ANGLES[1], 0.05).sum()


def test_plot_field_and_expanded(ax, planner):
    cs = planner.lattice.cspace
    grid = heuristic_grid(cs, planner.model, (17, 72))
    artists = plot_field(ax, grid, cs.map)
    assert np.allclose(np.ma.filled(ax.images[1].get_array(), np.nan)[np.isfinite(grid)], grid[np.isfinite(grid)])
    assert len(artists) == 4                                          # obstacles, field, contours, colour bar
    fig, ax2 = plt.subplots()
    plot_expanded(ax2, cs.map, [planner.lattice.state_id(k, 10, 10) for k in range(5)])
    counts = np.ma.filled(ax2.images[-1].get_array(), np.nan)
    assert counts[10, 10] == 5 and np.isnan(counts[11, 10])
    plt.close(fig)


def test_plot_anytime(ax, planner):
    sols = planner.plan(EXAMPLE_START, EXAMPLE_GOAL, 100.0).solutions
    plot_anytime(ax, sols, optimum=sols[-1].cost)
    cost_line, lower_line = ax.get_lines()[:2]
    assert set(np.round(cost_line.get_ydata(), 9)) == set(np.round([s.cost for s in sols], 9))
    assert set(np.round(lower_line.get_ydata(), 9)) == set(np.round([s.cost / s.bound for s in sols], 9))


def _two_controller_plan(y: float) -> Plan:
    """A plan walking fast, turning in place, then walking slow (notebook 10's plans use both)."""
    fast = Segment((0.5, y, 0.0), (2.0, y, 0.0), "fast", "carpet", 0.2, 1.5, 2.4, 0.9, 2.5)
    turn = Segment((2.0, y, 0.0), (2.0, y, 1.0), TURN_CONTROLLER, "carpet", 0.2, 0.0, 1.0, 1.0, 1.0)
    slow = Segment((2.0, y, 1.0), (2.5, y + 0.8, 1.0), "slow", "carpet", 0.2, 0.9, 2.3, 0.95, 2.4)
    return Plan(True, (fast, turn, slow), 5.7, 0.85, 5.9, 1.0, 1.0, 0, 0.0, 10.0, fast.start, slow.end)


def test_plans_compared_tell_the_plans_apart_by_colour_and_the_controllers_by_line_style(ax):
    """Notebook 10's figure of the constant- and the local-buffer plan: drawn with one colour per plan
    (as it was, ``colours={"slow": c, "fast": c}``) a fast and a slow segment looked alike."""
    plans = {"constant": _two_controller_plan(1.0), "local": _two_controller_plan(2.0)}
    artists = plot_plans_compared(ax, plans)
    drawn = [line for line in ax.get_lines() if len(line.get_xdata())]
    assert len(drawn) == 4 and len(ax.collections) == 2                     # two walked segments and a turn each
    look = lambda line: (to_rgba(line.get_color()), line.get_linestyle())  # noqa: E731
    for first in (0, 2):
        fast, slow = drawn[first], drawn[first + 1]
        assert look(fast) != look(slow), "a plan's fast and slow segments drawn alike"
        assert to_rgba(fast.get_color()) == to_rgba(slow.get_color())       # one colour per plan
    assert to_rgba(drawn[0].get_color()) != to_rgba(drawn[2].get_color())  # the plans differ
    assert to_rgba(drawn[0].get_color()) not in {to_rgba("tab:red"), to_rgba("tab:blue")}
    # the two plans may run together: the first is drawn wider, under the second, so both show
    assert drawn[0].get_linewidth() > drawn[2].get_linewidth() and drawn[0].get_zorder() <= drawn[2].get_zorder()
    assert ax.get_lines().index(drawn[0]) < ax.get_lines().index(drawn[2])
    labels = [a.get_label() for a in artists if not a.get_label().startswith("_")]
    assert labels == ["constant", "local", "fast controller", "slow controller"]
    keys = {a.get_label(): a.get_linestyle() for a in artists if a.get_label().endswith("controller")}
    assert keys["fast controller"] == drawn[0].get_linestyle() and keys["slow controller"] == drawn[1].get_linestyle()


def test_plot_plan_takes_one_colour_or_colours_per_controller_not_both(ax):
    with pytest.raises(ValueError, match="not both"):
        plot_plan(ax, _two_controller_plan(1.0), colour="tab:green", colours={"fast": "tab:green"})


def test_a_stretch_of_short_segments_of_one_controller_is_one_dashed_line(ax):
    """A plan's segments are often 5–20 cm, shorter than a dash: drawn one line each, a slow stretch
    looked solid (notebook 10's constant-buffer plan in the corridor)."""
    short = [Segment((0.5 + 0.1 * i, 1.0, 0.0), (0.6 + 0.1 * i, 1.0, 0.0), "slow", "carpet", 0.2, 0.1, 0.26, 0.99, 0.27)
             for i in range(10)]
    fast = Segment((1.5, 1.0, 0.0), (2.5, 1.0, 0.0), "fast", "carpet", 0.2, 1.0, 1.6, 0.9, 1.7)
    plan = Plan(True, (*short, fast), 4.2, 0.8, 4.4, 1.0, 1.0, 0, 0.0, 10.0, short[0].start, fast.end)
    lines = plot_plan(ax, plan, colour="tab:green")
    assert len(lines) == 2
    assert np.allclose(lines[0].get_xydata(), [(0.5 + 0.1 * i, 1.0) for i in range(11)])
    assert lines[0].get_linestyle() == "--" and lines[1].get_linestyle() == "-"
