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


@njit(cache=True)
def scan_information(occupied, resolution, angles, max_range, noise, quantisation, sigma2, headings, info, true_info):  # pragma: no cover - compiled
    """Per free cell and heading, the information of one scan from the cell's centre about the pose
    error ``(x, y, θ)`` under the likelihood field, linearised (see
    :func:`rdkbook.robot.localiser.expected_errors`).

    A beam hitting a wall of unit normal ``n`` at range ``r`` and direction ``u`` measures
    ``n·(error)``: its Jacobian is ``J = (n_x, n_y, r n·u⊥)``.  ``info[h, i, j]`` gets
    ``Σ J Jᵀ / sigma2`` (the filter's model of a beam: σ_hit², tempered) and ``true_info`` gets
    ``Σ J Jᵀ σ_t² / sigma2²`` with the reading's true noise normal to the wall,
    ``σ_t² = (noise·r·n·u)² + quantisation²``: what the filter's gain lets through of it.
    Both are stored as 6 numbers (xx, xy, xθ, yy, yθ, θθ); cells inside obstacles get NaN.
    """
    ny, nx = occupied.shape
    ranges = np.empty(angles.shape[0])
    face = np.empty(angles.shape[0], dtype=np.int8)
    for h in range(headings.shape[0]):
        th = headings[h]
        for row in range(ny):
            for col in range(nx):
                if occupied[row, col]:
                    for k in range(6):
                        info[h, row, col, k] = np.nan
                        true_info[h, row, col, k] = np.nan
                    continue
                x = (col + 0.5) * resolution
                y = (row + 0.5) * resolution
                cast_rays(occupied, resolution, x, y, th, angles, max_range, True, ranges, face)
                acc = np.zeros(6)
                tru = np.zeros(6)
                for i in range(angles.shape[0]):
                    if face[i] < 0:
                        continue
                    r = ranges[i]
                    a = th + angles[i]
                    ux = math.cos(a)
                    uy = math.sin(a)
                    if face[i] == 0:
                        n_x, n_y, n_u, n_perp = 1.0, 0.0, ux, -uy
                    else:
                        n_x, n_y, n_u, n_perp = 0.0, 1.0, uy, ux
                    j0, j1, j2 = n_x, n_y, r * n_perp
                    st2 = (noise * r * n_u) ** 2 + quantisation * quantisation
                    w = 1.0 / sigma2
                    wt = st2 / (sigma2 * sigma2)
                    vals = (j0 * j0, j0 * j1, j0 * j2, j1 * j1, j1 * j2, j2 * j2)
                    for k in range(6):
                        acc[k] += w * vals[k]
                        tru[k] += wt * vals[k]
                for k in range(6):
                    info[h, row, col, k] = acc[k]
                    true_info[h, row, col, k] = tru[k]


@njit(cache=True)
def _unpack(v, out):  # pragma: no cover - compiled
    out[0, 0] = v[0]
    out[0, 1] = out[1, 0] = v[1]
    out[0, 2] = out[2, 0] = v[2]
    out[1, 1] = v[3]
    out[1, 2] = out[2, 1] = v[4]
    out[2, 2] = v[5]


@njit(cache=True)
def _matmul3(a, b, out):  # pragma: no cover - compiled
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]


@njit(cache=True)
def _matmul3_t(a, b, out):  # pragma: no cover - compiled
    """``a @ b.T``."""
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[j, 0] + a[i, 1] * b[j, 1] + a[i, 2] * b[j, 2]


@njit(cache=True)
def _inv3(a, out):  # pragma: no cover - compiled
    c00 = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
    c01 = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
    c02 = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
    det = a[0, 0] * c00 + a[0, 1] * c01 + a[0, 2] * c02
    inv = 1.0 / det
    out[0, 0] = c00 * inv
    out[1, 0] = c01 * inv
    out[2, 0] = c02 * inv
    out[0, 1] = (a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]) * inv
    out[1, 1] = (a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]) * inv
    out[2, 1] = (a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]) * inv
    out[0, 2] = (a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]) * inv
    out[1, 2] = (a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]) * inv
    out[2, 2] = (a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]) * inv


@njit(cache=True)
def walk_errors(occupied, resolution, info, true_info, headings, steps, step, q_translation, q_heading, inflation,
                initial, out):  # pragma: no cover - compiled
    """Per free cell and heading: the covariance of the localiser's error after walking straight at
    the heading, ``steps`` scans of ``step`` metres each, to the cell's centre (from the walk's start,
    or from just past the last obstacle or the map's edge behind it, at the known pose).

    A Kalman recursion in the filter's own model (motion noise inflated by ``inflation``, the scan
    information ``info``) gives its gains; the same gains applied to the true noise (odometry noise
    uninflated, ``true_info``) give the error's covariance.  ``out[h, row, col]`` is the mean of its x
    and y variances [m²]; NaN inside obstacles.
    """
    ny, nx = occupied.shape
    F = np.eye(3)
    P = np.zeros((3, 3))
    S = np.zeros((3, 3))
    Im = np.zeros((3, 3))
    It = np.zeros((3, 3))
    A = np.zeros((3, 3))
    B = np.zeros((3, 3))
    prior_inv = np.zeros((3, 3))
    post = np.zeros((3, 3))
    M = np.zeros((3, 3))
    k2 = inflation * inflation
    for h in range(headings.shape[0]):
        c = math.cos(headings[h])
        s = math.sin(headings[h])
        F[0, 2] = -step * s
        F[1, 2] = step * c
        for row in range(ny):
            for col in range(nx):
                if occupied[row, col]:
                    out[h, row, col] = np.nan
                    continue
                x = (col + 0.5) * resolution
                y = (row + 0.5) * resolution
                # how far back the walk can start: free cells all the way
                first = 0
                for j in range(steps, -1, -1):
                    back = (steps - j) * step
                    cx = int(math.floor((x - back * c) / resolution))
                    cy = int(math.floor((y - back * s) / resolution))
                    if not (0 <= cx < nx and 0 <= cy < ny) or occupied[cy, cx]:
                        first = j + 1
                        break
                P[:, :] = 0.0
                P[0, 0] = P[1, 1] = initial[0] * initial[0]
                P[2, 2] = initial[1] * initial[1]
                S[:, :] = P
                for j in range(first, steps + 1):
                    if j > first:
                        _matmul3(F, P, A)
                        _matmul3_t(A, F, P)
                        _matmul3(F, S, A)
                        _matmul3_t(A, F, S)
                        P[0, 0] += k2 * q_translation * step
                        P[1, 1] += k2 * q_translation * step
                        P[2, 2] += k2 * q_heading * step
                        S[0, 0] += q_translation * step
                        S[1, 1] += q_translation * step
                        S[2, 2] += q_heading * step
                    back = (steps - j) * step
                    cx = int(math.floor((x - back * c) / resolution))
                    cy = int(math.floor((y - back * s) / resolution))
                    _unpack(info[h, cy, cx], Im)
                    _unpack(true_info[h, cy, cx], It)
                    _inv3(P, prior_inv)
                    for a in range(3):
                        for b in range(3):
                            A[a, b] = prior_inv[a, b] + Im[a, b]
                    _inv3(A, post)
                    _matmul3(post, prior_inv, M)
                    _matmul3(M, S, A)
                    _matmul3_t(A, M, S)
                    _matmul3(post, It, A)
                    _matmul3(A, post, B)
                    for a in range(3):
                        for b in range(3):
                            S[a, b] += B[a, b]
                    P[:, :] = post
                out[h, row, col] = 0.5 * (S[0, 0] + S[1, 1])
