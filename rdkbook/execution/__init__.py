"""Plans executed and checked (paper §V-D): the simulator follows a plan, many times over.

Read in this order:

- :mod:`~rdkbook.execution.execute` — one execution of a plan, and Monte Carlo over many;
- :mod:`~rdkbook.execution.batched` — many executions at once, the robots in one pymunk Space (the same runs);
- :mod:`~rdkbook.execution.results` — the examples' distinct plans and their cached execution studies;
- :mod:`~rdkbook.execution.validation` — every promise held to its executions, plan by plan and piece by piece;
- :mod:`~rdkbook.execution.sensitivity` — how the plans and their calibration depend on the turn rate;
- :mod:`~rdkbook.execution.generalisation` — the same promises on maps nobody tuned for (generated or your own).
- :mod:`~rdkbook.execution.localisation_study` — constant against local buffers and P(S̃) conditioned on σ_loc, executed with the laser localiser (§VI).
- :mod:`~rdkbook.execution.localisation_diagnosis` — where the conditioned promises miss, piece by piece: σ_loc against the localiser's measured error, the levels' promises, each level's promise against executions steered by its own error.
- :mod:`~rdkbook.execution.fingerprint` — how plans execute, as a hash: the key of the execution studies.

The names below are the wing's public face (``from rdkbook.execution import …``); each is loaded from its
module when first used.
"""

from .._face import public_face

_PUBLIC = {
    "execute": ("Execution", "LOCALISATIONS", "execute_segments", "execute_plan", "execute_batch", "monte_carlo"),
    "batched": ("BatchRobot", "rollouts", "half_cycle_rows", "BATCH_KERNELS", "warm_up_batch"),
    "results": (
        "ExamplePlans", "example_plans", "risk_levels", "execution_study", "study_summary",
        "DATA_DIR", "EXECUTION_COLUMNS", "LASER_COLUMNS", "study_key", "simulator_fingerprint", "study_stream",
        "study_run", "study_batch", "STUDY_BATCH_MAX"
    ),
    "validation": (
        "PlanCheck", "PieceCheck", "Piece", "PIECE_KINDS", "AT_RISK_P", "plan_pieces",
        "failed_piece", "TURN_REACH", "piece_checks", "sideways_clearance", "clearance_along", "plan_checks",
        "summarise_checks", "Validation", "validate", "turn_rate_verdicts", "validation_json",
        "json_safe", "rough_length", "TARGETS"
    ),
    "sensitivity": ("TURN_GAITS", "turn_rate_study", "SENSITIVITY_PATH"),
    "localisation_study": (
        "room_and_corridor", "ROOM_START", "ROOM_GOAL", "BufferComparison", "compare_buffers", "room_beside",
        "ROOM_SIZE", "TUNING_MAPS", "HELD_OUT_SEEDS", "STUDY_RUNS", "study_worlds", "study_cache_path",
        "BufferStudy", "buffer_study", "STUDY_MODELS", "validate_conditioned", "LOCALISATION_STUDY_PATH",
        "ConditionedMap", "conditioned_maps"
    ),
    "localisation_diagnosis": ("SIGMA_BANDS", "LocaliserErrors", "localiser_errors", "PieceLevels", "piece_levels",
                               "GaussianCheck", "gaussian_check"),
    "fingerprint": ("executor_fingerprint", "localiser_fingerprint"),
    "generalisation": (
        "DEVELOPMENT_SEEDS", "TEST_SEEDS", "GENERATED_MUS", "MAX_PLANS", "GENERATED_STUDY_PATH",
        "generated_example", "map_example", "chosen_plans", "MapCheck", "MapValidation",
        "validate_maps", "spearman", "spearman_ceiling", "CEILING_DRAWS", "safety_order_violations"
    ),
}

__all__, __getattr__, __dir__ = public_face(__name__, _PUBLIC)
