"""σ_loc(x, y): the open middle of a room is where the laser localises worst, the bound agrees with
the particle filter, and the maps are cached by content outside data/."""

from __future__ import annotations

import numpy as np
import pytest

from rdkbook.planning.localisation_error import (HEADINGS, check_against_localiser, localisation_cache_dir,
                                                 localisation_error_map)
from rdkbook.planning.maps import map_from_boxes

#: An open 9 × 9 m room, a 1.2 m corridor leaving it to the right.
WALLS = [(9.0, 12.0, 0.0, 3.9), (9.0, 12.0, 5.1, 9.0)]
ROOM = map_from_boxes(12.0, 9.0, 0.05, ("carpet",), WALLS, name="room")


@pytest.fixture(scope="module")
def room_error():
    return localisation_error_map(ROOM, cache=False)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("RDKBOOK_CACHE_DIR", str(tmp_path))
    return tmp_path / "localisation-error"


def test_the_open_middle_glows_and_the_corridor_stays_dark(room_error):
    e = room_error
    middle, corridor, by_wall = e.at(4.5, 4.5), e.at(10.5, 4.5), e.at(4.5, 0.6)
    assert middle > 4 * corridor and middle > 1.5 * by_wall
    assert 0.0 < corridor < 0.02 and middle > 0.03
    assert np.isnan(e.at(10.5, 1.0))                    # inside the corridor's wall
    assert e.by_heading.shape == (HEADINGS, *ROOM.shape)
    # a pillar in the open room localises its surroundings
    pillar = map_from_boxes(12.0, 9.0, 0.05, ("carpet",), WALLS + [(4.8, 5.2, 4.8, 5.2)], name="pillar")
    assert localisation_error_map(pillar, cache=False).at(4.5, 4.5) < 0.5 * middle


def test_cached_by_content_outside_data(cache):
    small = map_from_boxes(3.0, 2.0, 0.05, ("carpet",), [(1.0, 1.2, 0.0, 1.0)])
    first = localisation_error_map(small)
    files = sorted(cache.glob("*.npy"))
    assert len(files) == 1
    np.save(files[0], np.full_like(first.by_heading, 0.123))   # what the cache holds is what is read
    assert localisation_error_map(small).at(2.0, 1.5) == pytest.approx(0.123)
    same_content = map_from_boxes(3.0, 2.0, 0.05, ("carpet", "rocky"), [(1.0, 1.2, 0.0, 1.0)],
                                  [("rocky", (2.0, 2.5, 1.0, 1.5))], name="other name")
    assert localisation_error_map(same_content).at(2.0, 1.5) == pytest.approx(0.123)   # terrain does not matter
    moved = map_from_boxes(3.0, 2.0, 0.05, ("carpet",), [(1.0, 1.2, 0.0, 1.2)])
    assert localisation_error_map(moved).at(2.0, 1.5) != pytest.approx(0.123)
    assert len(list(cache.glob("*.npy"))) == 2
    assert localisation_cache_dir() == cache


def test_the_bound_agrees_with_the_particle_filter(room_error):
    check = check_against_localiser(ROOM, room_error, samples=16, repeats=3)
    assert check.log_correlation > 0.6
    assert 0.6 < check.rms_ratio < 1.6
