"""Figs. 5 and 6 of the paper, the cost J against clearance, and the approximation checks (§IV-B)."""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Polygon

from ..risk.success import SuccessEstimate, SuccessModel, check_mu, controller_crossover
from .tracking import CONTROLLER_COLOURS


def corridor_outline(ax, path_xy, half_width, *, resolution: float = 0.01, **style):
    """Draw the boundary of the corridor: every point within ``half_width[i]`` of the path point ``i``.

    The corridor is the union of the discs of radius δ(ξ) around γ(ξ) (§IV-B), so at a corner its
    boundary is the envelope of the discs, not the two offset curves ``γ ± δ n`` (which cross
    themselves on the inside of a corner). Computed on a grid of ``resolution`` metres and drawn as the
    zero contour of ``min_i(|p − γ_i| − δ_i)``. ``style`` goes to the lines (``label`` to the first).
    Returns the lines drawn.
    """
    path_xy = np.asarray(path_xy, dtype=float)
    half_width = np.asarray(half_width, dtype=float)
    step = max(1, len(path_xy) // 400)
    centres, radii = path_xy[::step], half_width[::step]
    pad = float(radii.max()) + 2 * resolution
    xs = np.arange(path_xy[:, 0].min() - pad, path_xy[:, 0].max() + pad, resolution)
    ys = np.arange(path_xy[:, 1].min() - pad, path_xy[:, 1].max() + pad, resolution)
    gx, gy = np.meshgrid(xs, ys)
    points = np.column_stack([gx.ravel(), gy.ravel()])
    field = np.full(len(points), np.inf)
    for start in range(0, len(centres), 50):
        c, r = centres[start:start + 50], radii[start:start + 50]
        d = np.hypot(points[:, None, 0] - c[None, :, 0], points[:, None, 1] - c[None, :, 1]) - r[None, :]
        field = np.minimum(field, d.min(axis=1))
    import contourpy

    label = style.pop("label", None)
    style.setdefault("color", "tab:green")
    lines = []
    for k, segment in enumerate(contourpy.contour_generator(xs, ys, field.reshape(gx.shape)).lines(0.0)):
        (line,) = ax.plot(segment[:, 0], segment[:, 1], label=label if k == 0 else None, **style)
        lines.append(line)
    return lines


def plot_corridor(ax, run, *, marks: int = 5, show_clearance: float = 0.6):
    """Fig. 5: the path γ(ξ), the corridor ±δ(ξ) to the obstacle, the executed run and e(ξ).

    ``run`` is a :class:`rdkbook.risk.corridor.CorridorRun`.  Returns the artists drawn.
    """
    artists = []
    obstacle = Polygon(run.obstacle.vertices, closed=True, facecolor="black", label="obstacle")
    ax.add_patch(obstacle)
    artists.append(obstacle)
    artists += corridor_outline(ax, run.path_xy, np.minimum(run.clearance, show_clearance), color="tab:green", lw=1.0,
                                label=f"corridor ±δ(ξ) (drawn up to {show_clearance:g} m)")
    (path,) = ax.plot(run.path_xy[:, 0], run.path_xy[:, 1], "k--", lw=1, label="path γ(ξ)")
    (robot,) = ax.plot(run.trajectory.x, run.trajectory.y, color="tab:red", lw=1.3, label="executed (centre)")
    artists += [path, robot]
    for i in np.linspace(10, len(run.xi) - 10, marks).astype(int):
        p, n = run.path_xy[i], run.normal[i]
        q = p + n * run.error[i]
        (e_line,) = ax.plot([p[0], q[0]], [p[1], q[1]], color="tab:red", lw=2)
        d = p + n * min(run.clearance[i], show_clearance) * (1 if run.error[i] >= 0 else -1)
        (d_line,) = ax.plot([p[0], d[0]], [p[1], d[1]], color="tab:green", lw=0.8, ls=":")
        artists += [e_line, d_line, ax.text(*(p - 0.08 * n), f"ξ={run.xi[i]:.2f}", fontsize=9, ha="center", va="top")]
    artists.append(ax.text(0.02, 0.97, "red bars: e(ξ);  green dotted: δ(ξ)", transform=ax.transAxes, fontsize=9, va="top"))
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(-0.3, 3.7)
    ax.set_ylim(-0.8, 1.7)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=9, loc="lower right")
    ax.set_title("Fig. 5  Corridor of half-width δ(ξ) around a path near an obstacle")
    return artists


def plot_success_curve(ax, estimate: SuccessEstimate, controller: str, terrain: str, *, delta_max: float = 0.4):
    """Fig. 6 panel: raw ``P(S̃(L); δ)`` with its confidence band, and the fitted model.

    Returns the artists drawn.
    """
    c = estimate.curve(controller, terrain)
    c = c[c["delta_m"] <= delta_max]
    colour = CONTROLLER_COLOURS.get(controller, "black")
    band = ax.fill_between(c["delta_m"], c["p_low"], c["p_high"], color=colour, alpha=0.15, lw=0, label="95 % interval")
    (raw,) = ax.plot(c["delta_m"], c["p_raw"], ".", color=colour, ms=3, label="fraction k/n")
    (model,) = ax.plot(c["delta_m"], c["p_model"], "-", color=colour, lw=1.5, label="model")
    ax.set_xlim(0, delta_max)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("δ [m]")
    ax.set_ylabel(f"P(S̃({estimate.length:g} m))")
    k = 1 if controller == "slow" else 2
    r = {"carpet": 1, "rocky": 2}.get(terrain)
    ax.set_title(f"{controller}/{terrain}" + (f": κ = {k}, ρ = {r}" if r else ""))
    ax.legend(fontsize=9, loc="lower right")
    return [band, raw, model]


def plot_cost_vs_clearance(ax, model: SuccessModel, mu: float, terrain: str, length: float = 1.0,
                           delta=np.linspace(0.005, 0.4, 400)):
    """``J(κ) = l/v − μ log P(S̃(l); δ)`` for each controller against clearance (eq. 9).

    Marks the clearance below which the slow controller becomes the better choice.
    Returns the artists drawn.
    """
    mu = check_mu(mu)
    delta = np.asarray(delta, dtype=float)
    artists = []
    for c in model.controllers:
        j = length / model.speed(c, terrain) - mu * model.log_p(c, terrain, delta, np.full_like(delta, length))
        (line,) = ax.plot(delta, j, color=CONTROLLER_COLOURS.get(c, None), label=f"J({c})")
        artists.append(line)
    fastest = min(length / model.speed(c, terrain) for c in model.controllers)
    ax.set_ylim(0.9 * fastest, 3.0 * fastest + 0.5)
    cross = controller_crossover(model, mu, terrain, length)  # the same grid as every other report of it
    if cross is not None:
        artists.append(ax.axvline(cross, color="gray", ls="--", lw=0.8))
        artists.append(ax.text(cross, ax.get_ylim()[1], f" slow better below δ = {100 * cross:.1f} cm", fontsize=9,
                               va="top", color="gray"))
    ax.set_xlabel("clearance δ [m]")
    ax.set_ylabel("segment cost J [s]")
    ax.set_title(f"eq. 9 on {terrain}: l = {length:g} m, μ = {mu:g}")
    ax.legend(fontsize=9)
    return artists


def plot_length_check(ax, check, controller: str, terrain: str):
    """Eq. 8: direct ``P(S̃(l))`` against ``P(S̃(L))^(l/L)`` for every ``l`` in the check table."""
    artists = []
    rows = check[(check["controller"] == controller) & (check["terrain"] == terrain)]
    for (length, g), colour in zip(rows.groupby("length_m"), ("tab:purple", "tab:orange", "tab:green")):
        artists.append(ax.fill_between(g["delta_m"], g["direct_low"], g["direct_high"], color=colour, alpha=0.15, lw=0))
        (d,) = ax.plot(g["delta_m"], g["p_direct"], "-", color=colour, label=f"direct, l = {length:g} m")
        (s,) = ax.plot(g["delta_m"], g["p_scaled"], "--", color=colour, label=f"eq. 8 from 1 m, l = {length:g} m")
        artists += [d, s]
    ax.set_xlabel("δ [m]")
    ax.set_ylabel("P(S̃(l))")
    ax.set_title(f"eq. 8 check, {controller}/{terrain}")
    ax.legend(fontsize=9, loc="lower right")
    return artists


def plot_chain_check(ax, check, controller: str, terrain: str):
    """Eqs. 5–7: the whole-run probability against the product of section probabilities."""
    g = check[(check["controller"] == controller) & (check["terrain"] == terrain)]
    artists = [
        ax.fill_between(g["delta_m"], g["direct_low"], g["direct_high"], color="black", alpha=0.1, lw=0),
        ax.plot(g["delta_m"], g["p_direct"], "k-", label="direct: whole run within δ")[0],
        ax.plot(g["delta_m"], g["p_product"], "--", color="tab:blue", label="∏ P(S̃_k) per section (eq. 7)")[0],
        ax.plot(g["delta_m"], g["p_pooled"], ":", color="tab:red", label="P(S̃(1 m))² pooled (eqs. 7–8)")[0],
        ax.fill_between(g["delta_m"], g["pooled_low"], g["pooled_high"], color="tab:red", alpha=0.1, lw=0),
    ]
    ax.set_xlabel("δ [m]")
    ax.set_ylabel("P(S_cor) over 2 m")
    ax.set_title(f"eqs. 5–7 check, {controller}/{terrain}")
    ax.legend(fontsize=9, loc="lower right")
    return artists


__all__ = ["plot_corridor", "plot_success_curve", "plot_cost_vs_clearance", "plot_length_check", "plot_chain_check"]
