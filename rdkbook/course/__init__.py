"""The course around the paper (§V and the notebooks): analyses, widgets, the reproduction.

- :mod:`~rdkbook.course.analysis` — analyses the notebooks show (wall gaps, corner strays, calibration tables);
- :mod:`~rdkbook.course.widgets` — sliders and live views for JupyterLab;
- :mod:`~rdkbook.course.reproduction` — ``rdkbook reproduce``: every figure and number beside the paper's;
- :mod:`~rdkbook.course.prose` — the notebooks' longer paragraphs, rendered from computed numbers;
- :mod:`~rdkbook.course.promises` — notebook 08's paragraphs: the plans' promises against their executions;
- :mod:`~rdkbook.course.fixes` — what each fix of the first, literal model is worth (notebook 08);
- :mod:`~rdkbook.course.story` — the paper's story of Figs. 7 and 9: which computed plan is which of the paper's;
- :mod:`~rdkbook.course.localisation` — chapter 10's buffer study as a table and a paragraph, and where the conditioned promises miss;
- :mod:`~rdkbook.course.gallery` — the README's animation;
- :mod:`~rdkbook.course.regeneration` — ``rdkbook regenerate``: every shipped data file rewritten from the code;
- :mod:`~rdkbook.course.student_copy` — ``rdkbook course DIR``: a student's own copy of the notebooks.

The names below are the wing's public face (``from rdkbook.course import …``); each is loaded from its
module when first used.
"""

from .._face import public_face

_PUBLIC = {
    "analysis": (
        "WallGap", "wall_gaps", "gap_of", "calibration_table", "TurnEstimate",
        "turn_beyond_theta_max", "corner_overshoot", "turn_stray", "corner_side"
    ),
    "widgets": (
        "MU_MIN", "MU_MAX", "STYLE", "SLIDER_WIDTH", "mu_slider", "float_slider", "int_slider",
        "run_picker", "choice", "toggle", "show", "render_outputs", "gait_explorer",
        "simulate_command", "noise_explorer", "watch_run"
    ),
    "reproduction": ("Row", "STEPS", "reproduce", "format_rows"),
    "story": (
        "STORY_MODEL", "FIG7_PLANS", "FIG9_PLANS", "PlanFeatures", "openings", "opening_of", "slow_in_opening",
        "smallest_clearance", "features", "fig7_indices", "fig9_indices", "fig7_story", "fig9_story", "paper_story",
        "FIG7_WORDS", "FIG9_WORDS", "describe_fig7", "describe_fig9", "PAPER_FIG9_TIMES", "TimeBudget",
        "time_budget", "describe_paper_times", "rocky_stretch", "describe_fig9_map"
    ),
    "prose": ("corners", "describe_map", "describe_plans", "describe_free_turns", "FIG9_WORDS_SHORT",
              "describe_risk_levels", "describe_corner_sides", "describe_approximations", "describe_graded_terrains"),
    "promises": ("describe_fig9_match", "buffer_comparison", "describe_buffer", "describe_validation", "describe_pieces", "describe_fronts",
                 "describe_turn_rates"),
    "fixes": ("describe_fixes",),
    "gallery": ("write_example_3_gif",),
    "regeneration": ("regenerate", "LASER_TERRAINS"),
    "student_copy": ("COURSE_DIR", "CourseCopy", "course_files", "copy_course"),
    "localisation": ("buffer_study_table", "describe_conditioned", "piece_levels_table", "describe_diagnosis"),
    "report": ("validation_table", "describe_generalisation", "worst_pieces", "misses_by_kind", "map_plans_table",
               "NEVER_P", "describe_log_error", "Dominated", "dominated_plans", "describe_dominated"),
}

__all__, __getattr__, __dir__ = public_face(__name__, _PUBLIC)
