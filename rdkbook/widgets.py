"""Interactive views for the notebooks (ipywidgets + matplotlib inline).

Each factory returns the ``ipywidgets`` object that ``interact`` builds; sliders use
``continuous_update=False`` so a view redraws once when the slider is released.  The computation
behind every view is an ordinary :mod:`rdkbook` function.
"""

from __future__ import annotations

import numpy as np

from .gait import SLOW, GaitCommand, GaitParams

__all__ = ["gait_explorer", "simulate_command", "noise_explorer"]


def simulate_command(command: GaitCommand, duration: float, *, terrain=None, seed: int = 0, noise: bool = True):
    """Run the robot from rest under a fixed command for about ``duration`` seconds.

    Returns
    -------
    (Hexapod, list of (pose, leg angles, stance flags))
        The robot after the run and snapshots of its legs at every half-cycle instant.
    """
    from .gait import half_cycle_schedule
    from .terrain import CARPET
    from .vehicle import Hexapod

    robot = Hexapod(np.random.default_rng(seed), terrain=terrain or CARPET, noise=noise)
    snapshots = []
    n = max(1, int(round(duration / (command.gait.period / 2))))
    for _ in range(n):
        schedule = half_cycle_schedule(command, robot.phase, robot.params.dt)
        snapshots.append((robot.pose, schedule.angle[0], schedule.stance[0]))
        robot.half_cycle(command)
    return robot, snapshots


def gait_explorer(base: GaitParams = SLOW):
    """Sliders for ``φs, φ0, tc, ts`` and ``Δts``: the leg angles (Fig. 2) and the motion they make.

    Left: leg angle against time for both tripods (left and right legs differ when ``Δts ≠ 0``).
    Right: 4 s of simulated walking from rest, the robot drawn with its legs every second.
    """
    import ipywidgets as w
    import matplotlib.pyplot as plt

    from .plots import draw_robot, plot_leg_angles, plot_path

    def view(stance_angle=base.stance_angle, leg_offset=base.leg_offset, period=base.period,
             stance_time=base.stance_time, delta_ts=0.0):
        try:
            gait = GaitParams("custom", stance_time, period, stance_angle, leg_offset)
            command = GaitCommand(gait, delta_ts)
        except ValueError as exc:
            print(f"invalid gait: {exc}")
            return
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.2), gridspec_kw={"width_ratios": [1.4, 1]})
        plot_leg_angles(a1, gait, delta_ts=delta_ts)
        robot, snaps = simulate_command(command, 4.0)
        plot_path(a2, robot.trajectory(), label="body centre")
        every = max(1, int(round(1.0 / (period / 2))))
        for pose, angles, stance in snaps[::every] + [snaps[-1]]:
            draw_robot(a2, pose, leg_angles=angles, stance=stance, alpha=0.8)
        v, _, omega = robot.velocity_body
        a2.set_title(f"4 s from rest: v = {v:.2f} m/s, ω = {omega:.2f} rad/s")
        a2.set_xlabel("x [m]")
        a2.set_ylabel("y [m]")
        a2.margins(0.15)
        plt.show()

    sliders = dict(
        stance_angle=w.FloatSlider(value=base.stance_angle, min=0.3, max=2.0, step=0.05, description="φs [rad]", continuous_update=False),
        leg_offset=w.FloatSlider(value=base.leg_offset, min=-0.6, max=0.6, step=0.05, description="φ0 [rad]", continuous_update=False),
        period=w.FloatSlider(value=base.period, min=0.3, max=1.0, step=0.05, description="tc [s]", continuous_update=False),
        stance_time=w.FloatSlider(value=base.stance_time, min=0.1, max=0.8, step=0.01, description="ts [s]", continuous_update=False),
        delta_ts=w.FloatSlider(value=0.0, min=-0.15, max=0.15, step=0.01, description="Δts [s]", continuous_update=False),
    )
    return w.interactive(view, **sliders)


def noise_explorer(seeds: int = 10):
    """Sliders for the controller's gait and the terrain: ``seeds`` open-loop runs of 2 m each.

    Shows the paper's point (§II) that the same command spreads differently with the gait (κ) and
    the terrain (ρ): noise ``v(κ, ρ, u)``.
    """
    import ipywidgets as w
    import matplotlib.pyplot as plt

    from .gait import TABLE_I
    from .plots import plot_path
    from .terrain import TERRAIN_ORDER, terrain_by_name

    def view(gait="slow", terrain="carpet"):
        g = TABLE_I[gait]
        fig, ax = plt.subplots(figsize=(8, 3.5))
        ends = []
        for seed in range(seeds):
            duration = 2.0 / {"slow": 0.39, "fast": 0.62}[gait]
            robot, _ = simulate_command(GaitCommand(g), duration, terrain=terrain_by_name(terrain), seed=seed)
            plot_path(ax, robot.trajectory(), color="tab:red" if gait == "fast" else "tab:blue", lw=0.8)
            ends.append(robot.pose)
        spread = np.std([e[1] for e in ends])
        ax.set_title(f"{seeds} open-loop runs, {gait} gait on {terrain}: lateral spread at the end {100 * spread:.1f} cm")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        plt.show()

    return w.interactive(
        view,
        gait=w.Dropdown(options=["slow", "fast"], value="slow", description="gait κ"),
        terrain=w.Dropdown(options=list(TERRAIN_ORDER), value="carpet", description="terrain ρ"),
    )
