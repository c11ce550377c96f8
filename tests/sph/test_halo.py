"""The halo: the owned particles another rank needs are those within the slab width of
its slab, periodic images included (against a brute-force distance)."""

import numpy as np

from hybrid.sph.decomposition import Slabs
from hybrid.sph.halo import select
from reference import slab_distance_reference


def test_halo_selection_matches_brute_force():
    rng = np.random.default_rng(5)
    slabs = Slabs(axis=0, lo=0.0, length=1.0, periodic=True, size=4, width=0.12)
    x = np.column_stack([rng.uniform(0, 1, 1000), rng.uniform(0, 1, 1000)])
    nbrs = np.array(slabs.neighbours(0))
    assert list(nbrs) == [1, 3]
    idx, off = select(slabs, x, 1000, nbrs)
    for k, s in enumerate(nbrs):
        a, b = slabs.cut(s), slabs.cut(s + 1)
        ref = [i for i in range(1000)
               if min(abs(((x[i, 0] - a + 0.5) % 1.0) - 0.5), abs(((x[i, 0] - b + 0.5) % 1.0)
                                                                   - 0.5)) < 0.12
               or a <= x[i, 0] < b]
        assert list(idx[off[k]:off[k + 1]]) == ref
