"""Maps (rdkbook.planning.maps): the text format, its errors, inflation, the shipped examples."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rdkbook.planning.maps import (
    MAP_DIR,
    TERRAIN_CHARS,
    Map,
    example_map,
    field_map,
    format_map,
    load_map,
    parse_map,
    save_map,
)
from rdkbook.robot.terrain import TERRAIN_ORDER

SMALL = """# a comment
resolution 0.05   # metres
legend # obstacle
legend . carpet
legend r rocky
grid
..r.
.##.
....
"""


def test_parse_small_map():
    m = parse_map(SMALL)
    assert m.shape == (3, 4) and m.resolution == 0.05 and m.terrains == ("carpet", "rocky")
    assert m.obstacle[1].tolist() == [False, True, True, False]   # the middle line is row 1
    assert m.terrain[2].tolist() == [0, 0, 1, 0]                   # the first line is the top row
    assert m.width == pytest.approx(0.2) and m.height == pytest.approx(0.15)


def test_terrains_are_in_roughness_order_whatever_the_legend_order():
    text = "resolution 0.1\nlegend t toughest\nlegend e easy\ngrid\nte\n"
    m = parse_map(text)
    assert m.terrains == ("easy", "toughest")
    assert m.terrain.tolist() == [[1, 0]]


@st.composite
def maps(draw):
    ny, nx = draw(st.integers(1, 8)), draw(st.integers(1, 8))
    names = draw(st.lists(st.sampled_from(TERRAIN_ORDER), min_size=1, max_size=6, unique=True))
    terrains = tuple(sorted(names, key=TERRAIN_ORDER.index))
    cells = ny * nx
    obstacle = np.array(draw(st.lists(st.booleans(), min_size=cells, max_size=cells))).reshape(ny, nx)
    terrain = np.array(draw(st.lists(st.integers(0, len(terrains) - 1), min_size=cells, max_size=cells)))
    res = draw(st.sampled_from([0.05, 0.1, 0.025]))
    return Map(obstacle, terrain.reshape(ny, nx), terrains, res)


@settings(max_examples=60, deadline=None)
@given(maps())
def test_format_and_parse_round_trip(m):
    back = parse_map(format_map(m, comment="two\nlines"))
    assert np.array_equal(back.obstacle, m.obstacle)
    assert np.array_equal(back.terrain, m.terrain)
    assert back.resolution == m.resolution
    used = {m.terrains[i] for i in np.unique(m.terrain[~m.obstacle])}
    assert set(back.terrains) >= used


def test_save_and_load(tmp_path):
    m = example_map()
    path = save_map(m, tmp_path / "x.map")
    back = load_map(path)
    assert back.name == "x" and np.array_equal(back.obstacle, m.obstacle) and np.array_equal(back.terrain, m.terrain)


def test_shipped_maps_are_the_generated_ones():
    for name, make in (("example_4x4", example_map), ("field_20x20", field_map)):
        shipped, made = load_map(MAP_DIR / f"{name}.map"), make()
        assert shipped.shape == made.shape and shipped.resolution == made.resolution
        assert np.array_equal(shipped.obstacle, made.obstacle) and np.array_equal(shipped.terrain, made.terrain)


def test_example_map_has_gaps_about_as_wide_as_the_robot():
    m = example_map()
    assert m.shape == (80, 80) and m.resolution == 0.05 and m.terrains == ("carpet", "rocky")
    wall = m.obstacle[:, 40]                                   # x = 2.0 m
    edges = np.flatnonzero(np.diff(np.concatenate([[1], wall.astype(int), [1]])))
    gaps = [(b - a) * 0.05 for a, b in zip(edges[::2], edges[1::2])]
    assert gaps == pytest.approx([0.55, 0.65, 0.80])


@pytest.mark.parametrize("text, message", [
    ("legend . carpet\ngrid\n..\n", "no 'resolution' line"),
    ("resolution abc\nlegend . carpet\ngrid\n.\n", "line 1: resolution 'abc'"),
    ("resolution -1\nlegend . carpet\ngrid\n.\n", "line 1: resolution '-1'"),
    ("resolution 0.05\nlegend . carpet\ngrid\n", "the map is empty"),
    ("resolution 0.05\nlegend . carpet\ngrid\n\n\n", "the map is empty"),
    ("resolution 0.05\nlegend . carpet\n..\n", "unknown header keyword '..'"),
    ("resolution 0.05\nlegend . carpet\n", "no 'grid' line"),
    ("resolution 0.05\nlegend . carpet\ngrid\n..\n.x\n", "line 5, column 2: unknown character 'x'"),
    ("resolution 0.05\nlegend . carpet\ngrid\n..\n...\n", "line 5: row has 3 characters, expected 2"),
    ("resolution 0.05\nlegend . sand!\ngrid\n.\n", "line 2: legend '.' means 'sand!'"),
    ("resolution 0.05\nlegend . carpet\nlegend . rocky\ngrid\n.\n", "line 3: character '.' is already"),
    ("resolution 0.05\nlegend .. carpet\ngrid\n.\n", "line 2: expected 'legend <one character>"),
    ("resolution 0.05\nlegend # obstacle\ngrid\n#\n", "names no terrain"),
])
def test_malformed_maps_name_the_line_and_the_problem(text, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        parse_map(text, source="bad.map")


def test_map_validation():
    with pytest.raises(ValueError, match="non-empty"):
        Map(np.zeros((0, 3), dtype=bool), np.zeros((0, 3), dtype=int), ("carpet",), 0.05)
    with pytest.raises(ValueError, match="distinct"):
        Map(np.zeros((1, 1), dtype=bool), np.zeros((1, 1), dtype=int), ("rocky", "rocky"), 0.05)
    with pytest.raises(ValueError, match="terrain name 'wet sand' must be a word"):
        Map(np.zeros((1, 1), dtype=bool), np.zeros((1, 1), dtype=int), ("wet sand",), 0.05)
    with pytest.raises(ValueError, match="resolution"):
        Map(np.zeros((1, 1), dtype=bool), np.zeros((1, 1), dtype=int), ("carpet",), 0.0)
    m = example_map()
    with pytest.raises(ValueError):
        m.obstacle[0, 0] = True                                 # immutable


def test_cells_and_centres():
    m = example_map()
    assert m.cell(1.2, 0.875) == (17, 24)                      # 1.2 / 0.05 is 23.999… in floats
    assert m.centre(17, 24) == pytest.approx((1.225, 0.875))
    for x, y in ((-0.01, 1.0), (1.0, 4.0), (float("nan"), 1.0)):
        with pytest.raises(ValueError, match="off the map"):
            m.cell(x, y, "start")


def test_inflation_buffers_obstacles():
    obstacle = np.zeros((9, 9), dtype=bool)
    obstacle[4, 4] = True
    m = Map(obstacle, np.zeros((9, 9), dtype=int), ("carpet",), 0.05)
    assert m.inflated(0.0) is m
    inner = (slice(1, -1), slice(1, -1))                       # the map's edge is buffered too
    assert m.inflated(0.05).obstacle[inner].sum() == 5          # the four neighbours at 5 cm
    assert m.inflated(0.071).obstacle[inner].sum() == 9         # and the diagonals at 7.07 cm
    assert m.inflated(0.05).obstacle[0].all() and not m.inflated(0.04).obstacle[0].any()
    with pytest.raises(ValueError, match="margin"):
        m.inflated(-0.01)


def test_simulator_views():
    m = example_map()
    boxes = m.obstacles(edges=False)
    covered = np.zeros(m.shape, dtype=bool)
    for box in boxes:
        (x0, y0), _, (x1, y1), _ = box.vertices
        covered[round(y0 / 0.05):round(y1 / 0.05), round(x0 / 0.05):round(x1 / 0.05)] = True
    assert np.array_equal(covered, m.obstacle)
    tm = m.terrain_map()
    assert tm.at(2.0, 0.9).name == "rocky" and tm.at(0.2, 0.2).name == "carpet"


def test_default_characters_are_distinct():
    assert len(set(TERRAIN_CHARS.values())) == len(TERRAIN_CHARS) == len(TERRAIN_ORDER)
    assert "#" not in TERRAIN_CHARS.values()


def test_any_word_is_a_terrain_and_its_order_is_stated():
    """Terrains are data: a legend may name any word; the order (smoothest first) can be restated."""
    text = ("resolution 0.1\nlegend # obstacle\nlegend g grass\nlegend . carpet\nlegend s sand\ngrid\n"
            "gg#s\n..gs\n")
    m = parse_map(text, source="own.map")
    assert m.terrains == ("carpet", "grass", "sand")  # built-in terrains first, then legend order
    assert parse_map(format_map(m)).terrains == m.terrains
    assert np.array_equal(parse_map(format_map(m)).terrain, m.terrain)
    r = m.with_terrain_order(["sand", "carpet", "grass"])
    assert r.terrains == ("sand", "carpet", "grass")
    names = np.array(m.terrains)[m.terrain]
    assert np.array_equal(np.array(r.terrains)[r.terrain][~m.obstacle], names[~m.obstacle])
    assert r.terrain[0, 3] == 0 and m.terrain[0, 3] == 2                 # the sand cell, re-indexed
    with pytest.raises(ValueError, match="leaves out terrain.*sand"):
        m.with_terrain_order(["carpet", "grass"])
    with pytest.raises(ValueError, match="no model of terrain.*grass"):
        m.terrain_map()


def test_misspelt_shipped_map_lists_the_shipped_maps():
    from rdkbook.planning.maps import resolve_map, shipped_maps

    assert {"example_4x4", "field_20x20"} <= set(shipped_maps())
    assert resolve_map("example_4x4").name == "example_4x4.map"
    with pytest.raises(FileNotFoundError, match="shipped maps: .*example_4x4"):
        resolve_map("exampel_4x4")
