"""Interface reconstruction step: classify, Youngs (+ LVIRA) normals, PLIC planes.

Runs on the mixed owned cells only, then sends the planes to the halo (one exchange).
The result is ``plic`` (n_ext, 4): ``flag, nx, ny, s`` per cell (see
:mod:`hybrid.vof_fem.plic`).
"""

from __future__ import annotations

import numpy as np

from hybrid.vof_fem.faces import FVMesh
from hybrid.vof_fem.plic import (classify, lvira_normals, pack_planes, plane_constants,
                                 youngs_normals)

#: alpha within this of 0 or 1 is a pure cell (no reconstruction)
PURE_TOL = 1e-12
#: normal schemes: Youngs alone, or LVIRA started from Youngs
NORMALS = ("youngs", "lvira")
#: LVIRA stencils: the face neighbours, or all cells sharing a vertex
STENCILS = ("face", "vertex")


class Reconstruction:
    """Work arrays built once; :meth:`__call__` fills and returns ``plic``."""

    def __init__(self, fv: FVMesh, normals: str = "lvira", width: float = 0.35,
                 xtol: float = 1e-9, stencil: str = "face") -> None:
        from hybrid.errors import ConfigError

        if normals not in NORMALS:
            raise ConfigError(f"normals = {normals!r} is not allowed: one of {NORMALS}")
        if stencil not in STENCILS:
            raise ConfigError(f"stencil = {stencil!r} is not allowed: one of {STENCILS}")
        self.fv = fv
        self.lvira = normals == "lvira"
        self.width = width
        self.xtol = xtol
        # LVIRA stencil: the face neighbours of each owned cell (default; measured on the
        # single vortex: E1 6.8e-3 / 8.5e-4 at 64 / 128 quads against 1.05e-2 / 1.53e-3
        # with all vertex neighbours), or every cell sharing a vertex (not itself)
        sptr = [0]
        scells: list[int] = []
        mx = fv.cvx.shape[1]
        if stencil == "face":
            nbr: list[set] = [set() for _ in range(fv.n_own)]
            for o, q in zip(fv.fo.tolist(), fv.fn.tolist()):
                if o < fv.n_own:
                    nbr[o].add(q)
                if q < fv.n_own:
                    nbr[q].add(o)
        for c in range(fv.n_own):
            if stencil == "face":
                cells = nbr[c]
            else:
                cells = set(fv.vcells[fv.vptr[c * mx]:fv.vptr[(c + 1) * mx]].tolist())
            cells.discard(c)
            # by centroid: the misfit sums run in the same order on any number of ranks
            scells.extend(sorted(cells, key=lambda d: (float(fv.cy[d]), float(fv.cx[d]))))
            sptr.append(len(scells))
        self.sptr = np.array(sptr, dtype=np.int64)
        self.scells = np.array(scells, dtype=np.int64)
        self.flag = np.zeros(fv.n_ext, dtype=np.int64)
        self.nrm = np.zeros((fv.n_own, 2))
        self.s = np.zeros(fv.n_own)
        self.plic = np.zeros((fv.n_ext, 4))
        self.n_mixed = 0

    def __call__(self, alpha: np.ndarray) -> np.ndarray:
        fv = self.fv
        self.n_mixed = classify(alpha, fv.n_ext, PURE_TOL, self.flag)
        youngs_normals(alpha, fv.vol, fv.nvert, fv.cvx, fv.cvy, fv.cx, fv.cy, fv.vptr,
                       fv.vcells, self.flag, fv.n_own, self.nrm)
        if self.lvira:
            lvira_normals(alpha, fv.vol, fv.nvert, fv.cvx, fv.cvy, fv.cx, fv.cy, self.sptr,
                          self.scells, self.flag, fv.n_own, self.nrm, self.width, self.xtol)
        plane_constants(alpha, fv.vol, fv.nvert, fv.cvx, fv.cvy, fv.cx, fv.cy, self.flag,
                        fv.n_own, self.nrm, self.s)
        p = self.plic
        pack_planes(self.flag, self.nrm, self.s, fv.n_own, p)
        fv.halo.update(p)
        return p
