"""Importing the package, the scenes and the diagnostics loads neither PETSc nor dolfinx."""

import subprocess
import sys


def test_no_petsc_or_dolfinx_at_import():
    code = ("import sys, hybrid.scenes, hybrid.diagnostics, hybrid.vof_fem; "
            "print(','.join(m for m in ('petsc4py', 'dolfinx') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == ""
