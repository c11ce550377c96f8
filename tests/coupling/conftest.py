import sys
from pathlib import Path

# tests/ on the path: the slow references are ``coupling.reference``
sys.path.insert(0, str(Path(__file__).parents[1]))
