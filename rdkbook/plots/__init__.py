"""Figure helpers.  Every function draws on an ``ax=`` it is given and returns the artists it made;
only this package imports matplotlib (computation never does)."""

from .animation import animate_runs, leg_pose, run_frames, save_gif
from .examples import (plot_calibration, plot_contacts, plot_executions, plot_pareto, plot_plans_panel,
                       plot_time_probability, plot_validated_front)
from .gait import plot_leg_angles, plot_leg_trajectory
from .localisation import plot_localisation_error, plot_particles, plot_scan
from .motion import plot_achievable_motion, plot_path
from .planning import (
    map_image,
    plot_anytime,
    plot_expanded,
    plot_field,
    plot_footprint_kernel,
    plot_map,
    plot_plan,
    plot_plans_compared,
    plot_primitives,
    plot_segment_numbers,
    terrain_colours,
)
from .robot import draw_robot, draw_snapshots
from .structure import plot_control_structure
from .success import plot_chain_check, plot_corridor, plot_cost_vs_clearance, plot_length_check, plot_success_curve
from .tracking import plot_line_following_geometry, plot_runs, plot_step_response

__all__ = [
    "animate_runs",
    "run_frames",
    "save_gif",
    "leg_pose",
    "plot_plans_panel",
    "plot_time_probability",
    "plot_executions",
    "plot_calibration",
    "plot_pareto",
    "plot_validated_front",
    "plot_contacts",
    "plot_control_structure",
    "plot_leg_angles",
    "plot_leg_trajectory",
    "plot_achievable_motion",
    "plot_path",
    "draw_robot",
    "draw_snapshots",
    "plot_line_following_geometry",
    "plot_runs",
    "plot_step_response",
    "plot_corridor",
    "plot_success_curve",
    "plot_cost_vs_clearance",
    "plot_length_check",
    "plot_chain_check",
    "map_image",
    "plot_map",
    "plot_plan",
    "plot_plans_compared",
    "plot_primitives",
    "plot_segment_numbers",
    "terrain_colours",
    "plot_footprint_kernel",
    "plot_field",
    "plot_expanded",
    "plot_anytime",
    "plot_localisation_error",
    "plot_scan",
    "plot_particles",
]
