"""Boundary conditions of the VoF solver on tagged facets.

Kinds (``Scene.regions.boundaries``): ``wall`` (no-slip, zero flux), ``slip`` (zero
flux, no shear), ``periodic`` (matched face pairs, no boundary faces remain),
``coupled`` / ``dirichlet`` (values of ``p``, ``u`` and ``alpha`` per facet, set from
arrays every step: :meth:`BoundaryData.set` is the coupling's entry point, ordered as
:meth:`BoundaryData.faces`), and the open boundaries :class:`~hybrid.scene.Inlet`
(Dirichlet ``u``, ``alpha`` from the scene's callables each step) and
:class:`~hybrid.scene.Outlet` (Dirichlet ``p``, zero-gradient ``u`` and ``alpha``):
:class:`OpenBoundaries`.

On a Dirichlet face with ``u`` the predicted flux is ``L n . u_b``; with ``p`` the
pressure equation gets the face Laplacian towards ``p_b`` (so with both, the flux is
``L n . u_b`` corrected by the pressure difference, as OpenFOAM does with fixedValue
``U`` and ``p``); with ``p`` alone the predicted flux uses the cell velocity. ``alpha``
enters with inflow; outflow carries the cell's ``alpha``.
"""

from __future__ import annotations

import numpy as np

from hybrid.errors import ConfigError

WALL, SLIP, DIRICHLET = 0, 1, 2
KIND_CODES = {"wall": WALL, "slip": SLIP, "coupled": DIRICHLET, "dirichlet": DIRICHLET,
              "inlet": DIRICHLET, "outlet": DIRICHLET}


#: the running mean of a transmissive outlet spans this many sound crossings l / c
TAU_LENGTHS = 4.0


def boundary_kinds(boundaries: dict) -> dict[str, str]:
    """The scene's ``regions.boundaries`` as kind names: :class:`~hybrid.scene.Inlet`
    and :class:`~hybrid.scene.Outlet` become ``inlet`` and ``outlet``."""
    from hybrid.scene import Inlet, Outlet

    return {name: ("inlet" if isinstance(k, Inlet) else "outlet" if isinstance(k, Outlet)
                   else k) for name, k in boundaries.items()}


class OpenBoundaries:
    """The scene's inlets and outlets, applied to :class:`BoundaryData` before each step.

    An inlet's faces get Dirichlet ``u`` and ``alpha`` from its callables at the face
    midpoints and the step's start time (``t_n``; the predicted flux is
    ``L n . u(x_f, t_n)``); an outlet's faces Dirichlet ``p`` and, for backflow, its
    ``alpha``, and no viscous stress (zero-gradient velocity), set once.
    """

    def __init__(self, bd: "BoundaryData", boundaries: dict, c: float = 0.0,
                 length: float = 1.0) -> None:
        from hybrid.scene import Inlet, Outlet

        self.bd = bd
        self.inlets = [(n, b, bd.faces(n)) for n, b in boundaries.items() if isinstance(b, Inlet)]
        #: transmissive outlets: (faces, far-field pressure)
        self.transmissive: list[tuple[np.ndarray, float]] = []
        for name, b in boundaries.items():
            if isinstance(b, Outlet):
                idx = bd.faces(name)
                bd.set(name, p=np.full(len(idx), float(b.pressure)),
                       alpha=np.full(len(idx), float(b.backflow)))
                bd.viscous[idx] = False
                if b.transmissive:
                    self.transmissive.append((idx, float(b.pressure)))
        self.c = float(c)
        self.length = float(length)
        #: running mean of each transmissive outlet's normal velocity (None: not yet)
        self._ubar: list[np.ndarray | None] = [None] * len(self.transmissive)
        fv = bd.fv
        self._x = {n: np.column_stack([fv.bmx[idx], fv.bmy[idx]]) for n, _, idx in self.inlets}

    def apply(self, t: float) -> None:
        """Inlet values at time ``t``; a fraction outside [0, 1] is a ConfigError."""
        from hybrid.scene import open_value

        for name, b, idx in self.inlets:
            x = self._x[name]
            u = open_value(b.velocity, x, t, (len(idx), 2))
            a = open_value(b.fraction, x, t, (len(idx),))
            if len(a) and not np.all((a >= 0.0) & (a <= 1.0)):
                raise ConfigError(f"regions.boundaries[{name!r}].fraction at t = {t:.6g} is "
                                  f"not allowed: a volume fraction in [0, 1] (got "
                                  f"{float(a.min()):.3g} .. {float(a.max()):.3g})")
            self.bd.set(name, u=np.ascontiguousarray(u), alpha=np.ascontiguousarray(a))

    # ------------------------------------------------------- transmissive outlets
    def transmit(self, dt: float, ut: np.ndarray, rho: np.ndarray, bcoef: np.ndarray) -> None:
        r"""Transmissive outlets as a Robin condition of the pressure equation.

        The incoming characteristic is held at its far-field value (Thompson 1987;
        Poinsot & Lele 1992): ``p_b = p_inf + rho c (phi_b / L - ubar)``, ``ubar`` the
        running mean of the face's normal velocity over ``tau = 4 l / c``. With the face flux
        ``phi_b = L (u*_n + dt (p_c - p_b) / (rho delta))`` this is
        ``p_b = (P_0 + k p_c) / (1 + k)``, ``P_0 = p_inf + rho c (u*_n - ubar)``,
        ``k = c dt / delta``: a Dirichlet face of value ``P_0`` whose coefficient is
        ``bcoef / (1 + k)``. Sets ``P_0`` and scales ``bcoef`` (call between the
        predicted boundary fluxes and the pressure assembly).
        """
        fv, bd = self.bd.fv, self.bd
        self._k = []
        for j, (idx, p_inf) in enumerate(self.transmissive):
            cell = fv.bc[idx]
            un = ut[cell, 0] * fv.bnx[idx] + ut[cell, 1] * fv.bny[idx]
            if self._ubar[j] is None:
                self._ubar[j] = un.copy()
            k = self.c * dt / fv.bdelta[idx]
            bd.p[idx] = p_inf + rho[cell] * self.c * (un - self._ubar[j])
            bcoef[idx] /= 1.0 + k
            self._k.append(k)

    def transmitted(self, dt: float, p: np.ndarray, u: np.ndarray) -> None:
        """After the pressure solve: the faces' pressure ``(P_0 + k p_c) / (1 + k)`` (what
        the corrected fluxes use) and the running means advanced with ``u`` (the
        predicted velocity). The running means are not in a checkpoint: a resumed run
        starts them again from the velocity it resumes with."""
        fv, bd = self.bd.fv, self.bd
        tau = TAU_LENGTHS * self.length / self.c
        for j, (idx, _) in enumerate(self.transmissive):
            cell = fv.bc[idx]
            k = self._k[j]
            bd.p[idx] = (bd.p[idx] + k * p[cell]) / (1.0 + k)
            un = u[cell, 0] * fv.bnx[idx] + u[cell, 1] * fv.bny[idx]
            self._ubar[j] += (dt / tau) * (un - self._ubar[j])


class BoundaryData:
    """Per-boundary-face kinds and Dirichlet values of one rank."""

    def __init__(self, fv, kinds: dict[str, str]) -> None:
        self.fv = fv
        nb = len(fv.bc)
        self.kind = np.full(nb, WALL, dtype=np.int64)
        self.group_faces: dict[str, np.ndarray] = {}
        for name, kind in kinds.items():
            if kind == "periodic":
                continue
            idx = fv.boundary_faces(name)
            self.kind[idx] = KIND_CODES[kind]
            self.group_faces[name] = idx
        self.kinds = dict(kinds)
        self.p = np.zeros(nb)
        self.u = np.zeros((nb, 2))
        self.alpha = np.ones(nb)
        self.has_p = np.zeros(nb, dtype=bool)
        self.has_u = np.zeros(nb, dtype=bool)
        self.viscous = self.kind != SLIP  # walls: u_b = 0; Dirichlet faces: u_b

    def faces(self, name: str) -> np.ndarray:
        """Boundary-face indices of group ``name`` (the order of :meth:`set` arrays)."""
        if name not in self.group_faces:
            raise ConfigError(f"boundary group {name!r} has no Dirichlet/wall faces; "
                              f"groups: {sorted(self.group_faces)}")
        return self.group_faces[name]

    def set(self, name: str, p=None, u=None, alpha=None) -> None:
        """Set Dirichlet values of group ``name`` (arrays in :meth:`faces` order)."""
        idx = self.faces(name)
        if self.kinds[name] not in ("coupled", "dirichlet", "inlet", "outlet"):
            raise ConfigError(f"boundary group {name!r} is a {self.kinds[name]!r} boundary; "
                              "Dirichlet values need kind 'coupled', 'dirichlet', 'inlet' "
                              "or 'outlet'")
        n = len(idx)
        if p is not None:
            self.p[idx] = _shaped(p, (n,), name, "p")
            self.has_p[idx] = True
        if u is not None:
            self.u[idx] = _shaped(u, (n, 2), name, "u")
            self.has_u[idx] = True
        if alpha is not None:
            self.alpha[idx] = _shaped(alpha, (n,), name, "alpha")

    def midpoints(self, name: str) -> np.ndarray:
        idx = self.faces(name)
        return np.column_stack([self.fv.bmx[idx], self.fv.bmy[idx]])


def _shaped(v, shape, name, what) -> np.ndarray:
    if isinstance(v, np.ndarray) and v.shape == shape and v.dtype == np.float64:
        a = v  # the coupling's per-step arrays: no broadcast view to build
    else:
        a = np.broadcast_to(np.asarray(v, dtype=float), shape)
    if not np.isfinite(a).all():
        raise ConfigError(f"Dirichlet {what} of boundary {name!r}: non-finite value")
    return a
