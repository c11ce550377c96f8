"""Named tuples handed to compiled kernels, typed at call time without Numba's fault.

Numba looks a call's compiled overload up by a *fingerprint* of each argument's type,
computed in C (``compute_fingerprint`` in ``numba/_typeof.c``) and cached against the
type. The fingerprint is written into a 40-byte buffer inside the writer; Numba 0.56
(Debian 12's) moves it to the heap when it grows past that without copying what was
written (``string_writer_ensure`` mallocs the new buffer and never copies the static
one). A named tuple's fingerprint spells its class name, its field names and eight bytes
per array, so every kernel argument of more than a few arrays gets a fingerprint whose
first 40 bytes are whatever the allocator left there. In a coupled run, whose many
small NumPy temporaries keep the heap moving, most calls then

- miss the cache and run Numba's pure-Python ``typeof`` over every field (15-30 us per
  tuple, about 0.3 ms per SPH step of the coupled Kelvin-Helmholtz run at L/120), and
- store the garbage key for ever (about 200 bytes per call: 4 kB per coupled SPH step).

:func:`kernel_tuple` makes a named tuple class take Numba's other path: a value Numba
has no fingerprint for is typed by its ``_numba_type_`` attribute, uncached. Its instances
lose ``_asdict`` (the C fingerprint's test for a named tuple, made on the value; the
class keeps it, as Numba's typing of the class needs; nothing in the package calls it)
and the class gains

- ``_numba_type_``: the Numba type of the value, from a per-class dictionary keyed on
  what decides it (each array field's dtype, dimension, layout, writeability and
  alignment; each other field's Python type; nested tuples field by field), made on a
  key's first use with Numba's own ``typeof`` of the fields; and
- a ``typeof`` registration returning the same, for the Python-side ``typeof`` Numba
  uses when it compiles.

A tuple whose fields are the very objects of one of the class's :data:`RECENT` latest
distinct field sets takes that set's type without looking at the fields (their ``id``
is the key; the entry holds the fields, so no id is reused while it is there). The
particle arrays, the neighbour list's and the VoF mesh's are the same objects from one
reallocation to the next, so most calls of a step are this lookup (1.5 us against
6.7 us for the particle arrays' tuple, measured; on the coupled Kelvin–Helmholtz
benchmark at L/120 the difference is within the run-to-run noise). The package never
changes an array's
flags, shape or dtype in place, which is what would make an identical object change
type.

The type is what Numba gives a named tuple of those fields (``NamedUniTuple`` when
all fields share one type, else ``NamedTuple``), so compiled signatures and the disk
cache are unchanged. ``tests/test_kernel_tuple.py`` shows the fault, that a kernel
tuple has no fingerprint (so nothing of it enters Numba's cache) and that calls with one
never reach the Python ``typeof``.
"""

from __future__ import annotations

from typing import Any, TypeVar

import numpy as np
from numba.core import types
from numba.core.typing.typeof import Purpose, typeof, typeof_impl

T = TypeVar("T", bound=type)

#: per class, how many of the latest distinct field sets keep their type by identity
RECENT = 16


def _key(v: Any) -> Any:
    """What decides the Numba type of field value ``v``."""
    if isinstance(v, np.ndarray):
        f = v.flags
        return (v.dtype, v.ndim, f.c_contiguous, f.f_contiguous, f.writeable, f.aligned)
    if isinstance(v, tuple):
        return (type(v), *map(_key, v))
    return type(v)


def _named_type(cls: type, fields: tuple) -> types.Type:
    """The Numba type of an instance of named tuple ``cls`` holding ``fields``, as Numba
    makes it (``types.BaseTuple.from_types`` for a class with ``_asdict``)."""
    tys = tuple(types.unliteral(typeof(v, Purpose.argument)) for v in fields)
    if tys and all(t == tys[0] for t in tys):
        return types.NamedUniTuple(tys[0], len(tys), cls)
    return types.NamedTuple(tys, cls)


class _ClassOnly:
    """A class attribute an instance does not have: ``hasattr(instance, name)`` is
    False (the C fingerprint's test) and ``hasattr(cls, name)`` True (Numba's typing
    of the class, which a parallel kernel needs to rebuild the tuple)."""

    def __init__(self, value: Any) -> None:
        self.value = value

    def __get__(self, obj: Any, owner: type) -> Any:
        if obj is not None:
            raise AttributeError(f"{owner.__name__} is a kernel tuple: its fields are "
                                 "t._fields")
        return self.value


def kernel_tuple(cls: T) -> T:
    """Class decorator: ``cls`` (a ``typing.NamedTuple``) is typed for Numba by its
    ``_numba_type_`` (module docstring). Returns ``cls``."""
    if not (issubclass(cls, tuple) and hasattr(cls, "_fields")):
        raise TypeError(f"kernel_tuple: {cls.__name__} is not a named tuple class")
    known: dict[Any, types.Type] = {}
    recent: dict[tuple, tuple[tuple, types.Type]] = {}

    def numba_type(self: Any) -> types.Type:
        ids = tuple(map(id, self))
        hit = recent.get(ids)
        if hit is not None:
            return hit[1]
        key = tuple(map(_key, self))
        t = known.get(key)
        if t is None:
            t = known[key] = _named_type(cls, tuple(self))
        if len(recent) >= RECENT:
            del recent[next(iter(recent))]
        recent[ids] = (tuple(self), t)
        return t

    cls._asdict = _ClassOnly(cls._asdict)
    cls._numba_type_ = property(numba_type)
    typeof_impl.register(cls)(lambda val, c: val._numba_type_)
    return cls
