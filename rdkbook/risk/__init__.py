"""From trials to probabilities (paper §III-D, §IV-B): how likely the robot is to stay clear.

Read in this order:

- :mod:`~rdkbook.risk.trials` — the characterisation runs and their table (§III-D, Table II, Fig. 4);
- :mod:`~rdkbook.risk.corridor` — what the corridor of Fig. 5 means for a rectangle whose heading wobbles;
- :mod:`~rdkbook.risk.success` — P(S̃(L); δ) with its intervals, eq. 8 and the cost J of eq. 9 (§IV-B/C, Fig. 6);
- :mod:`~rdkbook.risk.turn_file` — a success table's turn paths read without pandas, a group at a time;
- :mod:`~rdkbook.risk.csv_bytes` — a plain success table's columns read with numpy over its bytes;
- :mod:`~rdkbook.risk.table_cache` — what was read from a table and its turn paths, kept between processes;
- :mod:`~rdkbook.risk.approximations` — checks of eqs. 5–8 against direct estimates.
- :mod:`~rdkbook.risk.localised_success` — P(S̃) of trials steered with several localisation errors,
  interpolated in log σ (beyond the paper, its §VI).
- :mod:`~rdkbook.risk.fingerprint` — how trials become probabilities, as a hash (a cache key).

The names below are the wing's public face (``from rdkbook.risk import …``); each is loaded from its
module when first used.
"""

from .._face import public_face

_PUBLIC = {
    "trials": (
        "COLUMNS", "TrialSpec", "run_trial", "characterize", "validate_trials", "read_trials",
        "write_trials", "summarize_trials", "PAPER_TABLE_II", "DEFAULT_TRIALS_PATH",
        "MAX_PLAUSIBLE_SPEED", "representative_runs", "offset_trial", "PROTOCOLS", "RUN_UP",
        "CORNER_OFFSETS", "steady_runs", "switched_from", "CHAIN_GAP", "CORNER_PROTOCOLS",
        "entered_from", "ENTER_CELL"
    ),
    "corridor": ("point_polygon_distance", "CorridorRun", "corridor_example"),
    "success": (
        "SuccessModel", "SegmentCosts", "segment_costs", "check_mu", "Sections", "cut_sections",
        "raw_success", "DELTA_GRID", "JSON_DELTAS", "DEFAULT_SUCCESS_PATH", "SUCCESS_COLUMNS",
        "clopper_pearson", "isotonic_increasing", "fit_success_curve", "SuccessEstimate",
        "estimate_success", "write_success", "read_success", "load_success_model",
        "trajectory_success", "controller_crossover", "corner_transient", "turn_end",
        "SECTION_STARTS", "SIDED_STARTS", "SIDED_GRID", "SIDED_SUFFIX", "lateral_reach",
        "sided_counts", "fit_sided_surface", "TURN_PATH_COLUMNS", "turns_path", "TURN_STARTS",
        "TurnPaths", "PATH_STARTS", "CORNER_KINDS", "LINE_TRANSIENTS", "sorted_unique"
    ),
    "turn_file": ("TurnFile", "NAME_COLUMNS", "NUMBER_COLUMNS"),
    "csv_bytes": ("plain_columns", "byte_lines", "field_commas", "distinct_fields", "byte_words", "same_as_previous",
                  "NUMBER_BYTES"),
    "table_cache": ("table_cache_dir", "cache_key", "recall", "remember"),
    "approximations": ("length_scaling_check", "chain_check", "approximation_discrepancies", "CHECK_DELTAS"),
    "fingerprint": ("risk_fingerprint", "digest_frame"),
    "localised_success": ("LOCALISATION_LEVELS", "SHIPPED_LEVEL", "LASER_TRIAL_TERRAINS", "level_table", "level_trials",
                          "regenerate_levels", "LocalisedSuccess", "load_localised_success", "interpolation_weights",
                          "monotone_in_sigma"),
}

__all__, __getattr__, __dir__ = public_face(__name__, _PUBLIC)
