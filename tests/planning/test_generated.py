"""Generated paper-style maps (rdkbook.planning.generated, issue 22): a seed makes a reachable map."""

from __future__ import annotations

import numpy as np
import pytest

from rdkbook.planning.generated import LAYOUTS, generate
from rdkbook.planning.lattice import LatticeParams, RDK_FOOTPRINT
from rdkbook.planning.planner import Planner, synthetic_model


def test_the_same_seed_makes_the_same_map_and_another_seed_another():
    a, b, c = generate(7), generate(7), generate(8)
    assert np.array_equal(a.map.obstacle, b.map.obstacle) and np.array_equal(a.map.terrain, b.map.terrain)
    assert a.start == b.start and a.goal == b.goal and a.features == b.features
    assert not (np.array_equal(a.map.obstacle, c.map.obstacle) and a.start == c.start)


@pytest.mark.parametrize("layout", LAYOUTS)
def test_every_layout_is_paper_sized_and_reachable(layout):
    g = generate(3, layout=layout)
    assert g.layout == layout and g.map.resolution == 0.05
    assert 4.0 <= g.map.width <= 6.0 and 3.0 <= g.map.height <= 5.0
    assert g.start[0] < 1.0 and g.goal[0] > g.map.width - 1.0
    assert g.map.terrains == ("carpet", "rocky") and g.map.obstacle.any()
    plan = Planner(g.map, RDK_FOOTPRINT, synthetic_model(), LatticeParams()).plan(g.start, g.goal, 0.0)
    assert plan.found


def test_gaps_are_paper_widths():
    widths = []
    for seed in range(12):
        g = generate(seed, layout="wall")
        widths += [float(f.split()[1]) for f in g.features if f.startswith("gap")]
    assert widths and min(widths) >= 0.5 - 1e-9 and max(widths) <= 1.2 + 1e-9


def test_bad_seeds_and_layouts_are_refused():
    with pytest.raises(ValueError, match="seed=-1"):
        generate(-1)
    with pytest.raises(ValueError, match="layout 'maze'"):
        generate(0, layout="maze")
