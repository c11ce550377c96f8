"""An acoustic pulse crossing the coupled interface: VoF -> SPH -> VoF.

The KH strip (SPH band ``y in [L/4, 3L/4]``, VoF elsewhere, periodic), one fluid at
rest, and a plane Gaussian pressure pulse ``p = A exp(-(y - y0)^2 / w^2)`` travelling
in ``+y`` (``u_y = p / (rho0 c)``, a simple wave) starting in the lower VoF part. The
reflected amplitude at the coupled interface measures how transparent it is.
"""

from __future__ import annotations

import numpy as np

from hybrid.scene import (Box, Domain, Fluid, Initial, MeshSpec, Output, Physics, Regions,
                          Resolution, Scene, Time, substeps_value)
from hybrid.scenes.registry import scene

RHO0 = 1.0
C = 10.0


@scene("coupled_pulse")
def coupled_pulse(resolution: int = 120, amplitude: float = 0.5, width: float = 0.08,
                  y0: float = -0.2, t_end: float = 0.08, mode: str = "coupled",
                  dt: float = 0.0, substeps: str = "auto") -> Scene:
    """Acoustic pulse crossing the coupled interface VoF -> SPH -> VoF (reflection).

    ``mode = "vof"`` runs the same pulse on the VoF mesh alone (the reference whose
    difference from the coupled run is the reflection); ``dt > 0`` fixes the step;
    ``substeps`` auto|K the SPH steps per VoF step of the coupled run (``Time.substeps``).
    """
    dx = 1.0 / resolution

    def pressure(x: np.ndarray) -> np.ndarray:
        return amplitude * np.exp(-((x[:, 1] - y0) ** 2) / width**2)

    def velocity(x: np.ndarray) -> np.ndarray:
        v = np.zeros_like(x)
        v[:, 1] = pressure(x) / (RHO0 * C)
        return v

    periodic = {"left": "periodic", "right": "periodic", "bottom": "periodic",
                "top": "periodic"}
    if mode == "coupled":
        regions = Regions(sph=Box((0.0, 0.25), (1.0, 0.75)),
                          mesh=MeshSpec("kh_coupled_strip", {"L": 1.0, "dx": dx,
                                                             "cell_over_dx": 3, "cell": "quad"}),
                          coupled="coupled", boundaries={**periodic, "coupled": "coupled"})
    else:
        cells = resolution // 3
        regions = Regions(mesh=MeshSpec("periodic_box", {"L": 1.0, "y0": -1.0, "y1": 1.0,
                                                         "nx": cells, "ny": 2 * cells,
                                                         "cell": "quad"}),
                          boundaries=periodic)
    return Scene(
        name="coupled_pulse",
        domain=Domain((0.0, -1.0), (1.0, 1.0), (True, True)),
        fluids=(Fluid("water", RHO0, C, 7.0, 0.0),),
        initial=Initial(fluid="water", velocity=velocity, pressure=pressure),
        regions=regions,
        resolution=Resolution(dx=dx),
        time=Time(t_end=t_end, dt=dt if dt > 0 else None, substeps=substeps_value(substeps)),
        physics=Physics(),
        output=Output(every=0.0, series_every=0.005),
        analysis=("pressure_profile",),
    )
