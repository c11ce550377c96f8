r"""Shape and motion of a bubble or droplet: circularity, centroid, rise velocity.

The benchmark quantities of Hysing et al., "Quantitative benchmark computations of
two-dimensional bubble dynamics", Int. J. Numer. Meth. Fluids 60 (2009) 1259, eqs.
(6)–(8), for the fluid inside the scene's initial region (``Initial(fluid=Inside(...))``;
the lighter fluid otherwise):

* circularity ``P_a / P_b``: the perimeter of the circle of the bubble's area over
  the bubble's perimeter;
* centroid ``y_c = int y chi / int chi`` and rise velocity ``v_c = int v chi / int chi``
  (``chi`` the bubble's volume fraction); ``finish`` gives the smallest circularity, the
  largest velocity, a second velocity peak when there is one (after a dip of 2 % of the
  first), each with its time, and the final centroid.

The perimeter of a VoF bubble is the length of the circles fitted to its fractions
inside the mixed cells (the solver's ``interface_length``; exact on a circle, where the
PLIC chords fall 3 % short at 40 cells per unit). For SPH particles it is the length
of the level 1/2 of the bubble's colour smoothed with the Shepard sum of a Wendland C2
kernel of radius ``3 dx`` (the SPH kernel's support) on a uniform grid of spacing
``dx / 2`` (contourpy's lines, the library behind matplotlib's contours); only the
largest closed line counts (a bubble that broke up is the circularity of its main
part).

``circularity_contour`` is that smoothed level-1/2 line for both methods (for a VoF the
cell centres and fractions take the particles' place, ``h`` the cell size): it does not
read the curvature fits, which fail where a grid-scale wiggle sits on the interface
(the square droplet's diagonals, ``docs/method/vof.md``), and there the fitted circles'
length falls short: a circularity above 1. On the exact fractions of a disc it reads
1.0051, 1.0012, 1.0002 at D = 16, 32, 64 cells (second order).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hybrid.diagnostics.registry import analysis


def _indicator_grid(x: np.ndarray, chi: np.ndarray, h: float, lo: np.ndarray,
                    hi: np.ndarray):
    """``(gx, gy, values)`` of the Shepard-smoothed colour on a grid of spacing ``h/2``."""
    from hybrid.diagnostics.smoothing import shepard_average

    step = 0.5 * h
    gx = np.arange(lo[0], hi[0] + 0.5 * step, step)
    gy = np.arange(lo[1], hi[1] + 0.5 * step, step)
    X, Y = np.meshgrid(gx, gy)
    pts = np.column_stack([X.ravel(), Y.ravel()])
    v = np.nan_to_num(shepard_average(x, chi, pts, 3.0 * h), nan=0.0)
    return gx, gy, v.reshape(X.shape)


def particle_perimeter(x: np.ndarray, chi: np.ndarray, h: float) -> float:
    """Length of the largest closed level-1/2 line of the smoothed colour ``chi`` of
    particles (or cell centres) at ``x`` (spacing ``h``)."""
    import contourpy

    inside = chi > 0.5
    if not inside.any():
        return 0.0
    lo = x[inside].min(axis=0) - 4.0 * h
    hi = x[inside].max(axis=0) + 4.0 * h
    near = np.all((x >= lo - 2 * h) & (x <= hi + 2 * h), axis=1)
    gx, gy, v = _indicator_grid(x[near], chi[near], h, lo, hi)
    lines = contourpy.contour_generator(gx, gy, v).lines(0.5)
    best = 0.0
    for ln in lines:
        closed = np.allclose(ln[0], ln[-1])
        seg = np.diff(ln if closed else np.vstack([ln, ln[:1]]), axis=0)
        best = max(best, float(np.sum(np.hypot(seg[:, 0], seg[:, 1]))))
    return best


@analysis("bubble")
class Bubble:
    def __init__(self, scene: Any, comm: Any) -> None:
        self.comm = comm
        from hybrid.scene import Inside

        rho = [f.rho0 for f in scene.fluids]
        fluid = scene.initial.fluid
        # the fluid inside the scene's initial region, else the lighter one
        self.k = (scene.fluid_index(fluid.inside) if isinstance(fluid, Inside)
                  else int(np.argmin(rho)))
        self.particles = scene.regions.mesh is None
        r = scene.resolution
        self.h = r.dx if self.particles else r.cell

    def record(self, solver: Any) -> dict[str, float]:
        s = solver.sample()
        chi = s.alpha[:, self.k]
        w = chi * s.volume
        loc = np.array([np.sum(w), np.sum(w * s.x[:, 1]), np.sum(w * s.u[:, 1])])
        parallel = self.comm is not None and self.comm.size > 1
        if parallel:
            loc = self.comm.allreduce(loc)
        area = loc[0]
        x, c = s.x, chi
        if parallel:
            xs, cs = self.comm.gather(x, root=0), self.comm.gather(c, root=0)
            if self.comm.rank == 0:
                x, c = np.concatenate(xs), np.concatenate(cs)
        p_c = particle_perimeter(x, c, self.h) if not parallel or self.comm.rank == 0 else None
        p_c = self.comm.bcast(p_c, root=0) if parallel else p_c
        if self.particles:
            p = p_c
        else:
            p = solver.interface_length()
            p = self.comm.allreduce(p) if parallel else p
        circle = 2.0 * np.sqrt(np.pi * area)  # the perimeter of the circle of that area
        return {"circularity": float(circle / p) if p > 0 else 0.0,
                "circularity_contour": float(circle / p_c) if p_c > 0 else 0.0,
                "centroid_y": float(loc[1] / area), "rise_velocity": float(loc[2] / area)}

    def finish(self, solver: Any, series: dict[str, list[float]]) -> dict[str, Any]:
        last = self.record(solver)
        t = list(series.get("t", []))
        circ = list(series.get("circularity", []))
        vel = list(series.get("rise_velocity", []))
        out: dict[str, Any] = {"circularity_final": last["circularity"],
                               "circularity_contour_final": last["circularity_contour"],
                               "centroid_y_final": last["centroid_y"],
                               "rise_velocity_final": last["rise_velocity"]}
        if circ and len(t) == len(circ):
            i = int(np.argmin(circ))
            j = int(np.argmax(vel))
            out.update(circularity_min=circ[i], t_circularity_min=t[i],
                       rise_velocity_max=vel[j], t_rise_velocity_max=t[j])
            second = _second_peak(vel, j)
            if second is not None:
                out.update(rise_velocity_second=vel[second], t_rise_velocity_second=t[second])
        return out


#: the dip between the two velocity peaks, as a share of the first, that makes the later
#: one a peak of its own (not a wiggle of the first)
PEAK_PROMINENCE = 0.02


def _second_peak(v: list[float], j: int) -> int | None:
    """Index of the largest interior local maximum of ``v`` after the global maximum
    ``j`` that is separated from it by a dip of at least :data:`PEAK_PROMINENCE` of
    ``v[j]`` below both (Hysing's case 2 has two velocity peaks), or None."""
    best = None
    for k in range(j + 1, len(v) - 1):
        if not (v[k] >= v[k - 1] and v[k] >= v[k + 1]):
            continue
        dip = min(v[j:k + 1])
        if min(v[j], v[k]) - dip >= PEAK_PROMINENCE * v[j] and (best is None or v[k] > v[best]):
            best = k
    return best
