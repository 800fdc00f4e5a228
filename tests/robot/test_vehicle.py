"""The simulated RDK (paper §II, §III-A/B): calibration, determinism, collisions, bad input."""


import numpy as np
import pytest

from rdkbook.robot.calibration import gaits_report, measure_gait, sweep_gait_sets
from rdkbook.robot.gait import FAST, SLOW, TURN_IN_PLACE, GaitCommand, GaitMode
from rdkbook.robot.terrain import CARPET, ROCKY, TERRAIN_ORDER, TERRAINS, TOUGHEST, Terrain, TerrainMap
from rdkbook.robot.vehicle import RDK, Hexapod, Obstacle, VehicleParams


@pytest.fixture(scope="module")
def report():
    return gaits_report(seed=0)


def test_straight_line_speeds_match_table_i(report):
    assert report["slow"]["speed"] == pytest.approx(0.39, rel=0.05)
    assert report["fast"]["speed"] == pytest.approx(0.62, rel=0.05)


def test_turning_gain_eta_matches_table_i(report):
    assert report["slow"]["eta"] == pytest.approx(2.4, rel=0.15)
    assert report["fast"]["eta"] == pytest.approx(6.45, rel=0.15)


def test_rocky_terrain_slower_close_to_table_ii(report):
    assert report["slow"]["speed_rocky"] < report["slow"]["speed"]
    assert report["fast"]["speed_rocky"] < report["fast"]["speed"]
    assert report["slow"]["speed_rocky"] == pytest.approx(0.356, rel=0.05)
    assert report["fast"]["speed_rocky"] == pytest.approx(0.591, rel=0.05)


def test_smallest_turning_radius_about_one_metre(report):
    for gait in ("slow", "fast"):
        assert 0.9 <= report[gait]["min_turn_radius"] <= 1.3


def test_fig3_sweep_never_turns_tighter_than_0_9_m():
    sweep = sweep_gait_sets()  # the Fig. 3 experiment as `rdkbook reproduce` runs it
    radii = [m.turn_radius for m in sweep]
    assert min(radii) >= 0.9
    assert any(m.speed < 0 for m in sweep) and any(m.speed > 0 for m in sweep)


def test_turn_in_place_turns_on_the_spot(report):
    tip = report["turn_in_place"]
    assert tip["yaw_rate"] > 0.1
    assert tip["drift_per_turn"] < 0.05


def test_turn_in_place_direction():
    left = Hexapod(np.random.default_rng(0))
    right = Hexapod(np.random.default_rng(0))
    for _ in range(8):
        left.half_cycle(GaitCommand(TURN_IN_PLACE, mode=GaitMode.TURN, direction=1))
        right.half_cycle(GaitCommand(TURN_IN_PLACE, mode=GaitMode.TURN, direction=-1))
    assert left.pose[2] > 0.3 and right.pose[2] < -0.3


def test_positive_delta_ts_turns_left_and_backward_walks_backward():
    m = measure_gait(SLOW, 0.05, steps=8)
    assert m.yaw_rate > 0
    m = measure_gait(SLOW, -0.05, steps=8)
    assert m.yaw_rate < 0
    back = measure_gait(FAST, 0.0, direction=-1, steps=8)
    assert back.speed < -0.5


def _run(seed, gait=FAST, half_cycles=12, terrain=ROCKY):
    robot = Hexapod(np.random.default_rng(seed), terrain=terrain)
    for _ in range(half_cycles):
        robot.half_cycle(GaitCommand(gait, 0.02))
    return robot.trajectory().as_array()


def test_same_seed_same_bytes_different_seed_different():
    a, b, c = _run(7), _run(7), _run(8)
    assert a.tobytes() == b.tobytes()
    assert a.tobytes() != c.tobytes()


def test_noise_grows_with_terrain_roughness_and_vanishes_without():
    def spread(terrain, noise=True):
        ys = []
        for seed in range(6):
            robot = Hexapod(np.random.default_rng(seed), terrain=terrain, noise=noise)
            for _ in range(12):
                robot.half_cycle(GaitCommand(FAST))
            ys.append(robot.pose[2])
        return float(np.std(ys))

    assert spread(CARPET, noise=False) < 1e-9
    assert spread(CARPET) < spread(ROCKY)


def test_speed_emerges_from_leg_forces():
    """Starting from rest the body accelerates: its velocity is never set."""
    robot = Hexapod(np.random.default_rng(0), noise=False)
    speeds = []
    for _ in range(6):
        robot.half_cycle(GaitCommand(SLOW))
        speeds.append(robot.velocity_body[0])
    assert speeds[0] < speeds[-1]
    assert 0.2 < speeds[-1] < 0.6


def test_collision_with_obstacle_is_recorded():
    wall = Obstacle.box(1.0, -1.0, 1.2, 1.0)
    robot = Hexapod(np.random.default_rng(0), obstacles=[wall])
    for _ in range(16):
        robot.half_cycle(GaitCommand(FAST))
    assert robot.collided
    first = robot.contacts[0]
    assert 0.5 < first.x + RDK.footprint_length / 2 < 1.1
    assert first.time > 0.5
    clear = Hexapod(np.random.default_rng(0), obstacles=[Obstacle.box(1.0, 1.0, 1.2, 2.0)])
    for _ in range(16):
        clear.half_cycle(GaitCommand(FAST))
    assert not clear.collided


def test_terrain_is_looked_up_under_each_foot():
    # the toughest ground on the left half-plane y > 0, carpet on the right: the robot turns towards
    # the slow side
    codes = np.array([[0], [1]])
    grid = TerrainMap(codes, 200.0, [CARPET, TOUGHEST], origin=(-100.0, -200.0))
    assert grid.at(0.0, 0.5).name == "toughest" and grid.at(0.0, -0.5).name == "carpet"
    robot = Hexapod(np.random.default_rng(0), terrain=grid, noise=False)
    for _ in range(16):
        robot.half_cycle(GaitCommand(SLOW))
    uniform = Hexapod(np.random.default_rng(0), terrain=CARPET, noise=False)
    for _ in range(16):
        uniform.half_cycle(GaitCommand(SLOW))
    # left feet slower on rocks: the robot veers left of the all-carpet run
    assert robot.pose[2] - uniform.pose[2] > 5e-3


def test_six_terrains_graded():
    assert TERRAIN_ORDER == ("carpet", "rocky", "easy", "tough", "tougher", "toughest")
    graded = [TERRAINS[n] for n in ("easy", "tough", "tougher", "toughest")]
    for a, b in zip(graded, graded[1:]):
        assert b.noise > a.noise and b.traction < a.traction and b.resistance > a.resistance
    assert ROCKY.noise > CARPET.noise and ROCKY.traction < CARPET.traction


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(mass=0.0), "mass"),
        (dict(leg_length=-0.1), "leg_length"),
        (dict(leg_length=0.3), "footprint length"),
        (dict(dt=float("nan")), "dt"),
        (dict(log_interval=0.013), "log_interval"),
        (dict(rolling_resistance=-1.0), "rolling_resistance"),
    ],
)
def test_bad_vehicle_parameters(kwargs, message):
    with pytest.raises(ValueError, match=message):
        VehicleParams(**kwargs)


def test_bad_inputs():
    with pytest.raises(TypeError, match="Generator"):
        Hexapod(42)
    with pytest.raises(ValueError, match="start"):
        Hexapod(np.random.default_rng(0), start=(0.0, float("nan"), 0.0))
    with pytest.raises(ValueError, match="traction"):
        Terrain("mud", traction=0.0, resistance=1.0, noise=0.1, colour="#000000")
    with pytest.raises(ValueError, match="at least 3"):
        Obstacle(((0, 0), (1, 1)))
    with pytest.raises(ValueError, match="codes"):
        TerrainMap(np.array([[0, 3]]), 0.05, [CARPET])
    with pytest.raises(ValueError, match="duration"):
        Hexapod(np.random.default_rng(0)).stand(0.0123)


def test_remembered_gait_measurements_are_keyed_by_every_argument():
    import dataclasses

    from rdkbook.robot.calibration import _measure_gait

    base = dict(delta_ts=0.05, direction=1, steps=4, seed=3, runs=1)
    first = measure_gait(SLOW, **base)
    assert measure_gait(SLOW, **base) is first                       # remembered
    assert first == _measure_gait.__wrapped__(SLOW, 0.05, 1, CARPET, 4, 3, 1, RDK, True)
    variants = [measure_gait(FAST, **base), measure_gait(SLOW, **{**base, "delta_ts": -0.05}),
                measure_gait(SLOW, **{**base, "direction": -1}), measure_gait(SLOW, **base, terrain=ROCKY),
                measure_gait(SLOW, **{**base, "steps": 5}), measure_gait(SLOW, **{**base, "seed": 4}),
                measure_gait(SLOW, **{**base, "runs": 2}), measure_gait(SLOW, **base, noise=False),
                measure_gait(SLOW, **base, params=dataclasses.replace(RDK, mass=5.0))]
    for v in variants:
        assert (v.speed, v.yaw_rate) != (first.speed, first.yaw_rate)


def test_gait_measurements_are_remembered_on_disk_keyed_by_the_simulator_source(tmp_path, monkeypatch):
    import json

    from rdkbook.robot import calibration

    monkeypatch.setenv("RDKBOOK_CACHE_DIR", str(tmp_path))
    calibration._measure_gait.cache_clear()
    first = measure_gait(SLOW, 0.03, steps=3, seed=11)
    files = list((tmp_path / "gait-measurements").glob("*.json"))
    assert len(files) == 1 and not list(tmp_path.rglob("*.tmp"))
    # a new process (here: a cleared memory) reads the file instead of simulating
    files[0].write_text(json.dumps({"speed": 9.0, "yaw_rate": 1.0}))
    calibration._measure_gait.cache_clear()
    assert measure_gait(SLOW, 0.03, steps=3, seed=11).speed == 9.0
    # another simulator (its source changed) does not see it
    calibration._measure_gait.cache_clear()
    monkeypatch.setattr(calibration, "_simulator_behaviour_key", lambda: "another simulator")
    again = measure_gait(SLOW, 0.03, steps=3, seed=11)
    assert again == first and len(list((tmp_path / "gait-measurements").glob("*.json"))) == 2
    # a broken file is measured again; an empty RDKBOOK_CACHE_DIR remembers nothing on disk
    for f in (tmp_path / "gait-measurements").glob("*.json"):
        f.write_text("not json")
    calibration._measure_gait.cache_clear()
    assert measure_gait(SLOW, 0.03, steps=3, seed=11) == first
    monkeypatch.setenv("RDKBOOK_CACHE_DIR", "")
    assert calibration.gait_cache_dir() is None
    calibration._measure_gait.cache_clear()
