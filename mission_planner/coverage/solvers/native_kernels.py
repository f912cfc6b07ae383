"""The native GTSP solver's compiled kernels: construction, descent, kicks, the walk.

:mod:`.native` prepares the arrays and runs the walks; everything here is numba, compiled
once and cached on disk (``cache=True``). The layout note below says how the arrays are
grouped; ``params`` carries the search's tuning values in the named slots.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = [
    "KICK_P",
    "SEGMENT_MAX",
    "cluster_opt",
    "construct",
    "descend",
    "finite_extent",
    "ils",
    "seed_tour",
]


# The search's tuning values travel to the kernels in one float array, ``params``; these are
# its slots (module constants, which numba compiles in).
KICK_P = 0  # probability a kick is a double bridge (else remove and reinsert)
_KICK_SEGMENT = 1  # longest segment a double bridge moves
_REMOVE_COUNT = 2  # most clusters a remove-reinsert kick takes out
_ACCEPT_SLACK = 3  # how much worse (metres) a walk may accept
_RESTART_AFTER = 4  # kicks without improvement before the walk goes back to its best
_EPS = 5  # what counts as an improvement (metres)
_FULL_SCAN = 6  # 1: reinsertion scans every position, not only the neighbour lists
_HAS_TWINS = 7  # 1: some vertices have a reversed twin (pass directions)
_DP_ANCHOR = 8  # the cluster the direction DP starts from (a smallest one)
SEGMENT_MAX = 9  # longest segment 2-opt reverses (shorter when reversal costs differ)

# --------------------------------------------------------------------------------------------
# numba kernels (private). Positions are cyclic; arc t joins position t to position t + 1.
# Arrays are passed one by one, in groups that keep the same names and order everywhere
# (numba compiles much faster that way than with tuples of arrays):
#
#   problem  w, cstart, cmem, twin, nb, nbd, params   (read-only)
#   tour     tour (rows: cluster at each position, vertex at each position, position of each
#            cluster), arcs, prefix
#   work     tmp, tmpa, queue, inq   (queue[m] holds the queue length)
#   dp       dist, parent, newv
#   links    lk (rows: next, previous, vertex and removal list, by cluster), removed, arcs_c,
#            dirty
#
# nb[0] / nb[1] are the nearest successor / predecessor clusters of each cluster and nbd their
# contracted distances. arcs[:, t] caches four costs of arc t (u = vt[t], v = vt[t + 1]):
# w[u, v], w[v, u], w[tw v, tw u], w[tw u, tw v]. A reversal only permutes them, so a move
# looks W up only at its few junctions. prefix[i] are the running sums of arcs[i] (i < 3), so
# any segment's forward, reversed or reversed-twin cost is O(1).

_INLINE = {"cache": True, "inline": "always", "nogil": True}


@njit(**_INLINE)
def _rand(rng):  # pragma: no cover - xorshift64*
    x = rng[0]
    x ^= x >> np.uint64(12)
    x ^= x << np.uint64(25)
    x ^= x >> np.uint64(27)
    rng[0] = x
    return x * np.uint64(2685821657736338717)


@njit(**_INLINE)
def _randint(rng, n):  # pragma: no cover - uniform in [0, n)
    return np.int64(_rand(rng) % np.uint64(n))


@njit(**_INLINE)
def _uniform(rng):  # pragma: no cover - uniform in [0, 1)
    return np.float64(_rand(rng) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(**_INLINE)
def _csum(p, start, k, m):  # pragma: no cover - sum of k arcs from arc `start`
    q = start + k
    if q <= m:
        return p[q] - p[start]
    return p[m] - p[start] + p[q - m]


@njit(**_INLINE)
def _arc_set(w, twin, arcs, k, u, v):  # pragma: no cover
    tu = twin[u]
    tv = twin[v]
    arcs[0, k] = w[u, v]
    arcs[1, k] = w[v, u]
    arcs[2, k] = w[tv, tu]
    arcs[3, k] = w[tu, tv]


@njit(**_INLINE)
def _push(c, queue, inq):  # pragma: no cover
    if not inq[c]:
        inq[c] = True
        n = queue.size - 1
        queue[queue[n]] = c
        queue[n] += 1


@njit(**_INLINE)
def _best_between(w, cstart, cmem, c, a, b):  # pragma: no cover
    """Cheapest a -> x -> b over the vertices x of cluster c: (cost, x)."""
    best = np.inf
    bx = -1
    for k in range(cstart[c], cstart[c + 1]):
        x = cmem[k]
        d = w[a, x] + w[x, b]
        if d < best:
            best = d
            bx = x
    return best, bx


@njit(cache=True, nogil=True)
def finite_extent(w):  # pragma: no cover - (largest finite |weight|, number of missing arcs)
    top = 0.0
    missing = 0
    for u in range(w.shape[0]):
        for v in range(w.shape[1]):
            x = w[u, v]
            if np.isfinite(x):
                top = max(top, abs(x))
            else:
                missing += 1
    return top, missing


@njit(**_INLINE)
def _copy_rows(dst, src, rows):  # pragma: no cover - explicit loops compile far faster than
    for i in range(rows):  # numba's slice assignment
        for j in range(dst.shape[1]):
            dst[i, j] = src[i, j]


@njit(cache=True, nogil=True)
def _refresh(tour, arcs, prefix):  # pragma: no cover - positions and prefix sums
    ordr, pos = tour[0], tour[2]
    m = ordr.size
    for t in range(m):
        pos[ordr[t]] = t
        prefix[0, t + 1] = prefix[0, t] + arcs[0, t]
        prefix[1, t + 1] = prefix[1, t] + arcs[1, t]
        prefix[2, t + 1] = prefix[2, t] + arcs[2, t]


@njit(cache=True, nogil=True)
def _place(w, cstart, cmem, twin, tour, prefix, s, seg, rev, mode, a, b):  # pragma: no cover
    """Cheapest cost of the segment (start s, seg clusters) placed between vertices a and b.

    rev: reversed; mode 1 (reversed, seg >= 3 only): inner vertices swapped for their twins.
    The end vertices are chosen afresh. Returns (cost, first vertex, last vertex) in the new
    orientation.
    """
    ordr, vt = tour[0], tour[1]
    m = ordr.size
    if seg == 1:
        best, bx = _best_between(w, cstart, cmem, ordr[s], a, b)
        return best, bx, bx
    e = (s + seg - 1) % m
    c1 = ordr[e] if rev else ordr[s]
    c2 = ordr[s] if rev else ordr[e]
    if seg == 2:
        best = np.inf
        bx = -1
        by = -1
        for k1 in range(cstart[c1], cstart[c1 + 1]):
            x = cmem[k1]
            ax = w[a, x]
            for k2 in range(cstart[c2], cstart[c2 + 1]):
                y = cmem[k2]
                d = ax + w[x, y] + w[y, b]
                if d < best:
                    best = d
                    bx = x
                    by = y
        return best, bx, by
    s1 = s + 1 if s + 1 < m else 0
    e1 = e - 1 if e > 0 else m - 1
    if not rev:
        first_in = vt[s1]
        last_in = vt[e1]
    elif mode == 0:
        first_in = vt[e1]
        last_in = vt[s1]
    else:
        first_in = twin[vt[e1]]
        last_in = twin[vt[s1]]
    inner = _csum(prefix[0 if not rev else 1 + mode], s1, seg - 3, m)
    best1, bx = _best_between(w, cstart, cmem, c1, a, first_in)
    best2, by = _best_between(w, cstart, cmem, c2, last_in, b)
    return best1 + inner + best2, bx, by


@njit(cache=True, nogil=True)
def _commit(w, twin, tour, arcs, prefix, tmp, tmpa, j1, j2, j3, j4, j5):  # pragma: no cover
    """tmp -> tour, then re-cost the junction arcs j1..j5 (any index, taken modulo m)."""
    ordr, vt = tour[0], tour[1]
    m = ordr.size
    _copy_rows(tour, tmp, 2)
    _copy_rows(arcs, tmpa, 4)
    for j in (j1, j2, j3, j4, j5):
        jj = (j + m) % m
        _arc_set(w, twin, arcs, jj, vt[jj], vt[jj + 1 if jj + 1 < m else 0])
    _refresh(tour, arcs, prefix)


@njit(cache=True, nogil=True)
def _copy_run(tour, arcs, tmp, tmpa, t, k, n):  # pragma: no cover
    """Copy n positions from t on (cyclic) to tmp from k on, each with its outgoing arc."""
    m = tour.shape[1]
    for u in range(n):
        tt = (t + u) % m
        tmp[0, k + u] = tour[0, tt]
        tmp[1, k + u] = tour[1, tt]
        for i in range(4):
            tmpa[i, k + u] = arcs[i, tt]


@njit(cache=True, nogil=True)
def _apply_move(
    w, twin, tour, arcs, prefix, tmp, tmpa, s, seg, rev, mode, q, x, y
):  # pragma: no cover
    """Move segment (s, seg) between positions q and q + 1 (q outside it), in orientation rev.

    With q = s - 1 the segment stays in place (a 2-opt reversal).
    """
    ordr, vt = tour[0], tour[1]
    m = ordr.size
    e = (s + seg - 1) % m
    k = 0
    if q != (s - 1 + m) % m:
        n1 = (q - e + m) % m  # positions e + 1 .. q
        _copy_run(tour, arcs, tmp, tmpa, e + 1, 0, n1)
        k = n1
    k0 = k
    if not rev:
        _copy_run(tour, arcs, tmp, tmpa, s, k, seg)
    else:
        for u in range(seg):
            t = (e - u + m) % m
            tp = t - 1 if t > 0 else m - 1  # old arc tp -> t, now walked backwards
            tmp[0, k + u] = ordr[t]
            if mode == 0:
                tmp[1, k + u] = vt[t]
                tmpa[0, k + u] = arcs[1, tp]
                tmpa[1, k + u] = arcs[0, tp]
                tmpa[2, k + u] = arcs[3, tp]
                tmpa[3, k + u] = arcs[2, tp]
            else:
                tmp[1, k + u] = twin[vt[t]]
                tmpa[0, k + u] = arcs[2, tp]
                tmpa[1, k + u] = arcs[3, tp]
                tmpa[2, k + u] = arcs[0, tp]
                tmpa[3, k + u] = arcs[1, tp]
    k += seg
    tmp[1, k0] = x
    tmp[1, k - 1] = y
    _copy_run(tour, arcs, tmp, tmpa, (e + 1) % m if k0 == 0 else (q + 1) % m, k, m - k)
    _commit(w, twin, tour, arcs, prefix, tmp, tmpa, k0 - 1, k0, k0 + seg - 2, k0 + seg - 1, m - 1)


@njit(cache=True, nogil=True)
def _improve(
    c0, w, cstart, cmem, twin, nb, nbd, params, tour, arcs, prefix, tmp, tmpa, queue, inq
):  # pragma: no cover
    """Apply the best improving or-opt / 2-opt move around cluster c0; True if one was found.

    Candidates follow the neighbour lists (nearest first) only while the new arc is shorter
    than the arc it would replace: the usual positive-gain cut of neighbour-list search.
    """
    ordr, vt, pos = tour[0], tour[1], tour[2]
    m = ordr.size
    kk = nb.shape[2]
    # a gain must beat the rounding of the prefix sums, which grows with the tour's cost
    eps = max(params[_EPS], 1e-12 * abs(prefix[0, m]))
    use_twin = params[_HAS_TWINS] > 0.5
    p = pos[c0]
    best = eps
    b_s = -1
    b_seg = 0
    b_rev = False
    b_mode = 0
    b_q = 0
    b_x = 0
    b_y = 0
    for seg in range(1, min(np.int64(params[SEGMENT_MAX]), m - 2) + 1):
        for side in range(2 if seg > 1 else 1):
            s = p if side == 0 else (p - seg + 1 + m) % m
            e = (s + seg - 1) % m
            sp = (s - 1 + m) % m
            en = (e + 1) % m
            removal = _csum(prefix[0], sp, seg + 1, m) - w[vt[sp], vt[en]]
            limit = max(arcs[0, sp], arcs[0, e])
            for lst in range(4):
                # 0: after a predecessor of the first; 1: after a predecessor of the last
                # (reversed); 2: before a successor of the last; 3: before a successor of
                # the first (reversed)
                c = ordr[s] if lst == 0 or lst == 3 else ordr[e]
                rev = lst == 1 or lst == 3
                if seg == 1 and rev:
                    continue
                side_nb = 1 if lst < 2 else 0
                for k in range(kk):
                    if nbd[side_nb, c, k] >= limit:
                        break
                    q = pos[nb[side_nb, c, k]]
                    if lst >= 2:
                        q = (q - 1 + m) % m
                    if (q - sp + m) % m <= seg:
                        continue  # inside the segment or the gap it leaves
                    a = vt[q]
                    b = vt[q + 1 if q + 1 < m else 0]
                    base = removal + arcs[0, q]
                    for mode in range(2 if (rev and use_twin and seg >= 3) else 1):
                        cost, x, y = _place(
                            w, cstart, cmem, twin, tour, prefix, s, seg, rev, mode, a, b
                        )
                        if base - cost > best:
                            best = base - cost
                            b_s, b_seg, b_rev, b_mode, b_q, b_x, b_y = s, seg, rev, mode, q, x, y
    # 2-opt: new arc c0 -> Y (c0 just before the reversed segment) or Y -> c0 (just after it)
    for side in range(2):
        limit = arcs[0, p] if side == 0 else arcs[0, (p - 1 + m) % m]
        for k in range(kk):
            if nbd[side, c0, k] >= limit:
                break
            py = pos[nb[side, c0, k]]
            if side == 0:
                i = p
                seg = (py - p + m) % m
            else:
                i = (py - 1 + m) % m
                seg = (p - py + m) % m
            if seg < 2 or seg > m - 2:
                continue
            s = (i + 1) % m
            a = vt[i]
            b = vt[(i + seg + 1) % m]
            old = _csum(prefix[0], i, seg + 1, m)
            for mode in range(2 if (use_twin and seg >= 3) else 1):
                cost, x, y = _place(w, cstart, cmem, twin, tour, prefix, s, seg, True, mode, a, b)
                if old - cost > best:
                    best = old - cost
                    b_s, b_seg, b_rev, b_mode, b_q, b_x, b_y = s, seg, True, mode, i, x, y
    if b_s < 0:
        return False
    e = (b_s + b_seg - 1) % m
    _push(c0, queue, inq)
    _push(ordr[(b_s - 1 + m) % m], queue, inq)
    _push(ordr[b_s], queue, inq)
    _push(ordr[e], queue, inq)
    _push(ordr[(e + 1) % m], queue, inq)
    _push(ordr[b_q], queue, inq)
    _push(ordr[(b_q + 1) % m], queue, inq)
    _apply_move(w, twin, tour, arcs, prefix, tmp, tmpa, b_s, b_seg, b_rev, b_mode, b_q, b_x, b_y)
    return True


@njit(cache=True, nogil=True)
def cluster_opt(w, cstart, cmem, ordr, pos, anchor, dist, parent, out):  # pragma: no cover
    """Optimal vertices for the cluster order ``ordr`` (shortest path per anchor vertex).

    Writes the vertex of every position into ``out`` and returns the tour cost.
    """
    m = ordr.size
    r = pos[anchor]
    best = np.inf
    for ka in range(cstart[anchor], cstart[anchor + 1]):
        s = cmem[ka]
        c = ordr[(r + 1) % m]
        for kv in range(cstart[c], cstart[c + 1]):
            v = cmem[kv]
            dist[v] = w[s, v]
            parent[v] = s
        for t in range(2, m):
            cp = c
            c = ordr[(r + t) % m]
            for kv in range(cstart[c], cstart[c + 1]):
                v = cmem[kv]
                bd = np.inf
                arg = -1
                for ku in range(cstart[cp], cstart[cp + 1]):
                    u = cmem[ku]
                    d = dist[u] + w[u, v]
                    if d < bd:
                        bd = d
                        arg = u
                dist[v] = bd
                parent[v] = arg
        tot = np.inf
        last = -1
        for ku in range(cstart[c], cstart[c + 1]):
            u = cmem[ku]
            d = dist[u] + w[u, s]
            if d < tot:
                tot = d
                last = u
        if tot < best:
            best = tot
            out[r] = s
            v = last
            for t in range(m - 1, 0, -1):
                out[(r + t) % m] = v
                v = parent[v]
    return best


@njit(cache=True, nogil=True)
def descend(
    w, cstart, cmem, twin, nb, nbd, params, tour, arcs, prefix, tmp, tmpa, queue, inq,
    dist, parent, newv,
):  # fmt: skip  # pragma: no cover
    """Local search and cluster optimisation in turn until neither improves; returns the cost."""
    ordr, vt = tour[0], tour[1]
    m = ordr.size
    anchor = np.int64(params[_DP_ANCHOR])
    _refresh(tour, arcs, prefix)
    while True:
        while queue[m] > 0:
            queue[m] -= 1
            c = queue[queue[m]]
            inq[c] = False
            _improve(
                c, w, cstart, cmem, twin, nb, nbd, params, tour, arcs, prefix, tmp, tmpa, queue, inq
            )
        cost = prefix[0, m]
        eps = max(params[_EPS], 1e-12 * abs(cost))
        opt = cluster_opt(w, cstart, cmem, ordr, tour[2], anchor, dist, parent, newv)
        if opt >= cost - eps:
            return cost
        for t in range(m):
            t1 = t + 1 if t + 1 < m else 0
            if newv[t] != vt[t]:
                _push(ordr[t], queue, inq)
                _push(ordr[t1], queue, inq)
                _push(ordr[(t - 1 + m) % m], queue, inq)
            if newv[t] != vt[t] or newv[t1] != vt[t1]:
                _arc_set(w, twin, arcs, t, newv[t], newv[t1])
        for t in range(m):
            vt[t] = newv[t]
        _refresh(tour, arcs, prefix)


@njit(cache=True, nogil=True)
def _best_insertion(w, cstart, cmem, nb, c, start, lk, removed, full):  # pragma: no cover
    """Cheapest (after-cluster, vertex) for inserting cluster c into the linked-list tour."""
    nxt, prv, vsel = lk[0], lk[1], lk[2]
    best = np.inf
    b_after = -1
    b_x = -1
    if not full:
        for side in range(2):
            for k in range(nb.shape[2]):
                y = nb[side, c, k]
                if removed[y]:
                    continue
                a = prv[y] if side == 0 else y  # before a successor, after a predecessor
                u = vsel[a]
                v = vsel[nxt[a]]
                d, x = _best_between(w, cstart, cmem, c, u, v)
                d -= w[u, v]
                if d < best:
                    best = d
                    b_after = a
                    b_x = x
        if b_after >= 0:
            return b_after, b_x
    a = start
    while True:
        u = vsel[a]
        v = vsel[nxt[a]]
        d, x = _best_between(w, cstart, cmem, c, u, v)
        d -= w[u, v]
        if d < best:
            best = d
            b_after = a
            b_x = x
        a = nxt[a]
        if a == start:
            break
    return b_after, b_x


@njit(cache=True, nogil=True)
def _link_after(c, a, x, lk):  # pragma: no cover
    nxt, prv = lk[0], lk[1]
    b = nxt[a]
    nxt[a] = c
    prv[c] = a
    nxt[c] = b
    prv[b] = c
    lk[2, c] = x


@njit(cache=True, nogil=True)
def _to_arrays(tour, arcs, lk, arcs_c, start):  # pragma: no cover - linked list -> tour arrays
    c = start
    for t in range(tour.shape[1]):
        tour[0, t] = c
        tour[1, t] = lk[2, c]
        for i in range(4):
            arcs[i, t] = arcs_c[i, c]
        c = lk[0, c]


@njit(cache=True, nogil=True)
def construct(
    w, cstart, cmem, twin, nb, params, tour, arcs, lk, removed, arcs_c, rng
):  # pragma: no cover
    """Random-order cheapest insertion (each cluster at its best position and vertex)."""
    nxt, prv, vsel = lk[0], lk[1], lk[2]
    m = tour.shape[1]
    perm = np.arange(m)
    for i in range(m - 1, 0, -1):
        j = _randint(rng, i + 1)
        perm[i], perm[j] = perm[j], perm[i]
    for c in range(m):
        removed[c] = True
    c0 = perm[0]
    c1 = perm[1]
    best = np.inf
    for k0 in range(cstart[c0], cstart[c0 + 1]):
        for k1 in range(cstart[c1], cstart[c1 + 1]):
            x = cmem[k0]
            y = cmem[k1]
            d = w[x, y] + w[y, x]
            if d < best:
                best = d
                vsel[c0] = x
                vsel[c1] = y
    nxt[c0] = c1
    prv[c0] = c1
    nxt[c1] = c0
    prv[c1] = c0
    removed[c0] = False
    removed[c1] = False
    full = params[_FULL_SCAN] > 0.5
    for i in range(2, m):
        c = perm[i]
        a, x = _best_insertion(w, cstart, cmem, nb, c, c0, lk, removed, full)
        _link_after(c, a, x, lk)
        removed[c] = False
    for c in range(m):
        _arc_set(w, twin, arcs_c, c, vsel[c], vsel[nxt[c]])
    _to_arrays(tour, arcs, lk, arcs_c, c0)


@njit(cache=True, nogil=True)
def seed_tour(w, twin, verts, clusters, tour, arcs, lk, removed, arcs_c):  # pragma: no cover
    """The given tour (vertex and cluster by position) as the search's linked list and arrays."""
    m = verts.size
    for t in range(m):
        c, after = clusters[t], clusters[(t + 1) % m]
        lk[0, c] = after
        lk[1, after] = c
        lk[2, c] = verts[t]
        removed[c] = False
    for c in range(m):
        _arc_set(w, twin, arcs_c, c, lk[2, c], lk[2, lk[0, c]])
    _to_arrays(tour, arcs, lk, arcs_c, clusters[0])


@njit(cache=True, nogil=True)
def _double_bridge(
    w, twin, params, tour, arcs, prefix, tmp, tmpa, queue, inq, rng
):  # pragma: no cover
    """Swap two adjacent segments (A B -> B A) somewhere in the tour, keeping their vertices."""
    m = tour.shape[1]
    max_seg = np.int64(params[_KICK_SEGMENT])
    l1 = 1 + _randint(rng, max_seg)
    l2 = 1 + _randint(rng, max_seg)
    while l1 + l2 > m - 1:
        if l1 > l2:
            l1 -= 1
        else:
            l2 -= 1
    p = _randint(rng, m)
    _copy_run(tour, arcs, tmp, tmpa, p, 0, 1)
    _copy_run(tour, arcs, tmp, tmpa, p + 1 + l1, 1, l2)
    _copy_run(tour, arcs, tmp, tmpa, p + 1, 1 + l2, l1)
    _copy_run(tour, arcs, tmp, tmpa, p + 1 + l1 + l2, 1 + l1 + l2, m - 1 - l1 - l2)
    _commit(w, twin, tour, arcs, prefix, tmp, tmpa, 0, l2, l1 + l2, 0, 0)
    for t in (0, 1, l2, l2 + 1, l1 + l2, (l1 + l2 + 1) % m):
        _push(tour[0, t], queue, inq)


@njit(cache=True, nogil=True)
def _remove_insert(
    w, cstart, cmem, twin, nb, params, tour, arcs, queue, inq, lk, removed, arcs_c, dirty, rng
):  # pragma: no cover
    """Take out a few clusters (near one another, or a run) and reinsert each greedily."""
    ordr, vt = tour[0], tour[1]
    nxt, prv, vsel, rem = lk[0], lk[1], lk[2], lk[3]
    m = ordr.size
    kk = nb.shape[2]
    r = min(1 + _randint(rng, np.int64(params[_REMOVE_COUNT])), m - 2)
    for t in range(m):
        c = ordr[t]
        nxt[c] = ordr[t + 1 if t + 1 < m else 0]
        prv[c] = ordr[t - 1 if t > 0 else m - 1]
        vsel[c] = vt[t]
        for i in range(4):
            arcs_c[i, c] = arcs[i, t]
    n_rem = 0
    seed_c = ordr[_randint(rng, m)]
    if _uniform(rng) < 0.5:
        c = seed_c
        for _ in range(r):  # a run of consecutive clusters
            rem[n_rem] = c
            removed[c] = True
            n_rem += 1
            c = nxt[c]
    else:
        rem[0] = seed_c
        removed[seed_c] = True
        n_rem = 1
        tries = 0
        while n_rem < r and tries < 8 * r:  # a neighbourhood grown from the seed cluster
            tries += 1
            z = rem[_randint(rng, n_rem)]
            y = nb[_randint(rng, 2), z, _randint(rng, kk)]
            if not removed[y]:
                removed[y] = True
                rem[n_rem] = y
                n_rem += 1
    n_dirty = 0
    start = -1
    for i in range(n_rem):
        c = rem[i]
        a = prv[c]
        b = nxt[c]
        nxt[a] = b
        prv[b] = a
        dirty[n_dirty] = a
        n_dirty += 1
    for i in range(n_rem):
        c = rem[i]
        if not removed[prv[c]]:
            start = prv[c]
            _push(prv[c], queue, inq)
        if not removed[nxt[c]]:
            _push(nxt[c], queue, inq)
    for i in range(n_rem - 1, 0, -1):
        j = _randint(rng, i + 1)
        rem[i], rem[j] = rem[j], rem[i]
    full = params[_FULL_SCAN] > 0.5
    for i in range(n_rem):
        c = rem[i]
        a, x = _best_insertion(w, cstart, cmem, nb, c, start, lk, removed, full)
        _link_after(c, a, x, lk)
        removed[c] = False
        dirty[n_dirty] = a
        dirty[n_dirty + 1] = c
        n_dirty += 2
        _push(c, queue, inq)
        _push(a, queue, inq)
        _push(nxt[c], queue, inq)
    for i in range(n_dirty):
        c = dirty[i]
        _arc_set(w, twin, arcs_c, c, vsel[c], vsel[nxt[c]])
    _to_arrays(tour, arcs, lk, arcs_c, start)


@njit(cache=True, nogil=True)
def ils(
    n_iter, it0, w, cstart, cmem, twin, nb, nbd, params, tour, arcs, prefix, tmp, tmpa, queue,
    inq, dist, parent, newv, lk, removed, arcs_c, dirty, cur, cur_a, best, best_a, costs, rng,
):  # fmt: skip  # pragma: no cover
    """n_iter perturbation + descent steps from the current tour (cur, cur_a, costs[0]).

    costs = (current cost, best cost, iteration of the last new best); cur and best hold the
    cluster and vertex rows of their tours.
    """
    m = tour.shape[1]
    eps = params[_EPS]
    threshold = params[_ACCEPT_SLACK]
    restart = params[_RESTART_AFTER]
    for it in range(it0, it0 + n_iter):
        if it - costs[2] > restart and costs[0] > costs[1] + eps:
            _copy_rows(cur, best, 2)
            _copy_rows(cur_a, best_a, 4)
            costs[0] = costs[1]
            costs[2] = it
        _copy_rows(tour, cur, 2)
        _copy_rows(arcs, cur_a, 4)
        if _uniform(rng) < params[KICK_P] and m >= 4:
            _double_bridge(w, twin, params, tour, arcs, prefix, tmp, tmpa, queue, inq, rng)
        else:
            _remove_insert(
                w, cstart, cmem, twin, nb, params, tour, arcs, queue, inq, lk, removed, arcs_c,
                dirty, rng,
            )  # fmt: skip
        cost = descend(
            w, cstart, cmem, twin, nb, nbd, params, tour, arcs, prefix, tmp, tmpa, queue, inq,
            dist, parent, newv,
        )  # fmt: skip
        if cost < costs[1] - eps:
            _copy_rows(best, tour, 2)
            _copy_rows(best_a, arcs, 4)
            costs[1] = cost
            costs[2] = it
        if cost < costs[0] + threshold * _uniform(rng):
            _copy_rows(cur, tour, 2)
            _copy_rows(cur_a, arcs, 4)
            costs[0] = cost
