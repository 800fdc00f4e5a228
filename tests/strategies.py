"""Hypothesis strategies shared by the lattice and fast-planner tests."""

import numpy as np
from hypothesis import strategies as st

from rdkbook.planning.maps import Map


@st.composite
def small_maps(draw, max_cells: int = 14):
    """Maps of 3 × 3 to ``max_cells`` × ``max_cells`` cells at 5 cm, a quarter of them obstacles, on
    three terrains."""
    ny, nx = draw(st.integers(3, max_cells)), draw(st.integers(3, max_cells))
    cells = ny * nx
    obstacle = np.array(draw(st.lists(st.sampled_from([False, False, False, True]), min_size=cells,
                                      max_size=cells))).reshape(ny, nx)
    terrain = np.array(draw(st.lists(st.integers(0, 2), min_size=cells, max_size=cells))).reshape(ny, nx)
    return Map(obstacle, terrain, ("easy", "tough", "toughest"), 0.05)
