"""Neighbour search: a cell list feeding a Verlet pair list with a skin, the
carrying over of tangential contact history when the list is rebuilt, and
the list of walls near each particle.

Cells are squares of side >= ``2 r_max + skin`` (thesis ch. 2.2.2 uses cells
just larger than the largest diameter; the skin lets the list live for many
steps). Building is O(N). The pair list is stored in CSR form
(``start[i] .. start[i+1]`` are the partners ``j > i`` of particle i), with one
history slot per pair, so any number of contacts per particle is held: there
is no fixed-slot table to overflow. The lists must be rebuilt before any
particle has moved ``skin / 2`` since the last build (the integrator bounds
that by the fastest particle's travel).

:func:`build` makes a :class:`dem._engine.state.Neighbours` bundle from scratch (the
one place lists are set up); :func:`rebuild` makes the next one, carrying the
history over. Every build runs serially (issue 28, item 6): the pair search
ran its two row scans in parallel (numba ``prange``), which cost about 3 s of a
26 s cold compile of ``dem.bench.engine.COMPILE_CODE`` and saved under 1 %
of a two-thread step (a build is about 1 ns per particle-step of 20-40);
each row is filled on its own, so the lists were and are the same for any
thread count; :func:`split_work` splits the rows into per-thread chunks
of equal work (pairs + walls: index ranges or strips across the bed,
whichever shares less) for the force sweep of :mod:`dem._engine.integrate`.

:func:`spatial_order` and :func:`permute` keep the particle arrays in
spatial order (LAMMPS's ``atom_modify sort``): as a bed mixes, particles
that touch drift apart in the arrays, every contact then loads from a
distant place in memory, and the two chunks of a two-thread sweep come to
share particles everywhere. :class:`dem.Simulation` re-sorts every
``sort_every`` steps when asked; its public arrays stay in the user's order.
"""
from __future__ import annotations

import math

import numpy as np
from .jit import kernel
from .state import Neighbours


@kernel(error_model="numpy")
def min_image(dx, box_w, periodic):
    """Minimum-image x separation for lateral periodicity."""
    if periodic:
        dx -= box_w * math.floor(dx / box_w + 0.5)
    return dx


@kernel(python=True, error_model="numpy", inline="always")
def _scan_row(i, pos, radius, skin, periodic, box_w, cell_start, cell_items, cx, cy, nx, ny,
              out, fill):
    """Partners ``j > i`` of row i closer than ``r_i + r_j + skin``: written,
    in ascending order, to ``out[fill:]`` when ``fill >= 0``, only counted
    otherwise. Returns the count.

    The minimum image here is a compare and a shift, not the sweep's
    ``floor`` (the same pairs: a listed pair is far closer than half the
    period), and the periodic column wraps by a compare, not a modulo: the
    integer divisions cost about half of a list build."""
    count = 0
    xi = pos[i, 0]
    yi = pos[i, 1]
    ri = radius[i]
    half = 0.5 * box_w
    for ddy in range(-1, 2):
        jy = cy[i] + ddy
        if jy < 0 or jy >= ny:
            continue
        for ddx in range(-1, 2):
            jx = cx[i] + ddx
            if periodic:
                # with fewer than 3 columns the wrapped neighbours coincide
                if (nx == 1 and ddx != 0) or (nx == 2 and ddx == -1):
                    continue
                if jx < 0:
                    jx += nx
                elif jx >= nx:
                    jx -= nx
            elif jx < 0 or jx >= nx:
                continue
            c = jy * nx + jx
            for q in range(cell_start[c], cell_start[c + 1]):
                j = np.uint32(cell_items[np.uint64(q)])    # unsigned: no negative-index wrap
                if j > i:
                    dx = pos[j, 0] - xi
                    if periodic:
                        while dx > half:
                            dx -= box_w
                        while dx < -half:
                            dx += box_w
                    dy = pos[j, 1] - yi
                    cut = ri + radius[j] + skin
                    if dx * dx + dy * dy < cut * cut:
                        if fill >= 0:             # insert into the sorted row
                            k = fill + count
                            while k > fill and out[k - 1] > j:
                                out[k] = out[k - 1]
                                k -= 1
                            out[k] = j
                        count += 1
    return count


@kernel(python=True, error_model="numpy")
def build_pairs(pos, radius, skin, periodic, box_w):
    """All pairs (i < j) with centre distance below ``r_i + r_j + skin``.

    Returns ``(start, partner)``: CSR rows over i, partners sorted by j.
    The particles are binned into cells by a counting sort (each cell's
    particles contiguous, ascending); rows are scanned twice, to count and
    to fill.
    """
    n = pos.shape[0]
    r_max = 0.0
    for i in range(n):
        if radius[i] > r_max:
            r_max = radius[i]
    cell = 2.0 * r_max + skin
    x_min = pos[0, 0]
    x_max = pos[0, 0]
    y_min = pos[0, 1]
    y_max = pos[0, 1]
    for i in range(n):
        x_min = min(x_min, pos[i, 0])
        x_max = max(x_max, pos[i, 0])
        y_min = min(y_min, pos[i, 1])
        y_max = max(y_max, pos[i, 1])
    if periodic:
        x_min = 0.0
        nx = max(1, int(box_w / cell))
        cell_x = box_w / nx
    else:
        nx = int((x_max - x_min) / cell) + 1
        cell_x = cell
    ny = int((y_max - y_min) / cell) + 1
    cell_start = np.zeros(nx * ny + 1, np.int64)
    cx = np.empty(n, np.int64)
    cy = np.empty(n, np.int64)
    for i in range(n):
        x = pos[i, 0]
        if periodic:        # a position outside the period is binned by its image inside
            x -= box_w * math.floor(x / box_w)
        ix = int((x - x_min) / cell_x)
        if ix >= nx:
            ix = nx - 1
        if ix < 0:
            ix = 0
        iy = int((pos[i, 1] - y_min) / cell)
        if iy >= ny:
            iy = ny - 1
        cx[i] = ix
        cy[i] = iy
        cell_start[iy * nx + ix + 1] += 1
    for c in range(nx * ny):
        cell_start[c + 1] += cell_start[c]
    fill_cell = cell_start[:nx * ny].copy()
    cell_items = np.empty(n, np.int64)
    for i in range(n):
        c = cy[i] * nx + cx[i]
        cell_items[fill_cell[c]] = i
        fill_cell[c] += 1
    counts = np.zeros(n, np.int64)
    for i in range(n):                                      # pass 1: count
        counts[i] = _scan_row(i, pos, radius, skin, periodic, box_w, cell_start, cell_items,
                              cx, cy, nx, ny, counts, -1)
    start = np.zeros(n + 1, np.int64)
    for i in range(n):
        start[i + 1] = start[i] + counts[i]
    partner = np.empty(start[n], np.int64)
    for i in range(n):                                      # pass 2: fill, sorted
        _scan_row(i, pos, radius, skin, periodic, box_w, cell_start, cell_items, cx, cy, nx,
                  ny, partner, start[i])
    return start, partner


@kernel(error_model="numpy")
def carry_history(old_start, old_partner, old_hist, start, partner):
    """History of the new pair list: pairs present before keep their
    tangential spring; new pairs start at zero (rows sorted: merge).

    Serial, as :func:`build_wall_candidates`: a few nanoseconds per pair at
    a rebuild every few hundred steps, while a parallel kernel costs
    seconds of every cold compile (issue 28, item 6); the result is the same."""
    n = start.shape[0] - 1
    hist = np.zeros(partner.shape[0])
    for i in range(n):
        k_old = old_start[i]
        k_end = old_start[i + 1]
        for k0 in range(start[i], start[i + 1]):
            k = np.uint64(k0)
            j = partner[k]
            while k_old < k_end and old_partner[np.uint64(k_old)] < j:
                k_old += 1
            if k_old < k_end and old_partner[np.uint64(k_old)] == j:
                hist[k] = old_hist[np.uint64(k_old)]
    return hist


@kernel(python=True, error_model="numpy")
def build_wall_candidates(pos, radius, wall_a, wall_b, wall_kind, offset_x, offset_y, skin,
                          wall_hist, wall_touch):
    """For each particle, the walls closer than ``r + skin`` (CSR ``wstart``,
    ``wlist``). Until the particle moves a skin relative to the walls no
    other wall can touch it; history and touch flags of walls dropped from a
    particle's list are cleared (they are not in contact)."""
    n = pos.shape[0]
    nw = wall_a.shape[0]
    near = np.zeros((n, nw), np.bool_)
    counts = np.zeros(n, np.int64)
    for i in range(n):
        for w in range(nw):
            ax = wall_a[w, 0] + offset_x
            ay = wall_a[w, 1] + offset_y
            tx = wall_b[w, 0] - wall_a[w, 0]
            ty = wall_b[w, 1] - wall_a[w, 1]
            lam = ((pos[i, 0] - ax) * tx + (pos[i, 1] - ay) * ty) / (tx * tx + ty * ty)
            if wall_kind[w] == 0:
                lam = min(1.0, max(0.0, lam))
            dx = ax + lam * tx - pos[i, 0]
            dy = ay + lam * ty - pos[i, 1]
            cut = radius[i] + skin
            if dx * dx + dy * dy < cut * cut:
                near[i, w] = True
                counts[i] += 1
            else:
                wall_hist[i, w] = 0.0
                wall_touch[i, w] = 0
    wstart = np.zeros(n + 1, np.int64)
    for i in range(n):
        wstart[i + 1] = wstart[i] + counts[i]
    wlist = np.empty(wstart[n], np.int64)
    for i in range(n):
        k = wstart[i]
        for w in range(nw):
            if near[i, w]:
                wlist[k] = w
                k += 1
    return wstart, wlist


STRIP_BINS = 64          # bins per chunk of the strip histogram (balance to ~1/64 of a chunk)


@kernel()
def strip_owner(pos, start, wstart, threads, periodic, box_w):
    """The chunk of every particle: ``threads`` strips across the bed's longer
    extent (x or y), of about equal work (pairs + walls + 1 per row).

    Strips keep the boundary between chunks short: the particles two chunks
    share lie along ``threads - 1`` lines (and the periodic seam) across the
    bed's short side, not along a line through the bed's index order (which
    for a bed built in layers runs across its whole width). The work is
    balanced on a histogram of ``STRIP_BINS`` bins per chunk; all particles
    of a bin go to one chunk. One thread: every particle in chunk 0."""
    n = start.shape[0] - 1
    owner = np.zeros(n, np.int64)
    if threads == 1 or n == 0:
        return owner
    lo_x = hi_x = pos[0, 0]
    lo_y = hi_y = pos[0, 1]
    for i in range(n):
        lo_x = min(lo_x, pos[i, 0])
        hi_x = max(hi_x, pos[i, 0])
        lo_y = min(lo_y, pos[i, 1])
        hi_y = max(hi_y, pos[i, 1])
    axis = 0 if hi_x - lo_x >= hi_y - lo_y else 1
    lo = lo_x if axis == 0 else lo_y
    span = (hi_x - lo_x) if axis == 0 else (hi_y - lo_y)
    if axis == 0 and periodic:
        lo = 0.0
        span = box_w
    nbins = STRIP_BINS * threads
    weight = np.zeros(nbins, np.int64)
    bin_of = np.zeros(n, np.int64)
    total = 0
    for i in range(n):
        b = 0
        if span > 0.0:
            b = min(nbins - 1, max(0, int((pos[i, axis] - lo) / span * nbins)))
        bin_of[i] = b
        w = (start[i + 1] - start[i]) + (wstart[i + 1] - wstart[i]) + 1
        weight[b] += w
        total += w
    chunk_of_bin = np.zeros(nbins, np.int64)
    c = 0
    done = 0
    for b in range(nbins):
        # bin b goes to chunk c while the work before it is below c+1 shares
        while c < threads - 1 and done * threads >= (c + 1) * total:
            c += 1
        chunk_of_bin[b] = c
        done += weight[b]
    for i in range(n):
        owner[i] = chunk_of_bin[bin_of[i]]
    return owner


@kernel()
def index_owner(start, wstart, threads):
    """The chunk of every particle when chunks are contiguous ranges of the
    particle index of about equal work (pairs + walls + 1 per row)."""
    n = start.shape[0] - 1
    owner = np.zeros(n, np.int64)
    total = start[n] + wstart[n] + n
    c = 0
    done = 0
    for i in range(n):
        owner[i] = c
        done += (start[i + 1] - start[i]) + (wstart[i + 1] - wstart[i]) + 1
        while c < threads - 1 and done * threads >= (c + 1) * total:
            c += 1
    return owner


@kernel()
def _shared_flags(owner, start, partner):
    n = start.shape[0] - 1
    shared = np.zeros(n, np.uint8)
    for i in range(n):
        for k in range(start[i], start[i + 1]):
            j = np.uint32(partner[np.uint64(k)])      # unsigned: no negative-index wrap
            if owner[j] != owner[i]:
                shared[j] = 1
    return shared


# Cost of a split, in units of one shared particle (summed and integrated after
# the sweep, about 0.1 us): a group of 4 consecutive particles (one cache line
# of an (N, 2) float64 array) owned by two chunks makes the cores write the
# same lines of every per-particle array each step, measured here at about 6
# shared particles' worth (Table 3.1 bed, 2 threads).
MIXED_GROUP_COST = 8


@kernel()
def _split_cost(owner, shared):
    n = owner.shape[0]
    mixed = 0
    for g in range(0, n - 3, 4):
        o = owner[g]
        if owner[g + 1] != o or owner[g + 2] != o or owner[g + 3] != o:
            mixed += 1
    return int(shared.sum()) + MIXED_GROUP_COST * mixed


@kernel()
def split_work(start, partner, wstart, threads, pos, periodic, box_w):
    """The per-thread work split of a pair list: ``(chunks, rows, shared, shared_list)``.

    Thread ``c`` sweeps the rows ``rows[chunks[c]:chunks[c+1]]``, in
    ascending order. Two splits of equal work are tried and the cheaper kept
    (:data:`MIXED_GROUP_COST`): contiguous index ranges
    (:func:`index_owner`), best when the index order follows the bed's
    layers and the bed is not much wider than deep, and strips across the
    bed's long side (:func:`strip_owner`, from the positions ``pos`` of the
    list's build), best for wide beds numbered layer by layer or tiled, whose
    index ranges would share a whole layer. A particle is *shared* when a row
    of another chunk has it as a partner: its force then comes from more than
    one thread's buffer, and it is integrated after the sweep, in
    :func:`dem._engine.integrate.run_steps`'s second pass. Every other particle
    receives forces only from rows of its own chunk at or before its own row
    (half list, ``j > i``, rows ascending) and nobody else reads it, so the
    sweep integrates it as soon as its row is done. ``shared`` is the (N,)
    uint8 flag, ``shared_list`` the shared particles in ascending order
    (empty for one chunk, where ``rows`` is ``0 .. N-1``)."""
    n = start.shape[0] - 1
    owner = index_owner(start, wstart, threads)
    shared = _shared_flags(owner, start, partner)
    if threads > 1:
        strips = strip_owner(pos, start, wstart, threads, periodic, box_w)
        shared_s = _shared_flags(strips, start, partner)
        if _split_cost(strips, shared_s) < _split_cost(owner, shared):
            owner = strips
            shared = shared_s
    chunks = np.zeros(threads + 1, np.int64)
    for i in range(n):
        chunks[owner[i] + 1] += 1
    for c in range(threads):
        chunks[c + 1] += chunks[c]
    rows = np.empty(n, np.int64)
    fill = chunks[:threads].copy()
    for i in range(n):
        rows[fill[owner[i]]] = i
        fill[owner[i]] += 1
    return chunks, rows, shared, np.nonzero(shared)[0].astype(np.int64)


@kernel()
def pair_traversal(start, partner, chunks, rows):
    """The force sweep's traversal of a split pair list: ``(pair_i, pair_j,
    segments, seg_chunks)``.

    ``pair_i[k], pair_j[k]`` (uint32) is pair ``k`` of the CSR list, ``i < j``
    (a flat COO list: the sweep runs one loop over pairs, not rows and
    partners, and indexes with unsigned values, without the negative-index
    wrap). Chunk ``c``'s rows ``rows[chunks[c]:chunks[c+1]]`` are cut into
    runs of consecutive particles, ``segments[seg_chunks[c]:seg_chunks[c+1]]``
    (rows ``[lo, hi)``, whose pairs are ``start[lo]:start[hi]``): one segment
    per chunk for index-range splits and one thread, a few per line of the
    bed for strips. Sweeping the segments in order visits the pairs in the
    order of the rows, so each particle's forces add up in the same order."""
    n = start.shape[0] - 1
    n_pairs = partner.shape[0]
    pair_i = np.empty(n_pairs, np.uint32)
    pair_j = np.empty(n_pairs, np.uint32)
    for i in range(n):
        for k in range(start[i], start[i + 1]):
            pair_i[k] = i
            pair_j[k] = partner[k]
    threads = chunks.shape[0] - 1
    count = 0
    for c in range(threads):
        for r in range(chunks[c], chunks[c + 1]):
            if r == chunks[c] or rows[r] != rows[r - 1] + 1:
                count += 1
    segments = np.empty((count, 2), np.int64)
    seg_chunks = np.zeros(threads + 1, np.int64)
    s = -1
    for c in range(threads):
        for r in range(chunks[c], chunks[c + 1]):
            if r == chunks[c] or rows[r] != rows[r - 1] + 1:
                s += 1
                segments[s, 0] = rows[r]
            segments[s, 1] = rows[r] + 1
        seg_chunks[c + 1] = s + 1
    return pair_i, pair_j, segments, seg_chunks


@kernel(python=True)
def work_split(start, partner, wstart, threads, pos, periodic, box_w):
    """:func:`split_work` and :func:`pair_traversal` together: the last eight
    fields of :class:`Neighbours`, ``(chunks, rows, shared, shared_list,
    pair_i, pair_j, segments, seg_chunks)``."""
    chunks, rows, shared, shared_list = split_work(start, partner, wstart, threads, pos,
                                                   periodic, box_w)
    pair_i, pair_j, segments, seg_chunks = pair_traversal(start, partner, chunks, rows)
    return chunks, rows, shared, shared_list, pair_i, pair_j, segments, seg_chunks


@kernel()
def rebuild(pos, radius, nb, walls, skin, periodic, box_w, offset_x, offset_y):
    """The next :class:`Neighbours`: new pair list (history carried over),
    wall candidates (history of dropped walls cleared, in place), positions
    and wall offset of the build, work chunks for as many threads as before."""
    start, partner = build_pairs(pos, radius, skin, periodic, box_w)
    hist = carry_history(nb.start, nb.partner, nb.hist, start, partner)
    wstart, wlist = build_wall_candidates(pos, radius, walls.a, walls.b, walls.kind, offset_x,
                                          offset_y, skin, nb.wall_hist, nb.wall_touch)
    for i in range(pos.shape[0]):        # a loop, not a slice copy: no broadcast checks
        nb.pos_built[i, 0] = pos[i, 0]
        nb.pos_built[i, 1] = pos[i, 1]
    nb.offset_built[0] = offset_x
    nb.offset_built[1] = offset_y
    chunks, rows, shared, shared_list, pair_i, pair_j, segments, seg_chunks = work_split(
        start, partner, wstart, nb.chunks.shape[0] - 1, pos, periodic, box_w)
    return Neighbours(start, partner, hist, wstart, wlist, nb.wall_hist, nb.wall_touch,
                      nb.pos_built, nb.offset_built, chunks, rows, shared, shared_list, pair_i,
                      pair_j, segments, seg_chunks)


def build(pos, radius, walls, skin, periodic, box_w, offset, threads) -> Neighbours:
    """First :class:`Neighbours` bundle for a state (no contact history).

    Parameters
    ----------
    pos, radius : particle centres (N, 2) and radii (N,) [m]
    walls : :class:`dem._engine.state.WallArrays`
    skin, periodic, box_w : list skin [m], lateral periodicity and period [m]
    offset : container offset (x, y) at the build [m]
    threads : number of force-sweep chunks
    """
    n = pos.shape[0]
    start, partner = build_pairs(pos, radius, skin, periodic, box_w)
    wall_hist = np.zeros((n, walls.a.shape[0]))
    wall_touch = np.zeros((n, walls.a.shape[0]), np.uint8)
    wstart, wlist = build_wall_candidates(pos, radius, walls.a, walls.b, walls.kind,
                                          float(offset[0]), float(offset[1]), skin, wall_hist,
                                          wall_touch)
    return Neighbours(start, partner, np.zeros(partner.shape[0]), wstart, wlist, wall_hist,
                      wall_touch, pos.copy(), np.array(offset, dtype=float),
                      *work_split(start, partner, wstart, int(threads), pos, periodic, box_w))


SORT_LINE = 0.5          # height of the lines of spatial_order, in mean diameters


def spatial_order(pos, line, periodic, box_w, strips=1) -> np.ndarray:
    """A spatial order of the particles: ``order[k]`` is the particle that
    goes to row k.

    The bed is cut into ``strips`` strips of equal width along its longer
    extent (x or y; one per thread), each strip into horizontal lines of
    height ``line``, and the order runs strip by strip, line by line from
    the bottom, and along x within a line (a stable sort: ties keep their
    order). A particle's neighbours then lie in its own line or the next
    few, close to it in the arrays, and contiguous index ranges of equal
    work are close to the strips that :func:`split_work` looks for.

    The lines run the strip's whole width: on a shuffled 20000-disc bed
    (``figures/bench_dem_sort.py``, its ``order_variants``) lines cut into
    blocks 20 diameters wide ran 1.2x slower on one thread, and one strip
    instead of one per thread 1.2x slower on two; the height of the lines
    (half a diameter, :data:`SORT_LINE`, or one neighbour cell) made no
    difference."""
    pos = np.asarray(pos, dtype=float)
    n = pos.shape[0]
    if n == 0:
        return np.zeros(0, np.int64)
    lo = pos.min(axis=0)
    extent = pos.max(axis=0) - lo
    if periodic:
        lo[0] = 0.0
        extent[0] = box_w
    long_axis = 0 if extent[0] >= extent[1] else 1
    strip = np.zeros(n, np.int64)
    if strips > 1 and extent[long_axis] > 0.0:
        u = (pos[:, long_axis] - lo[long_axis]) / extent[long_axis]
        strip = np.clip(np.floor(u * strips), 0, strips - 1).astype(np.int64)
    lines = np.floor((pos[:, 1] - lo[1]) / line).astype(np.int64)
    return np.lexsort((pos[:, 0], lines, strip)).astype(np.int64)


@kernel(python=True)
def _permute_pairs(start, partner, hist, rank):
    """The half pair list in the new numbering (``rank[old] = new``): each
    pair goes to the row of its lower new index, partners sorted, with its
    history."""
    n = start.shape[0] - 1
    new_start = np.zeros(n + 1, np.int64)
    for i in range(n):
        a = rank[i]
        for k in range(start[i], start[i + 1]):
            new_start[min(a, rank[partner[k]]) + 1] += 1
    for i in range(n):
        new_start[i + 1] += new_start[i]
    fill = new_start[:n].copy()
    new_partner = np.empty(partner.shape[0], np.int64)
    new_hist = np.empty(partner.shape[0])
    for i in range(n):
        a = rank[i]
        for k in range(start[i], start[i + 1]):
            b = rank[partner[k]]
            row = min(a, b)
            new_partner[fill[row]] = max(a, b)
            new_hist[fill[row]] = hist[k]
            fill[row] += 1
    for i in range(n):
        lo, hi = new_start[i], new_start[i + 1]
        if hi - lo > 1:
            o = np.argsort(new_partner[lo:hi]) + lo
            new_partner[lo:hi] = new_partner[o]
            new_hist[lo:hi] = new_hist[o]
    return new_start, new_partner, new_hist


def _permute_rows(rows_start, items, order):
    """A CSR list with its rows taken in ``order`` (row k = old row order[k])."""
    counts = np.diff(rows_start)[order]
    new_start = np.zeros(order.shape[0] + 1, np.int64)
    np.cumsum(counts, out=new_start[1:])
    within = np.arange(new_start[-1]) - np.repeat(new_start[:-1], counts)
    return new_start, items[np.repeat(rows_start[:-1][order], counts) + within]


def inverse_permutation(order) -> np.ndarray:
    """``rank`` with ``rank[order[k]] = k``: where each old row went."""
    order = np.asarray(order, dtype=np.int64)
    rank = np.empty_like(order)
    rank[order] = np.arange(order.shape[0])
    return rank


def permute(nb: Neighbours, order, periodic, box_w) -> Neighbours:
    """The neighbour bundle renumbered so that new row k is old row
    ``order[k]``: the same pairs and walls with the same tangential springs
    and touch flags, the same build positions (so the next rebuild comes when
    it would have), and a new work split for as many threads as before."""
    order = np.asarray(order, dtype=np.int64)
    start, partner, hist = _permute_pairs(nb.start, nb.partner, nb.hist,
                                          inverse_permutation(order))
    wstart, wlist = _permute_rows(nb.wstart, nb.wlist, order)
    pos_built = np.ascontiguousarray(nb.pos_built[order])
    return Neighbours(start, partner, hist, wstart, wlist,
                      np.ascontiguousarray(nb.wall_hist[order]),
                      np.ascontiguousarray(nb.wall_touch[order]), pos_built,
                      nb.offset_built.copy(),
                      *work_split(start, partner, wstart, nb.chunks.shape[0] - 1, pos_built,
                                  periodic, box_w))
