"""The README's gallery animation: one executed run of each of Example 3's plans (§V-D, Fig. 9).

The frames are drawn by :func:`rdkbook.plots.run_frames` and written by :func:`rdkbook.plots.save_gif`;
this module only chooses what to show: the example's high-, medium- and low-risk plans
(:func:`rdkbook.execution.results.risk_levels`), each executed with its Monte Carlo study's seeds.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["write_example_3_gif"]


def write_example_3_gif(outdir: str | Path = "figures", seed: int = 0, run: int = 0, *, fps: float = 8.0,
                        speedup: float = 3.0, dpi: int = 80) -> Path:
    """Write ``outdir/example_3_run.gif``: run ``run`` of Example 3's high-, medium- and low-risk plans.

    The plans are those of :func:`rdkbook.execution.results.example_plans` on :func:`rdkbook.planning.examples.example_3`
    and :func:`rdkbook.execution.results.risk_levels`; run ``r`` of plan ``i`` is executed with the Monte Carlo
    study's seeds (``seed + 1000 i``, run ``r``), so it is a row of ``data/executions_example_3.csv``.
    Returns the path written.
    """
    import matplotlib.pyplot as plt

    from ..execution.execute import execute_plan
    from ..execution.results import example_plans, risk_levels
    from ..planning.examples import example_3
    from ..plots import run_frames, save_gif

    plans = example_plans(example_3())
    ex = plans.example
    levels = risk_levels(plans)
    runs = [execute_plan(plans.plans[i], ex.world, seed=seed + 1000 * i, run=run,
                         localisation_sigma=ex.localisation_sigma) for i in levels.values()]
    fig, ax = plt.subplots(figsize=(7, 6), dpi=dpi)
    frame, times = run_frames(ax, ex.world, [plans.plans[i] for i in levels.values()], [e.trajectory for e in runs],
                              labels=[f"({k + 1}) {risk} risk" for k, risk in enumerate(levels)],
                              collided=[e.collided for e in runs], fps=fps, speedup=speedup,
                              title=f"Example 3, run {run} of each plan (5 cm localisation error): ")
    fig.tight_layout()
    try:
        return save_gif(fig, frame, times, Path(outdir) / "example_3_run.gif", fps)
    finally:
        plt.close(fig)
