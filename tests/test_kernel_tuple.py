"""Kernel tuples are typed without Numba 0.56's fingerprint fault (hybrid.kernel_tuple).

The first test shows the fault on this machine's Numba: a named tuple of eight arrays
gets a fingerprint whose first 40 bytes are not what was written. The others check the
workaround: no fingerprint, no Python ``typeof`` per call, the type Numba would give the
tuple, a new type (and a correct result) for a field of another layout, and every named
tuple of the package that reaches a kernel is a kernel tuple."""

import importlib
import pkgutil
from collections import namedtuple
from typing import NamedTuple

import numba
import numpy as np
import pytest
from numba import njit, prange
from numba._dispatcher import compute_fingerprint
from numba.core import dispatcher, types

import hybrid
from hybrid.kernel_tuple import kernel_tuple

FIELDS = "x u rho p V m fluid kind"


Eight = kernel_tuple(NamedTuple("Eight", [(f, np.ndarray) for f in FIELDS.split()]))


def _arrays(n=7):
    return [np.arange(n, dtype=float) + k for k in range(6)] + [
        np.arange(n, dtype=np.int32), np.ones(n, dtype=np.int32)]


@njit
def _weighted(t):
    s = 0.0
    for i in range(t.x.shape[0]):
        s += t.x[i] * t.m[i] + t.fluid[i] - t.kind[i]
    return s


@njit(parallel=True)
def _scaled(t, out):
    for i in prange(t.rho.shape[0]):
        out[i] = 2.0 * t.rho[i] + t.V[i]


def test_numba_loses_the_start_of_a_long_fingerprint():
    Plain = namedtuple("Plain", FIELDS)
    fp = compute_fingerprint(Plain(*_arrays()))
    # what Numba writes first: the class name, then the fields; past 40 bytes the
    # buffer moved to the heap without them
    assert len(fp) > 40
    assert not fp.startswith(b"Plain(")
    short = namedtuple("Short", "a")
    assert compute_fingerprint(short(np.zeros(2))).startswith(b"Short(")


def test_a_kernel_tuple_has_no_fingerprint_and_keeps_its_fields():
    t = Eight(*_arrays())
    with pytest.raises(NotImplementedError):
        compute_fingerprint(t)
    assert t.rho is t[2] and Eight._fields == tuple(FIELDS.split())
    assert t._replace(p=np.zeros(7)).p.sum() == 0.0
    with pytest.raises(AttributeError, match="kernel tuple"):
        t._asdict()


def test_its_type_is_numbas_named_tuple_type():
    a = _arrays()
    Plain = namedtuple("Eight", FIELDS)
    expected = numba.typeof(Plain(*a))
    got = numba.typeof(Eight(*a))
    assert isinstance(got, types.NamedTuple) and got.instance_class is Eight
    assert got.types == expected.types
    uni = kernel_tuple(namedtuple("Uni", "a b"))
    assert isinstance(numba.typeof(uni(np.zeros(2), np.ones(3))), types.NamedUniTuple)


def test_calls_do_not_reach_the_python_typeof(monkeypatch):
    t = Eight(*_arrays())
    ref = float(np.sum(t.x * t.m + t.fluid - t.kind))
    assert _weighted(t) == ref  # compiled here: Numba's Python typeof runs once
    out = np.zeros(7)
    _scaled(t, out)
    calls = []
    orig = dispatcher._DispatcherBase.typeof_pyval
    monkeypatch.setattr(dispatcher._DispatcherBase, "typeof_pyval",
                        lambda self, v: calls.append(v) or orig(self, v))
    junk = []
    for k in range(200):
        junk.append(np.zeros(k % 13 + 1))  # keep the heap moving, as a run does
        assert _weighted(Eight(*_arrays())) == ref
        _scaled(t, out)
    assert calls == []
    np.testing.assert_array_equal(out, 2.0 * t.rho + t.V)


def test_a_field_of_another_layout_is_typed_as_such():
    a = _arrays(14)
    strided = [x[::2] for x in a]  # not contiguous: layout "A"
    t = Eight(*strided)
    ty = numba.typeof(t)
    assert ty.types[0].layout == "A" and numba.typeof(Eight(*_arrays())).types[0].layout == "C"
    assert _weighted(t) == float(np.sum(t.x * t.m + t.fluid - t.kind))


def _package_named_tuples():
    for info in pkgutil.walk_packages(hybrid.__path__, "hybrid."):
        mod = importlib.import_module(info.name)
        for obj in vars(mod).values():
            if (isinstance(obj, type) and issubclass(obj, tuple) and hasattr(obj, "_fields")
                    and obj.__module__ == mod.__name__):
                yield obj


def test_every_named_tuple_of_arrays_in_the_package_is_a_kernel_tuple():
    """A named tuple with an array field is for a kernel; the one that is not (the
    stepper's ``Interface``, read in Python) is named here."""
    python_only = {"hybrid.coupling.stepper.Interface"}
    found = []
    for cls in _package_named_tuples():
        name = f"{cls.__module__}.{cls.__name__}"
        notes = getattr(cls, "__annotations__", {}).values()
        arrays = any("ndarray" in str(a) for a in notes)
        if arrays and name not in python_only:
            found.append(name)
            assert "_numba_type_" in vars(cls), f"{name} is not a kernel tuple"
    assert len(found) >= 13


def test_the_same_fields_keep_their_type_by_identity_and_new_ones_are_typed():
    """A tuple of the very arrays of an earlier one is typed by their identity; arrays of
    another dtype or layout (new objects) get their own type; the latest field sets are
    held (so their ids stay theirs), at most RECENT of them."""
    import gc

    from hybrid import kernel_tuple as kt

    Pair = kernel_tuple(NamedTuple("Pair", [("a", np.ndarray), ("b", np.ndarray)]))
    a, b = np.zeros(3), np.ones(3)
    t1 = Pair(a, b)._numba_type_
    assert Pair(a, b)._numba_type_ is t1
    f = Pair(np.zeros(3, dtype=np.int32), b)._numba_type_
    assert f != t1 and f.types[0] == types.Array(types.int32, 1, "C")
    s = Pair(np.zeros((3, 2))[:, 0], b)._numba_type_
    assert s.types[0].layout == "A"
    for _ in range(3 * kt.RECENT):  # fresh arrays each time: typed right, bounded cache
        x = np.zeros(4, dtype=np.float32)
        assert Pair(x, b)._numba_type_.types[0].dtype == types.float32
    gc.collect()
    assert _weighted_pair(Pair(a, b)) == 3.0


@njit
def _weighted_pair(t):
    return np.sum(t.a) + np.sum(t.b)
