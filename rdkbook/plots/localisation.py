"""Localisation figures (§V-D, §VI): the laser's scan, the particle cloud, σ_loc(x, y)."""

from __future__ import annotations

import numpy as np
from matplotlib.collections import LineCollection

from ..planning.localisation_error import LocalisationErrorMap
from ..planning.maps import Map
from ..robot.laser import URG_04LX, RangeFinder
from .planning import plot_field

__all__ = ["plot_localisation_error", "plot_scan", "plot_particles"]


def plot_localisation_error(ax, error_map: LocalisationErrorMap, m: Map, *, vmax: float | None = None,
                            cmap: str = "inferno", colorbar: bool = True, label: str = "σ_loc [cm]") -> list:
    """σ_loc(x, y) in centimetres over the map, obstacles grey: the open middle of a room glows, the
    corridors stay dark.  Returns the artists (the colourbar last, when drawn)."""
    shown = error_map.sigma * 100.0
    return plot_field(ax, shown, m, cmap=cmap, colorbar=colorbar, label=label, contours=0, vmin=0,
                      vmax=vmax if vmax is not None else float(np.nanmax(shown)), obstacle_shade=0.6)


def plot_scan(ax, pose, readings, finder: RangeFinder = URG_04LX, *, every: int = 4, colour: str = "tab:red") -> list:
    """One scan from ``pose``: a ray to every ``every``-th return, misses (max range) faint."""
    x, y, theta = pose
    readings = np.asarray(readings, dtype=float)
    angles = theta + finder.angles
    idx = np.arange(0, len(readings), every)
    ends = np.column_stack([x + readings[idx] * np.cos(angles[idx]), y + readings[idx] * np.sin(angles[idx])])
    hit = readings[idx] < finder.max_range
    segments = np.stack([np.tile([x, y], (len(idx), 1)), ends], axis=1)
    artists = [ax.add_collection(LineCollection(segments[hit], colors=colour, linewidths=0.4, alpha=0.6)),
               ax.add_collection(LineCollection(segments[~hit], colors="0.6", linewidths=0.3, alpha=0.3))]
    artists.append(ax.scatter(ends[hit, 0], ends[hit, 1], s=3, color=colour, zorder=3, label="laser returns"))
    return artists


def plot_particles(ax, particles, weights=None, *, colour: str = "tab:blue", size: float = 4.0) -> list:
    """The particle cloud ``(n, 3)``: positions, heavier particles darker."""
    particles = np.asarray(particles, dtype=float)
    alpha = None
    if weights is not None:
        w = np.asarray(weights, dtype=float)
        alpha = np.clip(0.15 + 0.85 * w / w.max(), 0.0, 1.0)
    return [ax.scatter(particles[:, 0], particles[:, 1], s=size, color=colour, alpha=alpha, lw=0, zorder=4,
                       label="particles")]
