import sys
from pathlib import Path

import pytest

# tests/ on the path: the slow references are ``coupling.reference``
sys.path.insert(0, str(Path(__file__).parents[1]))


@pytest.fixture(scope="session")
def coupled():
    """The coupled KH solver at L/24 after one step (a non-trivial VoF state)."""
    from hybrid.run import build_solver
    from hybrid.scenes import make

    st = build_solver(make("kelvin_helmholtz", {"mode": "coupled", "resolution": 24}))
    st.advance(st.stable_dt())
    return st
