"""hybrid: coupled SPH / Volume-of-Fluid solver for two-phase flows.

The method is Wicker, Bürkle, Koch, Bauer, "Coupling of SPH and Volume-of-Fluid",
building on Werdelmann et al., J. Comput. Phys. 444 (2021) 110562.
"""

__version__ = "0.1.0"

import os as _os

# dolfinx partitions a distributed mesh with PT-SCOTCH, whose threaded runs differ from
# run to run (measured: the coupled KH mesh on 2 ranks got one of two partitions at
# random), so a 2-rank VoF was not reproducible to the last bit and a checkpoint could
# be resumed onto another partition. One SCOTCH thread gives one partition every run.
# Set before SCOTCH partitions anything; users may override.
_os.environ.setdefault("SCOTCH_PTHREAD_NUMBER", "1")
