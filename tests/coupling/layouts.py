"""Particle and segment layouts shared by the coupling's kernel tests."""

import numpy as np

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


def oblique_channel(comm, nx, U):
    """A coupled band y in [1/4, 3/4] crossed by a uniform oblique stream ``U`` (analytic
    outer flow: every rank computes the same ghost states): particles are created on the
    inflow side, removed on the outflow side, wrap across the periodic sides and merge.
    The band is decomposed on ``comm`` when given."""
    from hybrid.coupling.decomposition import coupled_slabs
    from hybrid.coupling.ghosts import band_lattice
    from hybrid.coupling.outer import uniform_outer
    from hybrid.coupling.stepper import CoupledStepper, Interface
    from hybrid.scene import Box, Domain, Fluid, Initial, Regions, Resolution, Scene, Time
    from hybrid.sph import build as build_sph

    dx = 1.0 / nx
    band = Box((0.0, 0.25), (1.0, 0.75))
    scene = Scene(name="channel", domain=Domain((0.0, 0.0), (1.0, 1.0), (True, True)),
                  fluids=(Fluid("water", 1.0, 10.0, 7.0, 0.01),),
                  initial=Initial("water", lambda x: np.tile(U, (len(x), 1))),
                  regions=Regions(sph=band), resolution=Resolution(dx=dx), time=Time(t_end=10.0))
    xs = (np.arange(nx) + 0.5) * dx
    r = np.concatenate([np.column_stack([xs, np.full(nx, y)]) for y in (0.25, 0.75)])
    n_in = np.concatenate([np.tile([0.0, s], (nx, 1)) for s in (1.0, -1.0)])
    t = np.column_stack([n_in[:, 1], -n_in[:, 0]])
    slabs = (lambda size, width: coupled_slabs(scene, size, width)) if comm else None
    sph = build_sph(scene, comm, slabs=slabs)
    d, res = scene.domain, scene.resolution
    idx, _ = band_lattice(band, d.lo, d.hi, d.periodic, dx, res.H)
    gx = np.asarray(d.lo) + (idx + 0.5) * dx
    outer = uniform_outer(0.0, U, (1.0,), m0=np.array([1.0]))
    interface = Interface(r, n_in, t, np.full(len(r), dx), np.arange(len(r)), len(r), gx,
                          lambda p: band.signed_distance(p) <= 0.0, (d.lo, d.hi), d.size)
    return CoupledStepper(sph, outer, interface, ("water",), comm=comm)
