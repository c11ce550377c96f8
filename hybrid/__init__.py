"""hybrid: coupled SPH / Volume-of-Fluid solver for two-phase flows.

The method is Wicker, Bürkle, Koch, Bauer, "Coupling of SPH and Volume-of-Fluid",
building on Werdelmann et al., J. Comput. Phys. 444 (2021) 110562.

Importing the package changes nothing in the process; the process-wide settings
(threads, environment) are made by :func:`hybrid.runtime.configure`, which the command
line and :func:`hybrid.run.run` call.
"""

__version__ = "0.1.0"
