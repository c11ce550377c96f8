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

    def __init__(self, bd: "BoundaryData", boundaries: dict) -> None:
        from hybrid.scene import Inlet, Outlet

        self.bd = bd
        self.inlets = [(n, b, bd.faces(n)) for n, b in boundaries.items() if isinstance(b, Inlet)]
        for name, b in boundaries.items():
            if isinstance(b, Outlet):
                idx = bd.faces(name)
                bd.set(name, p=np.full(len(idx), float(b.pressure)),
                       alpha=np.full(len(idx), float(b.backflow)))
                bd.viscous[idx] = False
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
                              "Dirichlet values need kind 'coupled' or 'dirichlet'")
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
