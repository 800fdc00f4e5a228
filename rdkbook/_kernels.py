"""The compiled hot loops of the lazy planner (numba, cached): successors, ARA*, the 2-D Dijkstra.

Read :func:`rdkbook.search.arastar` for the algorithm; these are the same lines over flat arrays
(see :mod:`rdkbook.fastsearch`, which drives them, and :mod:`rdkbook.lazy`, which makes the arrays).

The lattice tuple ``lat`` holds, in this order::

    vx, vy        int64 (16,)        direction vector of each heading (one step, in cells)
    steps         int64 (n_steps,)   straight segment lengths in steps, ascending
    dks           int64 (n_turns,)   heading changes of the turn/corner primitives, in primitive order
    exit_n        int64 (16,)        steps of the exit segment of a corner ending at heading k
    step_d2       int32 (16, ny, nx) min d² over the supercover of ONE step from each cell (0: blocked)
    step_terr     int8  (16, ny, nx) max terrain index over those cells
    exit_d2       int32 (16, ny, nx) the same over a whole exit segment (corners only)
    exit_terr     int8  (16, ny, nx)
    sweep         uint16 (ny, nx)    bit k: turning between k and k + 1 in this cell collides
    shape         int64 (16, n_prim) cost-table row of primitive i at heading k
    d2_rank       int32 (max d² + 1,) cost-table column of a clearance d²
    charge        bool               corners (True) or free turns (False)

and the cost table ``cost[shape, terrain, d2 rank]`` is eq. 9 for one μ.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit

N_HEADINGS = 16
#: Bits of the per-state flags.
TOUCHED, CLOSED, INCONS = 1, 2, 4
#: What :func:`improve_path` returns.
DONE, PAUSED, GROW = 0, 1, 2


@njit(cache=True)
def expand(s, lat, cost, out_t, out_c):
    """Write the successors of state ``s`` and their costs to ``out_t``/``out_c`` in primitive order
    (straight segments by length, then the turns/corners in ``dks`` order); return how many."""
    vx, vy, steps, dks, exit_n, step_d2, step_terr, exit_d2, exit_terr, sweep, shape, d2_rank, charge = lat
    ny = step_d2.shape[1]
    nx = step_d2.shape[2]
    ncell = ny * nx
    k = s // ncell
    rest = s - k * ncell
    r = rest // nx
    c = rest - r * nx
    n = 0
    dx = vx[k]
    dy = vy[k]
    n_steps = steps.shape[0]
    i = 0
    mind2 = np.int32(2147483647)
    maxt = np.int8(0)
    for t in range(steps[n_steps - 1]):
        rr = r + t * dy
        cc = c + t * dx
        if rr < 0 or rr >= ny or cc < 0 or cc >= nx:
            break
        d2 = step_d2[k, rr, cc]
        if d2 == 0:
            break
        if d2 < mind2:
            mind2 = d2
        te = step_terr[k, rr, cc]
        if te > maxt:
            maxt = te
        if t + 1 == steps[i]:
            out_t[n] = (k * ny + r + (t + 1) * dy) * nx + c + (t + 1) * dx
            out_c[n] = cost[shape[k, i], maxt, d2_rank[mind2]]
            n += 1
            i += 1
    bits = np.int64(sweep[r, c])
    for q in range(dks.shape[0]):
        d = dks[q]
        k1 = (k + d + N_HEADINGS) % N_HEADINGS
        blocked = False
        if d > 0:
            for h in range(d):
                if (bits >> ((k + h) % N_HEADINGS)) & 1:
                    blocked = True
                    break
        else:
            for h in range(-d):
                if (bits >> ((k - h - 1 + N_HEADINGS) % N_HEADINGS)) & 1:
                    blocked = True
                    break
        if blocked:
            continue
        if charge:
            e = exit_d2[k1, r, c]
            if e == 0:
                continue
            m = exit_n[k1]
            out_t[n] = (k1 * ny + r + m * vy[k1]) * nx + c + m * vx[k1]
            out_c[n] = cost[shape[k, n_steps + q], exit_terr[k1, r, c], d2_rank[e]]
        else:
            out_t[n] = (k1 * ny + r) * nx + c
            out_c[n] = cost[shape[k, n_steps + q], 0, 0]
        n += 1
    return n


@njit(cache=True)
def edge_info(a, b, lat):
    """``(primitive, d², terrain)`` of the edge ``a → b`` (``(-1, 0, 0)`` if there is none); the
    cheapest if there were several (there are not on this lattice)."""
    vx, vy, steps, dks, exit_n, step_d2, step_terr, exit_d2, exit_terr, sweep, shape, d2_rank, charge = lat
    ny = step_d2.shape[1]
    nx = step_d2.shape[2]
    ncell = ny * nx
    k = a // ncell
    rest = a - k * ncell
    r = rest // nx
    c = rest - r * nx
    n_steps = steps.shape[0]
    mind2 = np.int32(2147483647)
    maxt = np.int8(0)
    i = 0
    for t in range(steps[n_steps - 1]):
        rr = r + t * vy[k]
        cc = c + t * vx[k]
        if rr < 0 or rr >= ny or cc < 0 or cc >= nx:
            break
        d2 = step_d2[k, rr, cc]
        if d2 == 0:
            break
        mind2 = min(mind2, d2)
        maxt = max(maxt, step_terr[k, rr, cc])
        if t + 1 == steps[i]:
            if (k * ny + r + (t + 1) * vy[k]) * nx + c + (t + 1) * vx[k] == b:
                return i, np.int64(mind2), np.int64(maxt)
            i += 1
    for q in range(dks.shape[0]):
        k1 = (k + dks[q] + N_HEADINGS) % N_HEADINGS
        if charge:
            m = exit_n[k1]
            if (k1 * ny + r + m * vy[k1]) * nx + c + m * vx[k1] == b:
                return n_steps + q, np.int64(exit_d2[k1, r, c]), np.int64(exit_terr[k1, r, c])
        elif (k1 * ny + r) * nx + c == b:
            return n_steps + q, np.int64(0), np.int64(0)
    return -1, np.int64(0), np.int64(0)


# ---------------------------------------------------------------------- the heap of OPEN
@njit(cache=True, inline="always")
def _less(hf, hh, hc, i, j):
    """Entry i before entry j: smaller fvalue, then smaller h, then earlier insertion."""
    if hf[i] != hf[j]:
        return hf[i] < hf[j]
    if hh[i] != hh[j]:
        return hh[i] < hh[j]
    return hc[i] < hc[j]


@njit(cache=True, inline="always")
def _swap(hf, hh, hc, hs, i, j):
    hf[i], hf[j] = hf[j], hf[i]
    hh[i], hh[j] = hh[j], hh[i]
    hc[i], hc[j] = hc[j], hc[i]
    hs[i], hs[j] = hs[j], hs[i]


@njit(cache=True)
def _sift_down(hf, hh, hc, hs, i, size):
    while True:
        left = 2 * i + 1
        if left >= size:
            return
        best = left
        right = left + 1
        if right < size and _less(hf, hh, hc, right, left):
            best = right
        if _less(hf, hh, hc, best, i):
            _swap(hf, hh, hc, hs, i, best)
            i = best
        else:
            return


@njit(cache=True)
def _push(hf, hh, hc, hs, size, f, h, key, s):
    i = size
    hf[i] = f
    hh[i] = h
    hc[i] = key
    hs[i] = s
    while i > 0:
        up = (i - 1) // 2
        if _less(hf, hh, hc, i, up):
            _swap(hf, hh, hc, hs, i, up)
            i = up
        else:
            break
    return size + 1


@njit(cache=True)
def _pop(hf, hh, hc, hs, size):
    size -= 1
    if size > 0:
        hf[0] = hf[size]
        hh[0] = hh[size]
        hc[0] = hc[size]
        hs[0] = hs[size]
        _sift_down(hf, hh, hc, hs, 0, size)
    return size


# ---------------------------------------------------------------------- ARA*
@njit(cache=True, inline="always")
def _h(s, hgrid, tb, ncell):
    k = s // ncell
    return hgrid[s - k * ncell] + tb[k]


@njit(cache=True)
def improve_path(goal, eps, hgrid, tb, lat, cost, g, parent, key_of, flags, heap, incons, touched, ctr,
                 max_expansions, out_t, out_c):
    """Lines 02–13 of ARA* until OPEN says stop (``DONE``), ``max_expansions`` more states were
    expanded (``PAUSED``: the caller reads the clock and calls again) or a container is nearly
    full (``GROW``: the caller enlarges it and calls again).  ``ctr`` holds
    ``[counter, expansions, heap size, incons size, touched size]``."""
    hf, hh, hc, hs = heap
    ncell = hgrid.shape[0]
    counter = ctr[0]
    expansions = ctr[1]
    size = ctr[2]
    n_incons = ctr[3]
    n_touched = ctr[4]
    room = out_t.shape[0]
    h_goal = _h(goal, hgrid, tb, ncell)
    g_goal = g[goal] if flags[goal] & TOUCHED else np.inf
    done = 0
    status = DONE
    while size > 0:
        s = hs[0]
        if key_of[s] != hc[0]:                          # a stale entry
            size = _pop(hf, hh, hc, hs, size)
            continue
        if not g_goal + eps * h_goal > hf[0]:           # 02
            break
        if done >= max_expansions:
            status = PAUSED
            break
        if size + room > hf.shape[0] or n_incons + room > incons.shape[0] or n_touched + room > touched.shape[0]:
            status = GROW
            break
        size = _pop(hf, hh, hc, hs, size)               # 03
        key_of[s] = 0
        flags[s] |= CLOSED                              # 04
        expansions += 1
        done += 1
        g_s = g[s]
        m = expand(s, lat, cost, out_t, out_c)          # 05
        for j in range(m):
            t = out_t[j]
            new = g_s + out_c[j]
            ft = flags[t]
            if ft & TOUCHED:
                if not new < g[t]:                      # 06–08
                    continue
            else:
                if not new < np.inf:
                    continue
                ft |= TOUCHED
                touched[n_touched] = t
                n_touched += 1
            g[t] = new                                  # 09
            parent[t] = s
            if t == goal:
                g_goal = new
            if not ft & CLOSED:                         # 10–11
                counter += 1
                key_of[t] = counter
                h_t = _h(t, hgrid, tb, ncell)
                size = _push(hf, hh, hc, hs, size, new + eps * h_t, h_t, counter, t)
            elif not ft & INCONS:                       # 12–13
                ft |= INCONS
                incons[n_incons] = t
                n_incons += 1
            flags[t] = ft
    ctr[0] = counter
    ctr[1] = expansions
    ctr[2] = size
    ctr[3] = n_incons
    ctr[4] = n_touched
    return status


@njit(cache=True)
def start_search(start, eps, hgrid, tb, g, parent, key_of, flags, heap, touched, ctr):
    """Lines 01'–03': g(start) = 0, OPEN = {start}."""
    hf, hh, hc, hs = heap
    ncell = hgrid.shape[0]
    g[start] = 0.0
    parent[start] = -1
    flags[start] = TOUCHED
    touched[0] = start
    key_of[start] = 1
    h = _h(start, hgrid, tb, ncell)
    hf[0] = eps * h
    hh[0] = h
    hc[0] = 1
    hs[0] = start
    ctr[0] = 1
    ctr[1] = 0
    ctr[2] = 1
    ctr[3] = 0
    ctr[4] = 1


@njit(cache=True)
def reset(key_of, flags, touched, ctr):
    """Forget a search: clear the flags and OPEN keys of the states it touched."""
    for i in range(ctr[4]):
        s = touched[i]
        flags[s] = 0
        key_of[s] = 0
    ctr[:] = 0


@njit(cache=True)
def lower_bound(hgrid, tb, g, key_of, heap, incons, ctr):
    """``min_{s ∈ OPEN ∪ INCONS} (g(s) + h(s))`` (lines 05'/13'); ``inf`` if both are empty."""
    hf, hh, hc, hs = heap
    ncell = hgrid.shape[0]
    lower = np.inf
    for i in range(ctr[2]):
        s = hs[i]
        if key_of[s] == hc[i]:
            v = g[s] + _h(s, hgrid, tb, ncell)
            if v < lower:
                lower = v
    for i in range(ctr[3]):
        s = incons[i]
        v = g[s] + _h(s, hgrid, tb, ncell)
        if v < lower:
            lower = v
    return lower


@njit(cache=True)
def back_path(goal, parent, lat, cost, out_t, out_c):
    """The path from the start to ``goal`` along the back-pointers and its cost, summed in path order
    with each edge's cost the least of the edges between its two states."""
    n = 1
    s = goal
    while parent[s] != -1:
        s = parent[s]
        n += 1
    path = np.empty(n, dtype=np.int64)
    s = goal
    for i in range(n - 1, -1, -1):
        path[i] = s
        s = parent[s]
    total = 0.0
    for i in range(n - 1):
        m = expand(path[i], lat, cost, out_t, out_c)
        best = np.inf
        for j in range(m):
            if out_t[j] == path[i + 1] and out_c[j] < best:
                best = out_c[j]
        total += best
    return path, total


@njit(cache=True)
def reopen(eps, hgrid, tb, g, key_of, flags, heap, incons, touched, ctr):
    """Lines 09'–11': INCONS into OPEN with new keys, every priority recomputed for the new ε,
    CLOSED emptied.  The heap must have room for ``heap size + incons size`` entries."""
    hf, hh, hc, hs = heap
    ncell = hgrid.shape[0]
    m = 0
    for i in range(ctr[2]):                             # the live entries of OPEN, in heap order
        s = hs[i]
        if key_of[s] == hc[i]:
            hs[m] = s
            hc[m] = hc[i]
            m += 1
    counter = ctr[0]
    for i in range(ctr[3]):                             # 09'
        s = incons[i]
        counter += 1
        key_of[s] = counter
        flags[s] &= ~INCONS
        hs[m] = s
        hc[m] = counter
        m += 1
    for i in range(m):                                  # 10'
        h = _h(hs[i], hgrid, tb, ncell)
        hh[i] = h
        hf[i] = g[hs[i]] + eps * h
    for i in range(m // 2 - 1, -1, -1):
        _sift_down(hf, hh, hc, hs, i, m)
    for i in range(ctr[4]):                             # 11'
        s = touched[i]
        flags[s] &= ~CLOSED
    ctr[0] = counter
    ctr[2] = m
    ctr[3] = 0


# ---------------------------------------------------------------------- the 2-D heuristic
@njit(cache=True)
def grid_dijkstra(rates, goal, moves, move_len):
    """Dijkstra from cell ``goal`` over the cells of finite ``rates`` (``(ny, nx)``), moving by
    ``moves`` (``(m, 2)`` as ``(drow, dcol)``) at cost ``move_len[i] · max(rate(a), rate(b))`` —
    :func:`rdkbook.heuristic.grid_graph` and scipy's Dijkstra without the sparse matrix."""
    ny, nx = rates.shape
    n = ny * nx
    dist = np.full(n, np.inf)
    done = np.zeros(n, dtype=np.bool_)
    cap = 1 << 12
    hd = np.empty(cap)
    hn = np.empty(cap, dtype=np.int64)
    size = 0
    dist[goal] = 0.0
    hd[0] = 0.0
    hn[0] = goal
    size = 1
    n_moves = moves.shape[0]
    while size > 0:
        d = hd[0]
        a = hn[0]
        size -= 1
        if size > 0:                                    # pop: sift the last entry down from the root
            ld = hd[size]
            ln = hn[size]
            i = 0
            while True:
                child = 2 * i + 1
                if child >= size:
                    break
                if child + 1 < size and hd[child + 1] < hd[child]:
                    child += 1
                if hd[child] < ld:
                    hd[i] = hd[child]
                    hn[i] = hn[child]
                    i = child
                else:
                    break
            hd[i] = ld
            hn[i] = ln
        if done[a]:
            continue
        done[a] = True
        ra = a // nx
        ca = a - ra * nx
        rate_a = rates[ra, ca]
        for q in range(n_moves):
            rb = ra + moves[q, 0]
            cb = ca + moves[q, 1]
            if rb < 0 or rb >= ny or cb < 0 or cb >= nx:
                continue
            rate_b = rates[rb, cb]
            if not rate_b < np.inf:
                continue
            b = rb * nx + cb
            if done[b]:
                continue
            nd = d + move_len[q] * max(rate_a, rate_b)
            if nd < dist[b]:
                dist[b] = nd
                if size == cap:
                    cap *= 2
                    hd2 = np.empty(cap)
                    hn2 = np.empty(cap, dtype=np.int64)
                    hd2[:size] = hd[:size]
                    hn2[:size] = hn[:size]
                    hd = hd2
                    hn = hn2
                i = size
                size += 1
                while i > 0:
                    up = (i - 1) // 2
                    if nd < hd[up]:
                        hd[i] = hd[up]
                        hn[i] = hn[up]
                        i = up
                    else:
                        break
                hd[i] = nd
                hn[i] = b
    return dist.reshape(ny, nx)
