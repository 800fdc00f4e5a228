"""The compiled hot loops of the lazy planner (numba, cached): successors, ARA*, the 2-D Dijkstra.

Read :func:`rdkbook.planning.search.arastar` for the algorithm; these are the same lines over flat arrays
(see :mod:`rdkbook.planning.fastsearch`, which drives them, and :mod:`rdkbook.planning.lazy`, which makes the arrays).

The lattice tuple ``lat`` holds, in this order::

    vx, vy        int64 (16,)        direction vector of each heading (one step, in cells)
    steps         int64 (n_steps,)   straight segment lengths in steps, ascending
    dks           int64 (n_turns,)   heading changes of the turn/corner primitives, in primitive order
    exit_n        int64 (16,)        steps of the exit segment of a corner ending at heading k
    step          int32 (ny, nx, 16) ONE step of heading k from each cell: ``d² << 3 | terrain``
                                     (min d² and max terrain index over its supercover; 0: blocked)
    exit          int32 (ny, nx, 16) the same over a whole exit segment of heading k (corners only)
    sweep         uint16 (ny, nx)    bit k: turning between k and k + 1 in this cell collides
    turn          int32 (ny, nx, 16) turning between k and k + 1 in this cell: ``d² << 3 | terrain``
                                     (the smaller d² of the two headings; corners only)
    shape         int64 (16, n_prim) cost-table row of primitive i at heading k
    d2_rank       int32 (max d² + 1,) cost-table column of a clearance d²
    charge        bool               corners (True) or free turns (False)

and the cost table ``cost[shape, terrain, d2 rank]`` is eq. 9 for one μ; its last row is not a
shape but the risk term ``−μ log P`` of a corner's turn in place, by terrain and clearance.  The per-cell arrays are
cell-major (the 16 headings of a cell share a cache line): an expansion reads a few lines, not a
few dozen.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit

N_HEADINGS = 16
#: Bits of the per-state flags.
TOUCHED, CLOSED, INCONS = 1, 2, 4
#: What :func:`improve_path` returns.
DONE, PAUSED, GROW = 0, 1, 2


@njit(cache=True)
def expand(s, lat, cost, out_t, out_c):
    """Write the successors of state ``s`` and their costs to ``out_t``/``out_c`` in primitive order
    (straight segments by length, then the turns/corners in ``dks`` order); return how many."""
    vx, vy, steps, dks, exit_n, step, exit, sweep, turn, shape, d2_rank, charge = lat
    ny = step.shape[0]
    nx = step.shape[1]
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
    maxt = np.int32(0)
    for t in range(steps[n_steps - 1]):
        rr = r + t * dy
        cc = c + t * dx
        if rr < 0 or rr >= ny or cc < 0 or cc >= nx:
            break
        code = step[rr, cc, k]
        if code == 0:
            break
        mind2 = min(mind2, code >> 3)
        maxt = max(maxt, code & 7)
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
        tcode = np.int32(2147483647)
        for h in range(d if d > 0 else -d):
            pair = (k + h) % N_HEADINGS if d > 0 else (k - h - 1 + N_HEADINGS) % N_HEADINGS
            if (bits >> pair) & 1:
                blocked = True
                break
            if charge:
                tcode = min(tcode, turn[r, c, pair])
        if blocked:
            continue
        if charge:
            code = exit[r, c, k1]
            if code == 0:
                continue
            m = exit_n[k1]
            out_t[n] = (k1 * ny + r + m * vy[k1]) * nx + c + m * vx[k1]
            out_c[n] = (cost[shape[k, n_steps + q], code & 7, d2_rank[code >> 3]]
                        + cost[cost.shape[0] - 1, tcode & 7, d2_rank[tcode >> 3]])
        else:
            out_t[n] = (k1 * ny + r) * nx + c
            out_c[n] = cost[shape[k, n_steps + q], 0, 0]
        n += 1
    return n


@njit(cache=True)
def expand_all(n_states, lat, cost, n_primitives):
    """Every state's successors, in compressed sparse rows ``(indptr, targets, costs)`` — the eager
    lattice's form, for comparing the two."""
    indptr = np.zeros(n_states + 1, dtype=np.int64)
    targets = np.empty(n_states * n_primitives, dtype=np.int64)
    costs = np.empty(n_states * n_primitives)
    out_t = np.empty(n_primitives, dtype=np.int64)
    out_c = np.empty(n_primitives)
    n = 0
    for s in range(n_states):
        m = expand(s, lat, cost, out_t, out_c)
        for j in range(m):
            targets[n] = out_t[j]
            costs[n] = out_c[j]
            n += 1
        indptr[s + 1] = n
    return indptr, targets[:n].copy(), costs[:n].copy()


@njit(cache=True)
def turn_code(lat, k, r, c, d):
    """``d² << 3 | terrain`` of turning by ``d`` headings from ``k`` in cell ``(r, c)``: the
    smallest ``d²`` over the headings turned through."""
    turn = lat[8]
    tcode = np.int32(2147483647)
    for h in range(d if d > 0 else -d):
        pair = (k + h) % N_HEADINGS if d > 0 else (k - h - 1 + N_HEADINGS) % N_HEADINGS
        tcode = min(tcode, turn[r, c, pair])
    return tcode


@njit(cache=True)
def edge_info(a, b, lat):
    """``(primitive, d², terrain)`` of the edge ``a → b`` (``(-1, 0, 0)`` if there is none)."""
    vx, vy, steps, dks, exit_n, step, exit, sweep, turn, shape, d2_rank, charge = lat
    ny = step.shape[0]
    nx = step.shape[1]
    ncell = ny * nx
    k = a // ncell
    rest = a - k * ncell
    r = rest // nx
    c = rest - r * nx
    n_steps = steps.shape[0]
    mind2 = np.int32(2147483647)
    maxt = np.int32(0)
    i = 0
    for t in range(steps[n_steps - 1]):
        rr = r + t * vy[k]
        cc = c + t * vx[k]
        if rr < 0 or rr >= ny or cc < 0 or cc >= nx:
            break
        code = step[rr, cc, k]
        if code == 0:
            break
        mind2 = min(mind2, code >> 3)
        maxt = max(maxt, code & 7)
        if t + 1 == steps[i]:
            if (k * ny + r + (t + 1) * vy[k]) * nx + c + (t + 1) * vx[k] == b:
                return i, np.int64(mind2), np.int64(maxt)
            i += 1
    for q in range(dks.shape[0]):
        k1 = (k + dks[q] + N_HEADINGS) % N_HEADINGS
        if charge:
            m = exit_n[k1]
            if (k1 * ny + r + m * vy[k1]) * nx + c + m * vx[k1] == b:
                code = exit[r, c, k1]
                return n_steps + q, np.int64(code >> 3), np.int64(code & 7)
        elif (k1 * ny + r) * nx + c == b:
            return n_steps + q, np.int64(0), np.int64(0)
    return -1, np.int64(0), np.int64(0)


# ---------------------------------------------------------------------- per-state records
# Each state has one 16-byte record: g (float64), then two int32 — its back-pointer and
# ``heap position + 1`` (0: not in OPEN) shifted left by 3 over the flag bits TOUCHED, CLOSED,
# INCONS.  The caller passes two views of the same zeroed buffer: ``g`` (n,) and ``meta`` (n, 4)
# int32 (columns 2 and 3).  One record per cache-line quarter: a successor costs one miss, not four.
@njit(cache=True, inline="always")
def _flags(meta, s):
    return meta[s, 3] & 7


@njit(cache=True, inline="always")
def _set_flags(meta, s, f):
    meta[s, 3] = (meta[s, 3] & ~np.int32(7)) | f


@njit(cache=True, inline="always")
def _set_pos(meta, s, p):
    meta[s, 3] = (np.int32(p) << 3) | (meta[s, 3] & 7)


# ---------------------------------------------------------------------- the heap of OPEN
# OPEN is a 4-ary heap (half the depth of a binary one) of rows ``(fvalue, h, key number, state)``
# of a float64 array (one cache line holds two rows) with each state's position in its record.  A state whose g improves while in
# OPEN gets its row re-keyed in place — the same key the reference's lazy deletion pushes, so the
# pops come in the same order without stale entries to skip.
@njit(cache=True, inline="always")
def _less(heap, i, f, h, c):
    """Row i before the key (f, h, c): smaller fvalue, then smaller h, then earlier insertion."""
    if heap[i, 0] != f:
        return heap[i, 0] < f
    if heap[i, 1] != h:
        return heap[i, 1] < h
    return heap[i, 2] < c


@njit(cache=True)
def _sift_up(heap, meta, i):
    f, h, c, s = heap[i, 0], heap[i, 1], heap[i, 2], heap[i, 3]
    while i > 0:
        up = (i - 1) >> 2
        if _less(heap, up, f, h, c):
            break
        heap[i, 0], heap[i, 1], heap[i, 2], heap[i, 3] = heap[up, 0], heap[up, 1], heap[up, 2], heap[up, 3]
        _set_pos(meta, np.int64(heap[i, 3]), i + 1)
        i = up
    heap[i, 0], heap[i, 1], heap[i, 2], heap[i, 3] = f, h, c, s
    _set_pos(meta, np.int64(s), i + 1)
    return i


@njit(cache=True)
def _sift_down(heap, meta, i, size):
    f, h, c, s = heap[i, 0], heap[i, 1], heap[i, 2], heap[i, 3]
    while True:
        first = 4 * i + 1
        if first >= size:
            break
        child = first
        for other in range(first + 1, min(first + 4, size)):
            if _less(heap, other, heap[child, 0], heap[child, 1], heap[child, 2]):
                child = other
        if not _less(heap, child, f, h, c):
            break
        heap[i, 0], heap[i, 1], heap[i, 2], heap[i, 3] = (heap[child, 0], heap[child, 1], heap[child, 2],
                                                          heap[child, 3])
        _set_pos(meta, np.int64(heap[i, 3]), i + 1)
        i = child
    heap[i, 0], heap[i, 1], heap[i, 2], heap[i, 3] = f, h, c, s
    _set_pos(meta, np.int64(s), i + 1)


@njit(cache=True)
def _push(heap, meta, size, f, h, key, s):
    """Insert ``s`` with key (f, h, key), or re-key it if it is in OPEN already; the new size."""
    p = meta[s, 3] >> 3
    if p > 0:
        i = p - 1
        heap[i, 0], heap[i, 1], heap[i, 2] = f, h, key
        i = _sift_up(heap, meta, i)
        _sift_down(heap, meta, i, size)
        return size
    heap[size, 0], heap[size, 1], heap[size, 2], heap[size, 3] = f, h, key, s
    _sift_up(heap, meta, size)
    return size + 1


@njit(cache=True)
def _pop(heap, meta, size):
    """Remove the first row (its state leaves OPEN); the new size."""
    _set_pos(meta, np.int64(heap[0, 3]), 0)
    size -= 1
    if size > 0:
        heap[0, 0], heap[0, 1], heap[0, 2], heap[0, 3] = heap[size, 0], heap[size, 1], heap[size, 2], heap[size, 3]
        _sift_down(heap, meta, 0, size)
    return size


# ---------------------------------------------------------------------- ARA*
@njit(cache=True, inline="always")
def _h(s, hgrid, tb, ncell):
    k = s // ncell
    return hgrid[s - k * ncell] + tb[k]


@njit(cache=True)
def improve_path(goal, eps, hgrid, tb, lat, cost, g, meta, heap, incons, touched, ctr,
                 max_expansions, out_t, out_c):
    """Lines 02–13 of ARA* until OPEN says stop (``DONE``), ``max_expansions`` more states were
    expanded (``PAUSED``: the caller reads the clock and calls again) or a container is nearly
    full (``GROW``: the caller enlarges it and calls again).  ``ctr`` holds
    ``[counter, expansions, heap size, incons size, touched size]``."""
    ncell = hgrid.shape[0]
    counter = ctr[0]
    expansions = ctr[1]
    size = ctr[2]
    n_incons = ctr[3]
    n_touched = ctr[4]
    room = out_t.shape[0]
    h_goal = _h(goal, hgrid, tb, ncell)
    g_goal = g[goal] if _flags(meta, goal) & TOUCHED else np.inf
    done = 0
    status = DONE
    while size > 0:
        if not g_goal + eps * h_goal > heap[0, 0]:      # 02
            break
        if done >= max_expansions:
            status = PAUSED
            break
        if size + room > heap.shape[0] or n_incons + room > incons.shape[0] or n_touched + room > touched.shape[0]:
            status = GROW
            break
        s = np.int64(heap[0, 3])
        size = _pop(heap, meta, size)                   # 03
        meta[s, 3] |= CLOSED                            # 04
        expansions += 1
        done += 1
        g_s = g[s]
        m = expand(s, lat, cost, out_t, out_c)          # 05
        for j in range(m):
            t = out_t[j]
            new = g_s + out_c[j]
            ft = meta[t, 3]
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
            meta[t, 2] = s
            if t == goal:
                g_goal = new
            if not ft & CLOSED:                         # 10–11
                meta[t, 3] = ft
                counter += 1
                h_t = _h(t, hgrid, tb, ncell)
                size = _push(heap, meta, size, new + eps * h_t, h_t, counter, t)
            else:
                if not ft & INCONS:                     # 12–13
                    ft |= INCONS
                    incons[n_incons] = t
                    n_incons += 1
                meta[t, 3] = ft
    ctr[0] = counter
    ctr[1] = expansions
    ctr[2] = size
    ctr[3] = n_incons
    ctr[4] = n_touched
    return status


@njit(cache=True)
def start_search(start, eps, hgrid, tb, g, meta, heap, touched, ctr):
    """Lines 01'–03': g(start) = 0, OPEN = {start}."""
    ncell = hgrid.shape[0]
    g[start] = 0.0
    meta[start, 2] = -1
    meta[start, 3] = (1 << 3) | TOUCHED
    touched[0] = start
    h = _h(start, hgrid, tb, ncell)
    heap[0, 0], heap[0, 1], heap[0, 2], heap[0, 3] = eps * h, h, 1, start
    ctr[0] = 1
    ctr[1] = 0
    ctr[2] = 1
    ctr[3] = 0
    ctr[4] = 1


@njit(cache=True)
def reset(meta, touched, ctr):
    """Forget a search: clear the flags and heap positions of the states it touched."""
    for i in range(ctr[4]):
        meta[touched[i], 3] = 0
    ctr[:] = 0


@njit(cache=True)
def lower_bound(hgrid, tb, g, heap, incons, ctr):
    """``min_{s ∈ OPEN ∪ INCONS} (g(s) + h(s))`` (lines 05'/13'); ``inf`` if both are empty."""
    ncell = hgrid.shape[0]
    lower = np.inf
    for i in range(ctr[2]):
        s = np.int64(heap[i, 3])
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
def back_path(goal, meta, lat, cost, out_t, out_c):
    """The path from the start to ``goal`` along the back-pointers and its cost, summed in path order
    with each edge's cost the least of the edges between its two states."""
    n = 1
    s = np.int64(goal)
    while meta[s, 2] != -1:
        s = np.int64(meta[s, 2])
        n += 1
    path = np.empty(n, dtype=np.int64)
    s = np.int64(goal)
    for i in range(n - 1, -1, -1):
        path[i] = s
        s = np.int64(meta[s, 2])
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
def reopen(eps, hgrid, tb, g, meta, heap, incons, touched, ctr):
    """Lines 09'–11': INCONS into OPEN with new keys, every priority recomputed for the new ε,
    CLOSED emptied.  The heap must have room for ``heap size + incons size`` rows."""
    ncell = hgrid.shape[0]
    m = ctr[2]
    counter = ctr[0]
    for i in range(ctr[3]):                             # 09'
        s = incons[i]
        counter += 1
        meta[s, 3] &= ~np.int32(INCONS)
        heap[m, 2] = counter
        heap[m, 3] = s
        m += 1
    for i in range(ctr[4]):                             # 11'
        meta[touched[i], 3] &= ~np.int32(CLOSED)
    for i in range(m):                                  # 10'
        s = np.int64(heap[i, 3])
        h = _h(s, hgrid, tb, ncell)
        heap[i, 1] = h
        heap[i, 0] = g[s] + eps * h
        _set_pos(meta, s, i + 1)
    for i in range((m - 2) // 4, -1, -1):
        _sift_down(heap, meta, i, m)
    ctr[0] = counter
    ctr[2] = m
    ctr[3] = 0


# ---------------------------------------------------------------------- the 2-D heuristic
@njit(cache=True)
def grid_dijkstra(rates, goal, moves, move_len):
    """Dijkstra from cell ``goal`` over the cells of finite ``rates`` (``(ny, nx)``), moving by
    ``moves`` (``(m, 2)`` as ``(drow, dcol)``) at cost ``move_len[i] · max(rate(a), rate(b))`` —
    :func:`rdkbook.planning.heuristic.grid_graph` and scipy's Dijkstra without the sparse matrix (the same
    distances: each is the least ``d(a) + w(a, b)`` over its settled neighbours)."""
    ny, nx = rates.shape
    n = ny * nx
    dist = np.full(n, np.inf)
    done = np.zeros(n, dtype=np.bool_)
    pos = np.zeros(n, dtype=np.int32)       # heap index + 1 of a queued cell
    hd = np.empty(n)
    hn = np.empty(n, dtype=np.int32)
    dist[goal] = 0.0
    hd[0] = 0.0
    hn[0] = goal
    pos[goal] = 1
    size = 1
    n_moves = moves.shape[0]
    while size > 0:
        d = hd[0]
        a = np.int64(hn[0])
        pos[a] = 0
        done[a] = True
        size -= 1
        if size > 0:                                    # the last row sifts down from the root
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
                    pos[hn[i]] = i + 1
                    i = child
                else:
                    break
            hd[i] = ld
            hn[i] = ln
            pos[ln] = i + 1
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
                i = pos[b] - 1
                if i < 0:
                    i = size
                    size += 1
                while i > 0:                            # sift up
                    up = (i - 1) >> 1
                    if nd < hd[up]:
                        hd[i] = hd[up]
                        hn[i] = hn[up]
                        pos[hn[i]] = i + 1
                        i = up
                    else:
                        break
                hd[i] = nd
                hn[i] = b
                pos[b] = i + 1
    return dist.reshape(ny, nx)


# ---------------------------------------------------------------------- configuration space
@njit(cache=True)
def any_in_runs(csum, runs, ny, nx):
    """``out[i, j]``: some run ``(u, a, b)`` of the kernel covers a marked cell, i.e.
    ``csum[i + u, j + b] != csum[i + u, j + a]`` (``csum``: row-wise cumulative counts with a leading
    zero column, of the grid padded by the kernel's radius)."""
    out = np.zeros((ny, nx), dtype=np.int32)  # OR of count differences: vectorises, unlike bools
    for q in range(runs.shape[0]):
        u, a, b = runs[q, 0], runs[q, 1], runs[q, 2]
        for i in range(ny):
            ra = csum[i + u, a:a + nx]
            rb = csum[i + u, b:b + nx]
            o = out[i]
            for j in range(nx):
                o[j] |= rb[j] - ra[j]
    return out != 0


@njit(cache=True)
def squared_edt(feature):
    """Exact squared Euclidean distance (cells², int64) from every cell to the nearest ``feature``
    cell (Felzenszwalb & Huttenlocher's two passes: columns, then the lower envelope of parabolas
    along rows).  Every column must hold a feature (the caller pads the grid with a ring of them)."""
    ny, nx = feature.shape
    big = np.int64(1) << 40
    col = np.empty((ny, nx), dtype=np.int64)
    last = np.full(nx, -big, dtype=np.int64)
    for r in range(ny):                 # distance along the column to the nearest feature above …
        for c in range(nx):
            if feature[r, c]:
                last[c] = r
            col[r, c] = r - last[c]
    last[:] = big
    for r in range(ny - 1, -1, -1):     # … or below
        for c in range(nx):
            if feature[r, c]:
                last[c] = r
            d = last[c] - r
            if d < col[r, c]:
                col[r, c] = d
    out = np.empty((ny, nx), dtype=np.int64)
    f = np.empty(nx, dtype=np.int64)
    v = np.empty(nx, dtype=np.int64)
    z = np.empty(nx + 1)
    for r in range(ny):
        for q in range(nx):
            f[q] = col[r, q] * col[r, q]
        k = 0
        v[0] = 0
        z[0] = -np.inf
        z[1] = np.inf
        for q in range(1, nx):
            s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * (q - v[k]))
            while s <= z[k]:
                k -= 1
                s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * (q - v[k]))
            k += 1
            v[k] = q
            z[k] = s
            z[k + 1] = np.inf
        k = 0
        for p in range(nx):
            while z[k + 1] < p:
                k += 1
            out[r, p] = (p - v[k]) * (p - v[k]) + f[v[k]]
    return out


# ---------------------------------------------------------------------- the lazy lattice's arrays
# :func:`rdkbook.planning.lazy.build_lazy_lattice` makes its per-cell arrays here, each in one pass
# over the map, row by row: what a row needs of the configuration space (a few rows of each
# heading) stays in cache, the cell-major arrays are written as they will be read (into arrays
# numpy allocates, asking the operating system for large pages), and no array of the whole
# configuration space is transposed, converted or held twice.
@njit(cache=True)
def d2_histogram(distance2):
    """How many states have each ``d²`` (int64 array ``(max d² + 1,)``; ``np.bincount`` without
    converting the configuration space to int64 first)."""
    top = 0
    flat = distance2.ravel()
    for i in range(flat.shape[0]):
        if flat[i] > top:
            top = flat[i]
    counts = np.zeros(top + 1, dtype=np.int64)
    for i in range(flat.shape[0]):
        counts[flat[i]] += 1
    return counts


@njit(cache=True)
def cover_codes(distance2, terrain, cover, cover_at, out):
    """Write to ``out``, int32 ``(ny, nx, 16)``: for each cell and heading ``k``, the least ``d²`` and
    the roughest terrain of heading ``k`` over the cells ``(r + dr, c + dc)`` of
    ``cover[cover_at[k]:cover_at[k + 1]]``, packed ``d² << 3 | terrain``; 0 when one of them is off
    the map or in collision.  Row by row, each heading's rows of the configuration space read in
    order (the loops over a row vectorise)."""
    n_k, ny, nx = distance2.shape
    d = np.empty(nx, dtype=np.int32)
    t = np.empty(nx, dtype=np.int8)
    for r in range(ny):
        for k in range(n_k):
            d[:] = 2147483647
            t[:] = 0
            for q in range(cover_at[k], cover_at[k + 1]):
                rr = r + cover[q, 0]
                dc = cover[q, 1]
                if rr < 0 or rr >= ny:
                    d[:] = 0
                    break
                lo = min(max(0, -dc), nx)  # the columns whose cell c + dc is on the map
                hi = max(min(nx, nx - dc), lo)
                d[:lo] = 0
                d[hi:] = 0
                # indices from 0 over slices: no wrap-around test, the loops vectorise
                dd, dt = d[lo:hi], t[lo:hi]
                rd, rt = distance2[k, rr, lo + dc:hi + dc], terrain[k, rr, lo + dc:hi + dc]
                for i in range(hi - lo):
                    if rd[i] < dd[i]:
                        dd[i] = rd[i]
                for i in range(hi - lo):
                    if rt[i] > dt[i]:
                        dt[i] = rt[i]
            o = out[r, :, k]
            for c in range(nx):
                o[c] = (d[c] << 3) | np.int32(t[c]) if d[c] > 0 else 0


@njit(cache=True)
def turn_codes(distance2, terrain, cap, out):
    """Write to ``out``, int32 ``(ny, nx, 16)``: turning between headings ``k`` and ``k + 1`` in each
    cell, packed ``d² << 3 | terrain`` — the smaller ``d²`` of the two headings capped at ``cap``,
    the terrain of heading ``k``; 0 in collision."""
    n_k, ny, nx = distance2.shape
    for r in range(ny):
        for k in range(n_k):
            row_a, row_b, row_t = distance2[k, r], distance2[(k + 1) % n_k, r], terrain[k, r]
            o = out[r, :, k]
            for c in range(nx):
                v = min(min(row_a[c], row_b[c]), cap)
                o[c] = (v << 3) | np.int32(row_t[c]) if v > 0 else 0
