"""Fig. 1 of the paper: the general hierarchical planning and control structure (§II)."""

from __future__ import annotations

from matplotlib.patches import FancyArrowPatch, FancyBboxPatch


def _box(ax, x, y, w, h, text, face="#f2f2f2", fontsize=9):
    patch = FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="round,pad=0.02",
                           facecolor=face, edgecolor="black", linewidth=1.0)
    ax.add_patch(patch)
    label = ax.text(x, y, text, ha="center", va="center", fontsize=fontsize)
    return [patch, label]


def _arrow(ax, start, end, text=None, offset=(0.0, 0.0)):
    arrow = FancyArrowPatch(start, end, arrowstyle="-|>", mutation_scale=12, linewidth=1.0, color="black")
    ax.add_patch(arrow)
    artists = [arrow]
    if text:
        mx, my = (start[0] + end[0]) / 2 + offset[0], (start[1] + end[1]) / 2 + offset[1]
        artists.append(ax.text(mx, my, text, fontsize=9, ha="left", va="center", style="italic"))
    return artists


def plot_control_structure(ax):
    """Draw the planner → controllers κ → motor controllers → robot hierarchy of Fig. 1.

    The planner sends a trajectory (path γ(ξ) and controller κ(ξ)); each controller ``h_κ`` turns
    ``x_des, ẋ_des`` into the low-level input ``u``; the robot obeys ``ẋ = f(x, u) + v(κ, ρ, u)``
    with noise that depends on the controller, the terrain and the input; the state ``x`` is fed
    back to every level.

    Returns
    -------
    list
        The patches and texts drawn.
    """
    artists = []
    artists += _box(ax, 0.5, 0.9, 0.6, 0.1, "Planner: minimise J(γ(ξ), κ(ξ))  (eq. 1, 9)", face="#dbe9f6")
    xs = (0.17, 0.5, 0.83)
    labels = (
        "Controller κ = 1\nhybrid: turn in place /\nturn while walking",
        "Controller κ = 2\nsimple",
        "Controller κ = m_κ\nhybrid",
    )
    for x, label in zip(xs, labels):
        artists += _box(ax, x, 0.62, 0.27, 0.14, label, face="#e8f4e4", fontsize=9)
        artists += _arrow(ax, (0.5, 0.85), (x, 0.695))
        artists += _arrow(ax, (x, 0.55), (0.5, 0.435))
    artists.append(ax.text(0.62, 0.79, "x_des, ẋ_des, κ", fontsize=9, style="italic"))
    artists += _box(ax, 0.5, 0.39, 0.6, 0.09, "Motor controllers (PD on the hip motors)", face="#fdf1dc")
    artists.append(ax.text(0.03, 0.49, "u = h_κ(x, x_des, ẋ_des)", fontsize=9, style="italic"))
    artists += _box(ax, 0.5, 0.17, 0.6, 0.13,
                    "Robot on terrain ρ\nẋ = f(x, u) + v(κ, ρ, u),  v(κ, ρ, 0) = 0", face="#f8e1e1")
    artists += _arrow(ax, (0.5, 0.345), (0.5, 0.235), "legs / wheels / rotors", offset=(0.02, 0.0))
    # state feedback
    feedback = FancyArrowPatch((0.8, 0.17), (0.97, 0.9), connectionstyle="angle,angleA=0,angleB=90",
                               arrowstyle="-", linewidth=1.0, color="gray")
    back = FancyArrowPatch((0.97, 0.9), (0.8, 0.9), arrowstyle="-|>", mutation_scale=12, color="gray")
    ax.add_patch(feedback)
    ax.add_patch(back)
    artists += [feedback, back, ax.text(0.985, 0.5, "state x", rotation=90, fontsize=9, color="gray", va="center")]
    ax.set_xlim(0, 1.02)
    ax.set_ylim(0.05, 0.98)
    ax.set_axis_off()
    ax.set_title("Fig. 1  Hierarchical planning and control structure")
    return artists
