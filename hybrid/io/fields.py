"""A run's written fields read back as a :class:`~hybrid.solver.Sample`: figures of a
finished run without running it again.

A results folder's ``fields/`` holds, per output index ``k``, ``particles_<k>.vtu`` (SPH
and coupled runs: every live particle with ``u, rho, p, m, fluid, kind``) and
``vof_<k>.xdmf`` with its ``.h5`` (VoF and coupled runs: DG-0 ``alpha, p, rho, u`` per
cell). :func:`read_sample` joins what is there for one ``k``: the fluid particles and
the cells, as the solver's own ``sample()`` gives them (cell centroids, areas; one-hot
volume fractions for particles).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from hybrid.errors import ConfigError
from hybrid.solver import Sample


def output_indices(fields: Path | str) -> list[int]:
    """The output indices present in ``fields`` (either kind of file), ascending."""
    found = set()
    for p in Path(fields).glob("*_*.*"):
        m = re.fullmatch(r"(particles|vof)_(\d+)\.(vtu|xdmf)", p.name)
        if m:
            found.add(int(m.group(2)))
    return sorted(found)


def read_particles(path: Path | str, n_fluids: int) -> Sample:
    """The fluid particles of a ``particles_<k>.vtu``: positions, velocities, volumes
    ``m / rho`` (NaN for files written without ``m``), one-hot ``alpha``, ``rho``, ``p``."""
    import meshio

    from hybrid.sph.particles import FLUID

    mesh = meshio.read(str(path))
    d = mesh.point_data
    sel = np.asarray(d["kind"]).ravel() == FLUID
    fluid = np.asarray(d["fluid"]).ravel()[sel].astype(np.int64)
    if len(fluid) and fluid.max() >= n_fluids:
        raise ConfigError(f"{path}: a particle of fluid {int(fluid.max())}, but the run has "
                          f"{n_fluids} fluid(s)")
    rho = np.asarray(d["rho"], dtype=float).ravel()[sel]
    m = np.asarray(d["m"], dtype=float).ravel()[sel] if "m" in d else np.full(len(rho), np.nan)
    alpha = np.zeros((len(fluid), n_fluids))
    alpha[np.arange(len(fluid)), fluid] = 1.0
    return Sample(x=np.asarray(mesh.points, dtype=float)[sel, :2].copy(),
                  u=np.asarray(d["u"], dtype=float)[sel, :2].copy(), volume=m / rho,
                  alpha=alpha, rho=rho, p=np.asarray(d["p"], dtype=float).ravel()[sel])


def _polygon_centroids(nodes: np.ndarray, cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centroids and areas of convex cells given by node lists in any order (the nodes
    are sorted by angle about their mean first: a quadrilateral's tensor-product order
    is not cyclic)."""
    pts = nodes[cells][:, :, :2]                                   # (C, k, 2)
    mean = pts.mean(axis=1, keepdims=True)
    ang = np.arctan2(pts[:, :, 1] - mean[:, :, 1], pts[:, :, 0] - mean[:, :, 0])
    pts = np.take_along_axis(pts, np.argsort(ang, axis=1)[:, :, None], axis=1)
    x, y = pts[:, :, 0], pts[:, :, 1]
    xn, yn = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
    cross = x * yn - xn * y
    area = 0.5 * cross.sum(axis=1)
    cx = ((x + xn) * cross).sum(axis=1) / (6.0 * area)
    cy = ((y + yn) * cross).sum(axis=1) / (6.0 * area)
    return np.column_stack([cx, cy]), np.abs(area)


def read_vof(path: Path | str, n_fluids: int) -> Sample:
    """The cells of a ``vof_<k>.xdmf`` (its ``.h5``): centroids, ``u``, areas, ``alpha``
    (fluid 0's fraction and its complement for two fluids), ``rho``, ``p``."""
    import h5py

    h5 = Path(path).with_suffix(".h5")
    if not h5.exists():
        raise ConfigError(f"{h5}: missing (the VoF fields of {path})")
    with h5py.File(h5, "r") as f:
        nodes = np.asarray(f["Mesh/mesh/geometry"], dtype=float)
        cells = np.asarray(f["Mesh/mesh/topology"], dtype=np.int64)

        def field(name: str) -> np.ndarray:
            g = f[f"Function/{name}"]
            return np.asarray(g[sorted(g)[-1]], dtype=float)

        a, p, rho, u = field("alpha")[:, 0], field("p")[:, 0], field("rho")[:, 0], field("u")
    x, vol = _polygon_centroids(nodes, cells)
    alpha = np.column_stack([a, 1.0 - a]) if n_fluids == 2 else np.ones((len(a), 1))
    return Sample(x=x, u=u[:, :2].copy(), volume=vol, alpha=alpha, rho=rho, p=p)


def read_sample(fields: Path | str, index: int | None = None, n_fluids: int = 2) -> Sample:
    """Particles and cells written at output ``index`` (the last one by default) in the
    folder ``fields``, as one :class:`~hybrid.solver.Sample`."""
    fields = Path(fields)
    have = output_indices(fields)
    if not have:
        raise ConfigError(f"{fields}: no particles_*.vtu or vof_*.xdmf (was the run made with "
                          "output_dt = 0 and no final output?)")
    k = have[-1] if index is None else int(index)
    if k not in have:
        raise ConfigError(f"{fields}: no output {k}; there are {have}")
    parts = []
    vtu, xdmf = fields / f"particles_{k:05d}.vtu", fields / f"vof_{k:05d}.xdmf"
    if vtu.exists():
        parts.append(read_particles(vtu, n_fluids))
    if xdmf.exists():
        parts.append(read_vof(xdmf, n_fluids))
    return Sample.concatenate(parts)


class WrittenState:
    """The last written state of a finished run, standing in for its solver where only
    ``t`` and ``sample()`` are read (figures)."""

    def __init__(self, folder: Path, t: float, n_fluids: int) -> None:
        self.folder, self.t, self.n_fluids = folder, t, n_fluids

    def sample(self) -> Sample:
        return read_sample(self.folder / "fields", None, self.n_fluids)


def finished_run(folder: Path | str):
    """A finished run's :class:`hybrid.run.Result` from its results folder: the summary,
    the series and, as ``solver``, its last written state (:class:`WrittenState`)."""
    import json

    from hybrid.io.series import read_series
    from hybrid.run import Result

    folder = Path(folder)
    for name in ("summary.json", "series.csv"):
        if not (folder / name).exists():
            raise ConfigError(f"{folder}: no {name} (not a finished run's results folder)")
    summary = json.loads((folder / "summary.json").read_text())
    n_fluids = len(summary["mass"]["final"])
    return Result(summary=summary, series=read_series(folder / "series.csv"), out=folder,
                  solver=WrittenState(folder, float(summary["t_end"]), n_fluids))
