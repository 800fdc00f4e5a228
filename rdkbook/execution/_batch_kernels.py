"""The compiled step of the batched Monte Carlo engine: every robot's leg forces (numba, cached).

Read :func:`rdkbook.execution.batched.rollouts` (and :meth:`rdkbook.robot.vehicle.Hexapod.half_cycle`,
the one-robot formula) for what these compute.  Each is the one-robot formula with its
floating-point operations in its order, one robot and one leg at a time, instead of numpy's calls
over every robot's legs at once: a batch of 32 made about 80 numpy calls per 5 ms step, which cost
more than the physics.  This module is imported only when a batch first steps, so importing the
execution wing never loads numba.
"""

from __future__ import annotations

from .._jit import njit

__all__ = ["leg_forces", "body_forces", "landings", "tick"]

#: Rows of a half cycle's schedule (:data:`rdkbook.execution.batched.ROWS`).
FOOT_SPEED, GRIP, REACH, STANCE, TOUCHDOWN = range(5)


@njit(cache=True)
def leg_forces(idx, step, rows_of, legs, c, s, record, hx, hy, stiffness_long, stiffness_lateral,
               friction_weight, f_long, f_lat, cap, near):  # pragma: no cover - compiled
    """Each stance leg's fore-aft and sideways force (``f_long``, ``f_lat``, robot frame) and grip
    limit ``cap`` for the robots ``idx`` (their ``step`` in their half cycle's rows ``rows_of``;
    ``record[j]``: robot ``idx[j]``'s angle, velocity x and y and spin; ``c``, ``s``: its angle's
    cosine and sine), uncapped; ``near[j, leg]``: a stance leg whose force may exceed its limit (its sum of squares
    above the square of ``cap`` less a relative 1e-12), for the caller to cap with Python's
    ``math.hypot``, as the one-robot rollout does; returns how many legs are near.  ``legs``:
    traction, resistance, fore-aft and sideways slip of every robot's legs."""
    k = 0
    for j in range(idx.shape[0]):
        i = idx[j]
        now = rows_of[i, step[i]]
        n_stance = 0
        for leg in range(6):
            if now[STANCE, leg] > 0.5:
                n_stance += 1
        count = float(n_stance) if n_stance > 0 else 1.0
        load = 3.0 / count
        cap0 = friction_weight / count
        vx, vy, omega = record[j, 1], record[j, 2], record[j, 3]
        u = c[j] * vx + s[j] * vy
        w = -s[j] * vx + c[j] * vy
        for leg in range(6):
            t = legs[i, 0, leg]
            a = -t * (load * stiffness_long) * (u - omega * hy[leg] - now[FOOT_SPEED, leg] - legs[i, 2, leg])
            b = -t * (load * stiffness_lateral) * now[GRIP, leg] * (w + omega * hx[leg] - legs[i, 3, leg])
            limit = t * cap0
            f_long[j, leg] = a
            f_lat[j, leg] = b
            cap[j, leg] = limit
            margin = limit * (1.0 - 1e-12)
            near[j, leg] = now[STANCE, leg] > 0.5 and a * a + b * b > margin * margin
            if near[j, leg]:
                k += 1
    return k


@njit(cache=True)
def body_forces(idx, step, rows_of, legs, c, s, record, hx, hy, f_long, f_lat, rolling, yaw,
                out):  # pragma: no cover - compiled
    """The world-frame force and the torque on each robot of ``idx`` from its legs' forces: the sums
    over the stance legs one leg at a time from +0.0, less the ground's rolling and yaw resistance
    (the mean resistance under the stance legs, the first leg's with none).  ``out[j]``: force x, y
    and torque."""
    for j in range(idx.shape[0]):
        i = idx[j]
        now = rows_of[i, step[i]]
        fx = 0.0
        fy = 0.0
        torque = 0.0
        total = 0.0
        n_stance = 0
        for leg in range(6):
            on = now[STANCE, leg] > 0.5
            if on:
                n_stance += 1
            a = 0.0 + (f_long[j, leg] if on else 0.0)
            b = 0.0 + (f_lat[j, leg] if on else 0.0)
            z = 0.0 + (hx[leg] * f_lat[j, leg] - hy[leg] * f_long[j, leg] if on else 0.0)
            r = 0.0 + (legs[i, 1, leg] if on else 0.0)
            if leg == 0:
                fx, fy, torque, total = a, b, z, r
            else:
                fx += a
                fy += b
                torque += z
                total += r
        ground = total / float(n_stance) if n_stance > 0 else legs[i, 1, 0]
        vx, vy, omega = record[j, 1], record[j, 2], record[j, 3]
        u = c[j] * vx + s[j] * vy
        w = -s[j] * vx + c[j] * vy
        fx = fx - ground * rolling * u
        fy = fy - ground * rolling * w
        out[j, 0] = c[j] * fx - s[j] * fy
        out[j, 1] = s[j] * fx + c[j] * fy
        out[j, 2] = torque - ground * yaw * omega


@njit(cache=True)
def landings(idx, step, rows_of, out):  # pragma: no cover - compiled
    """Writes into ``out`` which of the robots ``idx`` (their positions ``j``) put a foot down this
    step, and returns how many."""
    k = 0
    for j in range(idx.shape[0]):
        i = idx[j]
        for leg in range(6):
            if rows_of[i, step[i], TOUCHDOWN, leg] > 0.5:
                out[k] = j
                k += 1
                break
    return k


@njit(cache=True)
def tick(idx, clock, step_count, step, length, dt, ended):  # pragma: no cover - compiled
    """One step ``dt`` on the clocks of the robots ``idx`` and in their half cycles; writes the
    robots whose half cycle has ended into ``ended`` and returns how many."""
    k = 0
    for j in range(idx.shape[0]):
        i = idx[j]
        clock[i] += dt
        step_count[i] += 1
        step[i] += 1
        if step[i] == length[i]:
            ended[k] = i
            k += 1
    return k


