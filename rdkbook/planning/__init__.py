"""The planner (paper §IV-A/C): maps, the (x, y, θ) lattice, the heuristic and ARA*.

Read in this order — the readable reference first:

- :mod:`~rdkbook.planning.search` — ARA*, generic and line by line (the course's centrepiece);
- :mod:`~rdkbook.planning.lattice` — the eager lattice: headings, primitives, the footprint's
  configuration space and clearance δ, edge costs J(μ) for every edge at once;
- :mod:`~rdkbook.planning.maps` — maps: the text format, obstacles and terrain, the shipped maps;
- :mod:`~rdkbook.planning.heuristic` — the 2-D Dijkstra heuristic from the goal;
- :mod:`~rdkbook.planning.planner` — :class:`Planner` and :func:`plan`: map, robot, model and μ together;
- :mod:`~rdkbook.planning.lines` — a plan as the lines its controllers follow;
- :mod:`~rdkbook.planning.examples` — the paper's three planning problems and their μ sweeps (§V);
- :mod:`~rdkbook.planning.generated` — paper-style maps drawn from a seed: a test set nobody tuned on;
- :mod:`~rdkbook.planning.lazy`, :mod:`~rdkbook.planning.fastsearch` — the default engine: the same
  lattice built lazily and the same ARA* compiled (its kernels, ``_kernels``, are private), proven
  equal to the reference.
- :mod:`~rdkbook.planning.fingerprint` — how the planner plans, as a hash (a cache key).
- :mod:`~rdkbook.planning.localisation_error` — σ_loc(x, y), the laser localiser's expected error
  cell by cell (beyond the paper, its §VI), for a buffer that depends on where the robot is.
- :mod:`~rdkbook.planning.localised_planner` — a planner that prices every segment with P(S̃)
  conditioned on σ_loc where it runs (beyond the paper, its §VI).

The names below are the wing's public face (``from rdkbook.planning import …``); each is loaded from its
module when first used.
"""

from .._face import public_face

_PUBLIC = {
    "search": ("Solution", "arastar", "arastar_ids", "MAX_SEARCHES", "MIN_EPS_STEP"),
    "lattice": (
        "N_HEADINGS", "HEADING_VECTORS", "HEADING_ANGLES", "TURN_IN_PLACE_RATE", "TURN_CONTROLLER",
        "STRAIGHT", "TURN", "CORNER", "Footprint", "POINT", "RDK_FOOTPRINT", "footprint_kernel",
        "footprint_kernels", "swept_kernel", "supercover", "ConfigurationSpace", "configuration_space", "clearance_of",
        "corner_turn_log_p", "turn_risk", "TURN_CLEARANCE_REACH", "turn_d2_cap", "turn_d2_cap_of", "LatticeParams", "Lattice",
        "EdgeCosts", "build_lattice", "nearest_heading", "state_id", "state_of", "state_pose"
    ),
    "maps": (
        "Map", "TERRAIN_CHARS", "OBSTACLE_CHAR", "MAP_DIR", "TERRAIN_NAME", "shipped_maps",
        "resolve_map", "parse_map", "format_map", "load_map", "save_map", "map_from_boxes",
        "example_map", "field_map", "EXAMPLE_START", "EXAMPLE_GOAL", "FIELD_START", "FIELD_GOAL",
        "write_example_maps"
    ),
    "heuristic": (
        "NEIGHBOURS_16", "NEIGHBOURS_8", "cell_rates", "grid_graph", "heuristic_grid", "RELAX_CELLS",
        "relaxed_distances", "turn_bound", "lattice_heuristic"
    ),
    "planner": (
        "Segment", "Plan", "Planner", "plan", "parse_pose", "terrain_roughness", "order_terrains",
        "ROUGHNESS_DELTAS", "synthetic_model", "default_model", "ENGINES", "AUTO_EAGER_CELLS",
        "engine_for", "PLAN_KERNELS", "kernels_cold", "warm_up"
    ),
    "lines": ("plan_lines", "plan_segments"),
    "localisation_error": (
        "LEAD_IN", "HEADINGS", "BUFFER_K", "LocalisationErrorMap", "localisation_error_map",
        "localisation_cache_dir", "local_margin", "buffered_map", "BUFFERS", "check_against_localiser",
        "LocaliserCheck"
    ),
    "localised_planner": ("BAND_SIGMAS", "band_of", "band_terrain", "banded_map", "banded_model", "segment_sigmas",
                          "LevelPromises", "LocalisedPlanner"),
    "generated": ("GeneratedMap", "LAYOUTS", "generate"),
    "examples": (
        "Example", "MODELS", "as_model", "example_1", "example_2", "example_3", "EXAMPLES",
        "MU_SWEEP", "sweep", "distinct_plans", "motion", "walking_time", "turning_time", "corner_turning_time",
        "crossing", "slow_length"
    ),
    "lazy": ("LazyLattice", "CostTable", "build_lazy_lattice"),
    "fastsearch": ("SearchSpace", "arastar_lazy"),
    "fingerprint": ("planner_fingerprint", "CANONICAL_MUS", "promise_fingerprint"),
    "promise": (
        "SIDE_REACH", "SIDE_STEP", "HAZARD_STEP", "TURNED", "sideways_room", "replay_turn", "arrival_offsets",
        "window_survival", "CHAIN_TRIALS_GAP", "chain_weight", "CHAINED", "LONG_ARC_AFTER",
        "ARC_TRIALS_EARLIER", "long_arc_weight", "chain_depth_weight", "transient_mixture", "EXIT_RUNS",
        "turn_collisions", "APPROACH", "APPROACH_STEP", "approach_collisions", "Piece", "LineStart", "line_starts", "promise_pieces", "promised_turns",
        "promised_segments"
    ),
}

__all__, __getattr__, __dir__ = public_face(__name__, _PUBLIC)
