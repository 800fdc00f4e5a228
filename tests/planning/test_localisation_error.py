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
    # a pillar in the open room localises its surroundings: the room with and without it on a 10 cm
    # grid (every wall and the pillar lie on it; an eighth of the 5 cm grid's work, a quarter of the
    # cells and each beam half as many), where the bound is the 5 cm grid's to within 4 % in the
    # middle, the corridor and beside the wall (0.0486, 0.0079, 0.0217 m against 0.0489, 0.0080, 0.0217)
    coarse = [map_from_boxes(12.0, 9.0, 0.1, ("carpet",), WALLS + pillars, name="room")
              for pillars in ([], [(4.8, 5.2, 4.8, 5.2)])]
    without, with_pillar = (localisation_error_map(m, cache=False).at(4.5, 4.5) for m in coarse)
    assert without == pytest.approx(middle, rel=0.05)
    assert with_pillar < 0.5 * without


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


def test_a_map_being_computed_elsewhere_is_waited_for_and_read_not_computed_again(cache, monkeypatch):
    """Two processes asking for one map at once (two notebooks, two test workers) compute it once: while
    another holds the map's lock, a call waits, then reads what the other wrote.  Here the test holds the
    lock, the call (in a thread) has looked in the cache and found nothing, the test writes the map and
    lets go: the call returns what was written, and never computed it.  Without the lock it would have
    gone on to compute as soon as it found nothing."""
    import fcntl
    import threading

    from rdkbook.planning import localisation_error as module

    small = map_from_boxes(3.0, 2.0, 0.05, ("carpet",), [(1.0, 1.2, 0.0, 1.0)])
    computed = localisation_error_map(small)              # the cache's file for this map
    (written,) = cache.glob("*.npy")
    written.unlink()
    computing, looked = [], threading.Event()
    remembered = module._remembered

    def look(*args):
        found = remembered(*args)
        looked.set()
        return found

    monkeypatch.setattr(module, "_remembered", look)
    monkeypatch.setattr(module, "expected_errors", lambda *a, **k: computing.append(1) or np.ones((HEADINGS, *small.shape)))
    result = []
    with open(written.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)                 # another process computing this map
        caller = threading.Thread(target=lambda: result.append(localisation_error_map(small)))
        caller.start()
        assert looked.wait(60)                           # it found nothing in the cache
        caller.join(0.5)
        assert caller.is_alive() and computing == []     # and waits instead of computing
        np.save(written, np.full_like(computed.by_heading, 0.123))
    caller.join(60)
    assert not caller.is_alive() and computing == []
    assert result[0].at(2.0, 1.5) == pytest.approx(0.123)


def test_the_bound_agrees_with_the_particle_filter(room_error):
    check = check_against_localiser(ROOM, room_error, samples=16, repeats=3)
    assert check.log_correlation > 0.6
    assert 0.6 < check.rms_ratio < 1.6


def test_a_local_margin_buffers_little_by_walls_and_more_in_the_open(room_error):
    from rdkbook.planning.localisation_error import buffered_map, local_margin

    margin = local_margin(room_error, k=2.0)
    assert margin[90, 90] > 0.05                         # more than the constant 5 cm in the open middle
    assert margin[int(4.5 / 0.05), int(4.5 / 0.05)] == pytest.approx(2 * np.nanmax(room_error.sigma[85:95, 85:95]),
                                                                     rel=0.01)
    pillar = map_from_boxes(12.0, 9.0, 0.05, ("carpet",), WALLS + [(3.0, 3.2, 4.4, 4.6)])
    buffered = buffered_map(pillar, "local", k=2.0, error_map=room_error)
    constant = buffered_map(pillar, "constant")
    grown = lambda m: int(m.obstacle.sum() - pillar.obstacle.sum())  # noqa: E731
    # the corridor's walls grow less than by 5 cm, the whole map's walls grow by less in total
    corridor_rows = slice(int(3.9 / 0.05) - 3, int(5.1 / 0.05) + 3)
    assert buffered.obstacle[corridor_rows, 190:230].sum() < constant.obstacle[corridor_rows, 190:230].sum()
    assert 0 < grown(buffered) < grown(constant)
    with pytest.raises(ValueError, match="shape"):
        pillar.inflated(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="buffer='wide'"):
        buffered_map(pillar, "wide")
