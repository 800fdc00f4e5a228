"""The compiled hot loops of the simulated range-finder and its localiser (numba, cached).

Read :mod:`rdkbook.robot.laser` (the ray cast) and :mod:`rdkbook.robot.localiser` (the particle
weights) for what these compute; this module is imported only when a scan or a weight is first
needed, so importing the robot wing never loads numba.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit

#: What :func:`cast_rays` writes into ``face`` for a beam that hit nothing within range.
MISS = -1
#: What :func:`log_weights` adds for a particle where the robot cannot be.
IMPOSSIBLE = -1.0e9


@njit(cache=True)
def cast_rays(occupied, resolution, x, y, theta, angles, max_range, edges, ranges, face):  # pragma: no cover - compiled
    """Distance [m] along each beam from ``(x, y)`` at heading ``theta + angles[i]`` to the first
    occupied cell (Amanatides & Woo's grid traversal), ``inf`` beyond ``max_range``.

    ``edges``: the outside of the grid counts as occupied (the world ends at the map's edge).
    ``face[i]``: 0 when beam ``i`` entered its cell through an x face (a wall normal to x), 1
    through a y face, :data:`MISS` when it hit nothing; a start inside an occupied cell gives
    range 0 and face 0.
    """
    ny, nx = occupied.shape
    gx = x / resolution
    gy = y / resolution
    limit = max_range / resolution
    for i in range(angles.shape[0]):
        a = theta + angles[i]
        dx = math.cos(a)
        dy = math.sin(a)
        cx = int(math.floor(gx))
        cy = int(math.floor(gy))
        inside = 0 <= cx < nx and 0 <= cy < ny
        if (inside and occupied[cy, cx]) or (not inside and edges):
            ranges[i] = 0.0
            face[i] = 0
            continue
        step_x = 1 if dx > 0 else -1
        step_y = 1 if dy > 0 else -1
        if dx != 0.0:
            t_max_x = ((cx + (1 if dx > 0 else 0)) - gx) / dx
            t_delta_x = abs(1.0 / dx)
        else:
            t_max_x = np.inf
            t_delta_x = np.inf
        if dy != 0.0:
            t_max_y = ((cy + (1 if dy > 0 else 0)) - gy) / dy
            t_delta_y = abs(1.0 / dy)
        else:
            t_max_y = np.inf
            t_delta_y = np.inf
        ranges[i] = np.inf
        face[i] = MISS
        while True:
            if t_max_x < t_max_y:
                t = t_max_x
                cx += step_x
                t_max_x += t_delta_x
                f = 0
            else:
                t = t_max_y
                cy += step_y
                t_max_y += t_delta_y
                f = 1
            if t > limit:
                break
            inside = 0 <= cx < nx and 0 <= cy < ny
            if inside:
                if occupied[cy, cx]:
                    ranges[i] = t * resolution
                    face[i] = f
                    break
            elif edges:
                ranges[i] = t * resolution
                face[i] = f
                break
            else:
                # outside and moving away for good: nothing more to hit
                if (cx < 0 and step_x < 0) or (cx >= nx and step_x > 0) or (cy < 0 and step_y < 0) \
                        or (cy >= ny and step_y > 0):
                    break


@njit(cache=True)
def log_weights(particles, cos_a, sin_a, readings, log_field, occupied, resolution, subdivision, max_range,
                sigma_hit, z_hit, z_rand, out):  # pragma: no cover - compiled
    """The log likelihood of one scan for each particle ``(x, y, θ)``: the sum over the readings
    short of ``max_range`` of ``log_field`` (cells ``resolution / subdivision``) at the reading's
    end point.  ``cos_a``, ``sin_a``: cosine and sine of the beams' angles relative to θ.

    ``log_field`` is the likelihood field's log score (Thrun, Burgard & Fox, *Probabilistic
    Robotics*, Table 6.3; :func:`rdkbook.robot.localiser.likelihood_field`).  Off the grid the world
    has ended: an end point there scores by its distance ``d`` to the grid,
    ``log(z_hit·N(d; 0, σ_hit) + z_rand / max_range)``.  A particle inside an occupied cell of
    ``occupied`` (the map's grid) or off it, where the robot cannot be, scores :data:`IMPOSSIBLE` more.
    """
    fy, fx = log_field.shape
    ny, nx = occupied.shape
    width = nx * resolution
    height = ny * resolution
    inv = subdivision / resolution
    norm = z_hit / (math.sqrt(2.0 * math.pi) * sigma_hit)
    inv2s2 = 0.5 / (sigma_hit * sigma_hit)
    floor = z_rand / max_range
    for p in range(particles.shape[0]):
        px = particles[p, 0]
        py = particles[p, 1]
        gx = int(math.floor(px / resolution))
        gy = int(math.floor(py / resolution))
        total = 0.0
        if not (0 <= gx < nx and 0 <= gy < ny) or occupied[gy, gx]:
            total = IMPOSSIBLE
        c = math.cos(particles[p, 2])
        s = math.sin(particles[p, 2])
        for i in range(cos_a.shape[0]):
            r = readings[i]
            if r >= max_range:
                continue
            ex = px + r * (c * cos_a[i] - s * sin_a[i])
            ey = py + r * (s * cos_a[i] + c * sin_a[i])
            cx = int(math.floor(ex * inv))
            cy = int(math.floor(ey * inv))
            if 0 <= cx < fx and 0 <= cy < fy:
                total += log_field[cy, cx]
            else:
                dx = max(0.0, -ex, ex - width)
                dy = max(0.0, -ey, ey - height)
                total += math.log(norm * math.exp(-(dx * dx + dy * dy) * inv2s2) + floor)
        out[p] = total
