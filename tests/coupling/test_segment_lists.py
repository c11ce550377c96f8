"""Per-candidate segment lists: the mass-flux kernels give the same bits with the near
lists as with every segment, and the one-pass fronts equal a scan per segment."""

import numpy as np
import pytest

from hybrid.coupling.columns import columns
from hybrid.coupling.correction import place_increments
from hybrid.coupling.mass_flux import boundary_exchange
from hybrid.coupling.proximity import PointGrid, all_lists

DX = 1.0 / 40


def interface(curved: bool):
    """Straight rows at y = 0.25 (normal -y out of the SPH) and y = 0.75 (+y), or a
    16-gon of 3-segment facets (normals out of the disc)."""
    if not curved:
        xs = (np.arange(40) + 0.5) * DX
        r = np.concatenate([np.column_stack([xs, np.full(40, 0.25)]),
                            np.column_stack([xs, np.full(40, 0.75)])])
        n = np.concatenate([np.tile([0.0, -1.0], (40, 1)), np.tile([0.0, 1.0], (40, 1))])
    else:
        nf, c = 16, np.array([0.5, 0.5])
        radius = 3 * DX / (2 * np.sin(np.pi / nf))
        ang = 2 * np.pi * np.arange(nf + 1) / nf
        v = c + radius * np.column_stack([np.cos(ang), np.sin(ang)])
        r, n = [], []
        for f in range(nf):
            mid = 0.5 * (v[f] + v[f + 1])
            for k in range(3):
                r.append(v[f] + (k + 0.5) / 3 * (v[f + 1] - v[f]))
                n.append((mid - c) / np.linalg.norm(mid - c))
        r, n = np.array(r), np.array(n)
    t = np.column_stack([n[:, 1], -n[:, 0]])
    return r, n, t, np.full(len(r), DX)


def near_interface(rng, r, n, count):
    """Points scattered within 3 dx of the segments, on both sides."""
    s = rng.integers(0, len(r), count)
    off = rng.uniform(-3 * DX, 3 * DX, (count, 2))
    return r[s] + off


def test_near_lists_hold_every_point_within_radius_ascending():
    r, n, t, area = interface(False)
    rng = np.random.default_rng(0)
    x = near_interface(rng, r, n, 500)
    grid = PointGrid(r, 2.5 * DX)
    full = rng.random(500) < 0.1
    ptr, idx = grid.lists(x, full)
    d2 = ((x[:, None, :] - r[None, :, :]) ** 2).sum(axis=-1)
    for c in range(len(x)):
        row = idx[ptr[c]:ptr[c + 1]]
        want = np.arange(len(r)) if full[c] else np.flatnonzero(d2[c] < grid.radius**2)
        assert np.array_equal(row, want)
    assert (ptr[1:] - ptr[:-1])[~full].max() < len(r) // 4  # short lists, the point


@pytest.mark.parametrize("curved", [False, True], ids=["straight", "curved"])
def test_boundary_exchange_and_columns_near_equal_all(curved):
    from hybrid.coupling.exchange import InterfaceExchange

    r, n, t, area = interface(curved)
    rng = np.random.default_rng(1)
    N = 1500
    x = near_interface(rng, r, n, N)
    ut = rng.normal(0, 1.0, (N, 2))
    rho0 = np.array([1.0, 2.0])
    fluid = rng.integers(0, 2, N).astype(np.int64)
    rho = rho0[fluid] * (1 + 0.05 * rng.normal(size=N))
    vol = DX * DX * (0.2 + 0.8 * rng.random(N))
    ex = InterfaceExchange(r, n, t, area, rho0, DX, lambda p: np.ones(len(p), bool))
    assert ex._near
    cand = np.arange(N, dtype=np.int64)
    a_i = DX * (rho / rho0[fluid]) ** -0.5
    near = ex._segment_lists(x, 0.5 * a_i)
    every = all_lists(N, len(r))
    out = []
    for ptr, idx in (near, every):
        dm_star, share = np.zeros(N), np.zeros((len(r), 2))
        boundary_exchange(cand, x, ut, rho, vol, fluid, rho0, r, n, t, area, 1e-3, 2.0,
                          ex.reach, ptr, idx, dm_star, share)
        out.append((dm_star, share))
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])
    assert np.count_nonzero(out[0][0]) > 50
    near_c = ex._segment_lists(x, np.zeros(N))
    c0 = columns(x, r, n, t, area, ex.reach, *near_c)
    c1 = columns(x, r, n, t, area, ex.reach, *every)
    assert np.array_equal(c0[0], c1[0]) and np.array_equal(c0[1], c1[1])
    assert np.count_nonzero(c0[0] >= 0) > 100


def _nearest_scan(p, k, cand, x, fluid, skip, radius, not_full, m, m_max, exclude=-1):
    """Brute force: the candidate of fluid k nearest to p strictly within radius (lowest
    index on ties), optionally only those not full."""
    best = [(float(((x[cand[c]] - p) ** 2).sum()), c) for c in range(len(cand))
            if cand[c] != exclude and not skip[c] and (k < 0 or fluid[cand[c]] == k)
            and not (not_full and m[cand[c]] >= m_max[k])]
    best = [(d2, c) for d2, c in best if d2 < radius * radius]
    return min(best)[1] if best else -1


def _fill_scan(dm, p, k, cand, x, fluid, m, m_max, radius, skip, exclude=-1):
    while dm > 0.0:
        c = _nearest_scan(p, k, cand, x, fluid, skip, radius, True, m, m_max, exclude)
        if c < 0:
            break
        put = min(dm, m_max[k] - m[cand[c]])
        m[cand[c]] += put
        dm -= put
    return dm


def _crowded_scan(s, k, born, cand, x, fluid, skip, m, m_max, r_s, n_s, dx, clearance, gap):
    b = _nearest_scan(r_s[s], -1, cand, x, fluid, skip, clearance, False, m, m_max)
    if b >= 0:
        return b
    centre = r_s[s] - n_s[s] * (0.5 * born / m_max[k] * dx)
    return _nearest_scan(centre, -1, cand, x, fluid, skip, gap, False, m, m_max)


def _front_scan(s, cand, col, depth, skip):
    """The shallowest undrained candidate of segment s's column, any fluid (-1, inf)."""
    best = sorted((depth[c], c) for c in range(len(cand)) if col[c] == s and not skip[c])
    return (best[0][1], best[0][0]) if best else (-1, np.inf)


def _drain_scan(dm, c, cand, m, m_min_k, drained, pending, s, k):
    """Take dm < 0 from candidate c; below m_min it is flagged and its rest waits."""
    put = max(dm, -m[cand[c]])
    m[cand[c]] += put
    dm -= put
    if m[cand[c]] < m_min_k:
        drained[c] = True
        pending[s, k] += m[cand[c]]
        m[cand[c]] = 0.0
    return dm


def place_increments_scan(imbalance, pending, cand, x, col, depth, fluid, m, m_min, m_max,
                          m_create, r_s, n_s, dx, clearance, gap, radius, cs, cf, cm,
                          drained):
    """Reference: the column of (s, k) by a scan of all candidates for every pair, sorted
    by (depth, candidate index); inflow fills it in that order, outflow drains its first;
    then the rests, segment by segment: around the midpoint (brute-force nearest
    searches), then a birth unless crowded."""
    S, F = imbalance.shape
    n_new = 0
    rest = np.zeros((S, F))
    for s in range(S):
        for k in range(F):
            dm = imbalance[s, k] + pending[s, k]
            pending[s, k] = 0.0
            if dm == 0.0:
                continue
            column = sorted((depth[c], c) for c in range(len(cand))
                            if col[c] == s and fluid[cand[c]] == k and not drained[c])
            column = [c for _, c in column]
            if dm > 0.0:
                for c in column:
                    put = min(dm, max(m_max[k] - m[cand[c]], 0.0))
                    m[cand[c]] += put
                    dm -= put
                    if dm <= 0.0:
                        break
                if dm > 0.0:
                    rest[s, k] = dm
            else:
                if column:
                    dm = _drain_scan(dm, column[0], cand, m, m_min[k], drained, pending, s, k)
                rest[s, k] = dm
    for s in range(S):
        for k in range(F):
            dm = rest[s, k]
            if dm < 0.0:
                while dm < 0.0:
                    c = _nearest_scan(r_s[s], k, cand, x, fluid, drained, radius, False, m,
                                      m_max)
                    if c < 0:
                        break
                    dm = _drain_scan(dm, c, cand, m, m_min[k], drained, pending, s, k)
                pending[s, k] += dm
                continue
            if dm == 0.0:
                continue
            if dm < m_min[k]:
                column = sorted((depth[c], c) for c in range(len(cand))
                                if col[c] == s and fluid[cand[c]] == k)
                front = column[0][1] if column else -1
                if front >= 0 and not drained[front]:
                    m[cand[front]] += dm
                else:
                    pending[s, k] += dm
                continue
            dm = _fill_scan(dm, r_s[s], k, cand, x, fluid, m, m_max, radius, drained)
            if dm <= 0.0:
                continue
            born = min(dm, m_max[k])
            f, f_d = _front_scan(s, cand, col, depth, drained)
            b = f if f_d < clearance else _crowded_scan(s, k, born, cand, x, fluid, drained,
                                                        m, m_max, r_s, n_s, dx, clearance, gap)
            if b >= 0 and fluid[cand[b]] != k:
                b = _nearest_scan(r_s[s], k, cand, x, fluid, drained, radius, False, m, m_max)
                if b < 0:
                    pending[s, k] += dm
                    continue
                m[cand[b]] += dm
            elif b >= 0:
                m[cand[b]] += dm
            elif dm >= m_create[k]:
                cs[n_new], cf[n_new], cm[n_new] = s, k, born
                n_new += 1
                pending[s, k] += dm - born
            else:
                pending[s, k] += dm
    return n_new


def split_excess_scan(cand, x, col, depth, fluid, m, m_min, m_max, r_s, n_s, dx, clearance,
                      gap, radius, skip, born, xs, xf, xm):
    fronts = {s: _front_scan(s, cand, col, depth, skip) for s in range(len(r_s))}
    n = 0
    for c in range(len(cand)):
        i, k = cand[c], fluid[cand[c]]
        if skip[c] or m[i] - m_max[k] < m_min[k]:
            continue
        excess = _fill_scan(m[i] - m_max[k], x[i], k, cand, x, fluid, m, m_max, radius, skip,
                            exclude=i)
        m[i] = m_max[k]
        s = col[c]
        out = min(excess, m_max[k])
        if (excess >= m_min[k] and s >= 0 and not born[s, k] and fronts[s][1] >= clearance
                and _crowded_scan(s, k, out, cand, x, fluid, skip, m, m_max, r_s, n_s, dx,
                                  clearance, gap) < 0):
            xs[n], xf[n], xm[n] = s, k, out
            born[s, k] = True
            n += 1
            excess -= out
        m[i] += excess
    return n


def random_layer(seed, S=30, F=2, C=90, N=400):
    """Segments on a straight row y = 0 (normal -y out of the SPH), candidates above it
    with random columns, depths on a coarse grid (ties on purpose) and masses around the
    nominal one."""
    rng = np.random.default_rng(seed)
    m0 = np.array([1.0, 2.0]) * DX * DX
    r_s = np.column_stack([(np.arange(S) + 0.5) * DX, np.zeros(S)])
    n_s = np.tile([0.0, -1.0], (S, 1))
    imbalance = rng.normal(0, 0.5, (S, F)) * m0
    imbalance[rng.random((S, F)) < 0.2] = 0.0
    pending = rng.normal(0, 0.05, (S, F)) * m0
    cand = rng.permutation(N)[:C].astype(np.int64)
    # the last segments have nobody around them (births there)
    x = np.column_stack([rng.uniform(0, 0.7 * S * DX, N), rng.uniform(-0.3, 2.5, N) * DX])
    x[cand[:8]] = x[cand[8:16]]  # coincident pairs: equal distances on purpose
    col = rng.integers(-1, int(0.7 * S), C).astype(np.int64)  # columns of the filled part
    depth = np.round(rng.uniform(-0.5, 1.5, C) * 4) / 4 * DX
    fluid = rng.integers(0, F, N).astype(np.int64)
    m = rng.uniform(0.005, 1.3, N) * m0[fluid]
    # full particles 0.3 dx inside some of the empty segments, of either fluid: births
    # there are crowded (by the birth's fluid or the other one)
    for a, s in enumerate(range(22, S, 2)):
        i = cand[20 + a]
        x[i] = r_s[s] + [0.0, 0.3 * DX]
        col[20 + a], depth[20 + a] = s, 0.3 * DX
        fluid[i] = a % 2
        m[i] = m0[fluid[i]]
        imbalance[s] = np.abs(imbalance[s]) + 0.2 * m0
    return imbalance, pending, cand, x, col, depth, fluid, m, m0, r_s, n_s


def _grid(cand, x, h):
    from hybrid.coupling.cells import candidate_grid

    return (h, *candidate_grid(cand, x, h))


@pytest.mark.parametrize("seed", [0, 2, 3])  # layers with births, drains and crowding
def test_place_increments_equal_a_scan_per_segment(seed):
    imbalance, pending, cand, x, col, depth, fluid, m, m0, r_s, n_s = random_layer(seed)
    S, F = imbalance.shape
    C = len(cand)
    args = (m0 * 0.01, m0, m0 * 0.1, r_s, n_s, DX, 0.6 * DX, 0.5 * DX, 2.0 * DX)
    res = []
    for fn in (place_increments, place_increments_scan):
        buf = (np.zeros(S * F, np.int64), np.zeros(S * F, np.int64), np.zeros(S * F))
        drained = np.zeros(C, dtype=np.bool_)
        pend, mm = pending.copy(), m.copy()
        extra = (_grid(cand, x, 2.0 * DX),) if fn is place_increments else ()
        k = fn(imbalance.copy(), pend, cand, x, col, depth, fluid, mm, *args, *extra, *buf,
               drained)
        res.append((k, pend, mm, buf[0][:k], buf[1][:k], buf[2][:k], drained))
    for a, b in zip(*res):
        assert np.array_equal(a, b)
    assert res[0][0] > 0 and res[0][6].any()  # creations and drains both happened


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_split_excess_equals_a_scan(seed):
    from hybrid.coupling.particle_count import split_excess

    _, _, cand, x, col, depth, fluid, m, m0, r_s, n_s = random_layer(seed)
    S, F, C = len(r_s), 2, len(cand)
    rng = np.random.default_rng(seed + 10)
    skip = rng.random(C) < 0.1
    # some heavy ones belong to the empty segments' columns, 0.8 dx deep: births there
    heavy = np.flatnonzero(m[cand] > m0[fluid[cand]])[:6]
    col[heavy] = np.arange(23, 23 + 2 * len(heavy), 2) % S
    depth[heavy] = 0.8 * DX
    # a short fill radius leaves excess to be born (the grid's cells stay 2 dx)
    args = (m0 * 0.01, m0, r_s, n_s, DX, 0.6 * DX, 0.5 * DX, 0.7 * DX)
    res = []
    for fn in (split_excess, split_excess_scan):
        born = np.zeros((S, F), dtype=np.bool_)
        born[::7, 0] = True
        buf = (np.zeros(C, np.int64), np.zeros(C, np.int64), np.zeros(C))
        mm = m.copy()
        grid = (_grid(cand, x, 2.0 * DX),) if fn is split_excess else ()
        k = fn(cand, x, col, depth, fluid, mm, *args, *grid, skip, born, *buf)
        res.append((k, mm, born, buf[0][:k], buf[1][:k], buf[2][:k]))
    for a, b in zip(*res):
        assert np.array_equal(a, b)
    heavy = m[cand] > m0[fluid[cand]]
    assert res[0][0] > 0 and heavy.sum() > 5
    assert np.isclose(res[0][1][cand].sum() + res[0][5].sum(), m[cand].sum(), rtol=1e-13)


def test_inflow_fills_the_nearest_particle_that_is_not_full():
    """A full front and a half-filled particle behind it in the same column: an inflow of
    0.3 m0 goes to the half-filled one (the nearest eligible particle), nothing is
    created; 0.7 m0 fills it and the 0.2 m0 left creates a particle (the front is
    0.7 dx deep: nobody within the 0.6 dx clearance of the midpoint)."""
    m0 = DX * DX
    cand = np.array([0, 1], dtype=np.int64)
    x = np.array([[0.5, 0.7], [0.5, 1.2]]) * DX
    col = np.array([0, 0], dtype=np.int64)
    depth = np.array([0.7, 1.2]) * DX
    fluid = np.zeros(2, dtype=np.int64)
    r_s, n_s = np.array([[0.5 * DX, 0.0]]), np.array([[0.0, -1.0]])
    args = (np.array([0.01 * m0]), np.array([m0]), np.array([0.1 * m0]), r_s, n_s, DX,
            0.6 * DX, 0.5 * DX, 2.0 * DX)
    for inflow, m_back, created in ((0.3, 0.8, 0), (0.7, 1.0, 1)):
        for fn in (place_increments, place_increments_scan):
            m = np.array([1.0, 0.5]) * m0
            buf = (np.zeros(1, np.int64), np.zeros(1, np.int64), np.zeros(1))
            extra = (_grid(cand, x, 2.0 * DX),) if fn is place_increments else ()
            k = fn(np.array([[inflow * m0]]), np.zeros((1, 1)), cand, x, col, depth, fluid,
                   m, *args, *extra, *buf, np.zeros(2, dtype=np.bool_))
            assert k == created
            np.testing.assert_allclose(m / m0, [1.0, m_back], rtol=1e-14)
            if created:
                np.testing.assert_allclose(buf[2][0] / m0, 0.2, rtol=1e-12)
