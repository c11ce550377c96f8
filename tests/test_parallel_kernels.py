"""Every ``parallel=True`` kernel binds one name per statement.

Numba 0.56 (Debian 12's) silently drops the ``prange`` writes into arrays bound by a
tuple assignment in a parallel kernel: ``x, p = parts`` always, and the five-name
``x, u, rho, p, V = parts.x, ...`` of the wall kernel (docs/method/README.md); serial
kernels are not affected.
The first test shows the fault on this machine's Numba, the second keeps the package
free of the pattern."""

import ast
from pathlib import Path

import numba
import numpy as np
import pytest
from numba import njit, prange

ROOT = Path(__file__).resolve().parents[1] / "hybrid"


def _parallel(dec: ast.expr) -> bool:
    return (isinstance(dec, ast.Call) and any(
        k.arg == "parallel" and isinstance(k.value, ast.Constant) and k.value.value is True
        for k in dec.keywords))


def _tuple_binds(fn: ast.FunctionDef) -> list[int]:
    """Lines of ``a, b = t`` or ``a, b = t.a, t.b`` in ``fn``: a tuple assignment that
    binds existing objects (names, attributes), as arrays are bound. Scalars unpacked
    from a call or from subscripts (``e, b = f(i)``, ``lx, ly = box[0], box[1]``) are not
    affected and not flagged."""
    lines = []
    for node in ast.walk(fn):
        if not (isinstance(node, ast.Assign)
                and any(isinstance(t, ast.Tuple) for t in node.targets)):
            continue
        v = node.value
        if isinstance(v, (ast.Name, ast.Attribute)) or (
                isinstance(v, ast.Tuple)
                and any(isinstance(e, (ast.Name, ast.Attribute)) for e in v.elts)):
            lines.append(node.lineno)
    return lines


@pytest.mark.filterwarnings("ignore::numba.NumbaPerformanceWarning")
def test_writes_survive_one_bind_per_statement_and_not_a_tuple_bind():
    @njit(parallel=True)
    def through_tuple(n, arrays):
        src, dst = arrays
        for i in prange(n):
            dst[i] = 2.0 * src[i]

    @njit(parallel=True)
    def one_per_statement(n, arrays):
        src = arrays[0]
        dst = arrays[1]
        for i in prange(n):
            dst[i] = 2.0 * src[i]

    a = (np.arange(5.0), np.zeros(5))
    one_per_statement(5, a)
    assert np.array_equal(a[1], 2.0 * a[0])
    b = (np.arange(5.0), np.zeros(5))
    through_tuple(5, b)
    if tuple(int(v) for v in numba.__version__.split(".")[:2]) <= (0, 56):
        assert np.array_equal(b[1], np.zeros(5))   # the fault the rule below avoids


def test_no_parallel_kernel_binds_by_tuple_assignment():
    bad = []
    for path in sorted(ROOT.rglob("*.py")):
        tree = ast.parse(path.read_text())
        for fn in ast.walk(tree):
            if isinstance(fn, ast.FunctionDef) and any(_parallel(d) for d in fn.decorator_list):
                bad += [f"{path.relative_to(ROOT.parent)}:{ln} ({fn.name})"
                        for ln in _tuple_binds(fn)]
    assert not bad, "tuple assignment in a parallel kernel: " + ", ".join(bad)


def test_the_rule_flags_array_binds_and_not_scalars():
    src = '''
@njit(parallel=True)
def k(n, parts, box):
    x, p = parts
    u, V = parts.u, parts.V
    lx, ly = box[0], box[1]
    for i in prange(n):
        e, b = f(i)
'''
    fn = ast.parse(src).body[0]
    assert _parallel(fn.decorator_list[0])
    assert _tuple_binds(fn) == [4, 5]
