"""The RDK, simulated (paper §III): its gait, the ground it walks on, its body and its controllers.

Read in this order:

- :mod:`~rdkbook.robot.gait` — the Buehler clock of each leg, the tripods, turning by Δts, Table I (§III-B);
- :mod:`~rdkbook.robot.terrain` — the terrains ρ (carpet and rocky of §III-D, easy … toughest of §V-C);
- :mod:`~rdkbook.robot.vehicle` — the planar pymunk hexapod: legs push the body, footfall noise (§II);
- :mod:`~rdkbook.robot.controller` — the hybrid line-following controllers of eq. 2 and the plan follower (§III-C);
- :mod:`~rdkbook.robot.calibration` — measuring speed, η and the turning radius (Table I, Fig. 3).
- :mod:`~rdkbook.robot.laser` — the Hokuyo URG-04LX range-finder, ray-cast on an occupancy grid (§V-D);
- :mod:`~rdkbook.robot.localiser` — Monte Carlo localisation with it, at 10 Hz inside executions (§V-D, §VI).
- :mod:`~rdkbook.robot.fingerprint` — how the robot behaves, as a hash: the key of caches of simulated results.

The names below are the wing's public face (``from rdkbook.robot import …``); each is loaded from its
module when first used.
"""

from .._face import public_face

_PUBLIC = {
    "gait": (
        "GaitParams", "GaitMode", "GaitCommand", "SLOW", "FAST", "TURN_IN_PLACE", "TABLE_I",
        "PAPER_TABLE_I", "LEFT_LEGS", "TRIPOD_A", "leg_angle", "leg_rate", "in_stance",
        "side_stance_times", "half_cycle_schedule"
    ),
    "terrain": (
        "Terrain", "CARPET", "ROCKY", "EASY", "TOUGH", "TOUGHER", "TOUGHEST", "TERRAINS",
        "TERRAIN_ORDER", "terrain_by_name", "TerrainMap"
    ),
    "vehicle": ("VehicleParams", "RDK", "Obstacle", "Contact", "Trajectory", "Hexapod"),
    "controller": (
        "LineController", "Localisation", "LOCALISATION_SIGMA", "SLOW_CONTROLLER",
        "FAST_CONTROLLER", "CONTROLLERS", "controller_by_name", "Segment", "line_errors",
        "SegmentRun", "follow_line", "follow_line_decisions", "landing_step", "LANDING_HORIZON", "PlanRun",
        "follow_segments", "follow_segments_decisions"
    ),
    "calibration": (
        "GaitMeasurement", "TurnInPlaceMeasurement", "measure_gait", "measure_eta",
        "measure_turn_in_place", "min_turn_radius", "sweep_gait_sets", "SWEEP_GAITS", "gaits_report"
    ),
    "laser": ("RangeFinder", "URG_04LX", "true_ranges", "scan", "readings", "MISS_FACE"),
    "localiser": (
        "FIELD_SUBDIVISION", "LocaliserParams", "MonteCarloLocaliser", "LocalisationLog", "LaserLocalisation",
        "likelihood_field", "odometry_increment", "compose", "StraightWalk", "expected_errors", "measured_errors"
    ),
    "fingerprint": ("robot_fingerprint", "digest_rollout"),
}

__all__, __getattr__, __dir__ = public_face(__name__, _PUBLIC)
