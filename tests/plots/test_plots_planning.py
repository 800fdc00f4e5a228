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
from rdkbook.planning.planner import Planner, synthetic_model  # noqa: E402
from rdkbook.plots import (  # noqa: E402
    map_image,
    plot_anytime,
    plot_expanded,
    plot_field,
    plot_footprint_kernel,
    plot_map,
    plot_plan,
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
