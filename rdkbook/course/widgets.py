"""Interactive views for the notebooks (ipywidgets + matplotlib inline).

Every widget cell of the course is built from the few controls made here, so that all notebooks look
and behave the same: μ (the risk weight of eq. 9, §IV-C) on one logarithmic slider whose range reaches
every plan switch of Examples 1–3 (§V), units in every label, descriptions that are never cut, and
integer pickers for run numbers. Sliders use ``continuous_update=False``: a view redraws once, when the
slider is released.

:func:`show` displays the controls with the figure of the default values. The figure is drawn once when
the cell runs and goes into the cell's output twice: inside the live widget (an ``ipywidgets.Output``
that every later change redraws) and as a plain ``image/png`` beside the widget in the same output, so
that a notebook opened without a kernel — untrusted in JupyterLab, or on GitHub — still shows the
figure instead of a widget's text representation. The computation behind every view is an ordinary
:mod:`rdkbook` function.
"""

from __future__ import annotations

import base64
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from ..robot.gait import SLOW, GaitCommand, GaitParams

__all__ = [
    "MU_MIN",
    "MU_MAX",
    "STYLE",
    "SLIDER_WIDTH",
    "mu_slider",
    "float_slider",
    "int_slider",
    "run_picker",
    "choice",
    "toggle",
    "show",
    "render_outputs",
    "gait_explorer",
    "simulate_command",
    "noise_explorer",
    "watch_run",
]

MU_MIN = 0.01
"""Smallest μ on the slider [s]: below every plan switch of Examples 1–3, the minimum-time plan."""
MU_MAX = 1000.0
"""Largest μ on the slider [s]: above every plan switch of Examples 1–3, the safest plan."""
STYLE = {"description_width": "initial"}
"""Descriptions get the width they need (no "theta_ma…")."""
SLIDER_WIDTH = "600px"
"""Wide enough that five decades of μ spread over a track one can drag along."""


def _layout():
    import ipywidgets as w

    return w.Layout(width=SLIDER_WIDTH)


def mu_slider(value: float = 5.0, *, description: str = "μ"):
    """The risk weight μ of eq. 9 (seconds per unit of −log P) on a log slider from 0.01 to 1000.

    The same slider in every notebook: ``μ`` as its label, 50 steps per decade, the value shown with
    three significant digits.
    """
    import ipywidgets as w

    if not MU_MIN <= value <= MU_MAX:
        raise ValueError(f"mu_slider: value {value!r} outside [{MU_MIN:g}, {MU_MAX:g}]")
    return w.FloatLogSlider(
        value=value,
        base=10,
        min=float(np.log10(MU_MIN)),
        max=float(np.log10(MU_MAX)),
        step=0.02,
        description=description,
        tooltip="risk weight μ of eq. 9: J = t − μ log P, in seconds per unit of −log P",
        readout_format=".3g",
        continuous_update=False,
        style=STYLE,
        layout=_layout(),
    )


def float_slider(value: float, low: float, high: float, step: float, description: str, *, fmt: str = ".3g"):
    """A linear slider; ``description`` names the quantity and its unit, e.g. ``"t_r [s]"``."""
    import ipywidgets as w

    return w.FloatSlider(
        value=value, min=low, max=high, step=step, description=description, readout_format=fmt,
        continuous_update=False, style=STYLE, layout=_layout(),
    )  # fmt: skip


def int_slider(value: int, low: int, high: int, description: str, *, step: int = 1):
    """An integer slider (for counts and indices that are meant to be dragged through)."""
    import ipywidgets as w

    return w.IntSlider(
        value=value, min=low, max=high, step=step, description=description, continuous_update=False,
        style=STYLE, layout=_layout(),
    )  # fmt: skip


def run_picker(value: int = 0, runs: int = 200, description: str = "run (seed)"):
    """An integer box for a run number ``0 … runs − 1``: type it or step it, no tiny slider track."""
    import ipywidgets as w

    return w.BoundedIntText(value=value, min=0, max=runs - 1, step=1, description=description, style=STYLE)


def choice(options: Sequence[Any], value: Any, description: str):
    """A dropdown; ``options`` as for ``ipywidgets.Dropdown`` (values or (label, value) pairs)."""
    import ipywidgets as w

    return w.Dropdown(options=list(options), value=value, description=description, style=STYLE)


def toggle(value: bool, description: str):
    """A checkbox with its description beside it, never cut."""
    import ipywidgets as w

    return w.Checkbox(value=value, description=description, indent=False, style=STYLE)


def render_outputs(view: Callable[..., Any], values: Mapping[str, Any]) -> list[dict]:
    """Call ``view(**values)`` and return what it printed and displayed as nbformat output dicts.

    Figures the view left open (without ``plt.show()``) are displayed and closed too, so that none
    leaks into the next cell. Printed text comes first, then the displays in their order.
    """
    import matplotlib.pyplot as plt
    from IPython.display import display
    from IPython.utils.capture import capture_output

    with capture_output(display=True) as captured:
        view(**values)
        for number in plt.get_fignums():
            display(plt.figure(number))
            plt.close(number)
    outputs: list[dict] = []
    if captured.stdout:
        outputs.append({"output_type": "stream", "name": "stdout", "text": captured.stdout})
    if captured.stderr:
        outputs.append({"output_type": "stream", "name": "stderr", "text": captured.stderr})
    for rich in captured.outputs:
        data = {}
        for mime, content in rich.data.items():
            if isinstance(content, bytes):
                content = base64.b64encode(content).decode("ascii")
            data[mime] = content
        outputs.append({"output_type": "display_data", "data": data, "metadata": dict(rich.metadata or {})})
    return outputs


class _LiveFigure:
    """What :func:`show` displays: the widget's own bundle plus the first image and the printed text."""

    def __init__(self, box, outputs: list[dict]):
        self.box = box
        self.outputs = outputs

    def _repr_mimebundle_(self, include=None, exclude=None):
        data = dict(self.box._repr_mimebundle_())
        text = "".join(o["text"] for o in self.outputs if o["output_type"] == "stream" and o["name"] == "stdout")
        data["text/plain"] = text.rstrip("\n") or "(the figure for the default values; run the notebook to use the controls)"
        images = [o["data"]["image/png"] for o in self.outputs if "image/png" in o.get("data", {})]
        if images:
            data["image/png"] = images[0]
        return data


def show(view: Callable[..., Any], /, **controls) -> None:
    """Display ``controls`` above the figure that ``view(**values)`` draws; redraw on every change.

    ``view`` is called with one keyword argument per control (its current value), draws with
    matplotlib (``plt.show()``) and may print a line; ``controls`` are the widgets of this module (or
    any ``ipywidgets.ValueWidget``). The default figure is drawn once, when the cell runs, and is in
    the cell's output as a plain image too (see the module docstring). Returns None, so the cell
    echoes nothing else.
    """
    import ipywidgets as w
    from IPython.display import display

    if not controls:
        raise ValueError("show: give at least one control")
    for name, control in controls.items():
        if not hasattr(control, "value"):
            raise TypeError(f"show: control {name!r} is {type(control).__name__}, not a widget with a value")
    out = w.Output()
    initial = render_outputs(view, {name: c.value for name, c in controls.items()})
    out.outputs = tuple(initial)

    def redraw(_change=None) -> None:
        with out:
            out.clear_output(wait=True)
            view(**{name: c.value for name, c in controls.items()})

    for control in controls.values():
        control.observe(redraw, names="value")
    box = w.VBox([*controls.values(), out])
    display(_LiveFigure(box, initial))


def simulate_command(command: GaitCommand, duration: float, *, terrain=None, seed: int = 0, noise: bool = True):
    """Run the robot from rest under a fixed command for about ``duration`` seconds.

    Returns
    -------
    (Hexapod, list of (pose, leg angles, stance flags))
        The robot after the run and snapshots of its legs at every half-cycle instant.
    """
    from ..robot.gait import half_cycle_schedule
    from ..seeding import generator
    from ..robot.terrain import CARPET
    from ..robot.vehicle import Hexapod

    robot = Hexapod(generator("widget", seed), terrain=terrain or CARPET, noise=noise)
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
    Displays the controls and the figure (:func:`show`); returns None.
    """
    import matplotlib.pyplot as plt

    from ..plots import draw_robot, plot_leg_angles, plot_path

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

    show(
        view,
        stance_angle=float_slider(base.stance_angle, 0.3, 2.0, 0.05, "stance angle φs [rad]"),
        leg_offset=float_slider(base.leg_offset, -0.6, 0.6, 0.05, "leg offset φ0 [rad]"),
        period=float_slider(base.period, 0.3, 1.0, 0.05, "period tc [s]"),
        stance_time=float_slider(base.stance_time, 0.1, 0.8, 0.01, "stance time ts [s]"),
        delta_ts=float_slider(0.0, -0.15, 0.15, 0.01, "turning Δts [s]"),
    )


def noise_explorer(seeds: int = 10):
    """Sliders for the controller's gait and the terrain: ``seeds`` open-loop runs of 2 m each.

    Shows the paper's point (§II) that the same command spreads differently with the gait (κ) and
    the terrain (ρ): noise ``v(κ, ρ, u)``. Displays the controls and the figure (:func:`show`).
    """
    import matplotlib.pyplot as plt

    from ..plots import plot_path
    from ..robot.gait import TABLE_I
    from ..robot.terrain import TERRAIN_ORDER, terrain_by_name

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

    show(
        view,
        gait=choice(["slow", "fast"], "slow", "gait κ"),
        terrain=choice(list(TERRAIN_ORDER), "carpet", "terrain ρ"),
    )


def watch_run(plans, levels: Mapping[str, int], runs_table=None, *, run: int = 1, at: float = 3.0,
              runs: int = 200) -> None:
    """Pick a plan and a run of an execution study and move the robot along the executed trajectory.

    ``plans`` is :class:`rdkbook.execution.results.ExamplePlans` (its ``example`` gives the world and the
    localisation error), ``levels`` maps a label to a plan index (as :func:`rdkbook.execution.results.risk_levels`
    does). Run ``r`` of plan ``i`` uses the study's seeds (``seed = 1000 i``, run ``r``), so it is row
    ``r`` of the study's table; given ``runs_table`` (the study's table) the printed line says whether
    the cached run agrees. Faint robots mark every 2 s. Displays the controls and the figure (§V-D).
    """
    import matplotlib.pyplot as plt

    from ..execution.execute import execute_plan
    from ..plots import draw_robot, draw_snapshots, plot_map, plot_plan

    ex = plans.example
    options = [(f"({k + 1}) {label}", label) for k, label in enumerate(levels)]

    def view(label, run, at):
        i = levels[label]
        plan = plans.plans[i]
        e = execute_plan(plan, ex.world, seed=1000 * i, run=run, localisation_sigma=ex.localisation_sigma)
        tr = e.trajectory
        k = min(int(np.searchsorted(tr.t, at)), len(tr.t) - 1)
        line = (f"{'reached the goal' if e.success else 'touched an obstacle'} after {e.time:.2f} s "
                f"(planned: P = {plan.p_success:.2f}, {plan.time:.1f} s)")
        if runs_table is not None:
            row = runs_table[(runs_table.plan == i + 1) & (runs_table.run == run)]
            if len(row):
                line += f"; cached study agrees: {bool(row.success.iloc[0]) == e.success}"
        print(line)
        fig, ax = plt.subplots(figsize=(8, 6.4))
        plot_map(ax, ex.world)
        plot_plan(ax, plan, lw=1.0)
        ax.plot(tr.x[: k + 1], tr.y[: k + 1], color="k", lw=1.4)
        ax.plot(tr.x[k:], tr.y[k:], color="0.4", lw=1.0, ls=":")
        draw_snapshots(ax, tr, alpha=0.25)
        touched = e.collided and k == len(tr.t) - 1
        draw_robot(ax, (tr.x[k], tr.y[k], tr.theta[k]), color="tab:red" if touched else "black")
        ax.set_title(f"plan {i + 1} ({label}), run {run}, t = {tr.t[k]:.2f} s of {e.time:.2f} s")
        plt.show()

    first = next(iter(levels))
    show(view, label=choice(options, first, "plan"), run=run_picker(run, runs, "run (seed)"),
         at=float_slider(at, 0.0, 40.0, 0.25, "time t [s]"))
