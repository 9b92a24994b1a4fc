"""Parameter vectors declared as named, typed slices.

A kernel reads its parameters from one flat float vector theta, so that
compiled code can take them as one array. `Layout` declares that vector:
its sizes, codes, flags and real numbers (one number each, in a header
at fixed places) and its arrays (each in the body, with its start in the
header), and packs it from named values,

>>> from mrac_control.kernel import layout as lay
>>> GAIN = lay.Layout("gain", lay.size("m"), lay.size("n"),
...                   lay.array("K", "m", "n"))
>>> theta = GAIN.pack(K=[[1.0, 2.0, 3.0]])
>>> GAIN.unpack(theta)["n"], GAIN.slots.K
(3, 2)

A kernel reads a value by its slot, a compile-time constant: its
structure (sizes, codes, flags) as ``n = GAIN.static(theta,
GAIN.slots.n)``, so that a compiled loop can be specialised on it
(`mrac_control.engine.specialise`), real numbers as
``theta[GAIN.slots.k]``, arrays as ``K = matrix(theta, GAIN.slots.K,
m, n)`` and a nested vector as ``inner(theta, slot)``. Sizes not given
to `Layout.pack` are read off the arrays' shapes; a field may check its
value (``real("k", check=as_positive_scalar)``); a value of the wrong
shape, an unknown code or an unknown name is refused with the field's
name. Codes and flags are stored as floats
(the vector is one float array) but given and unpacked as names and
bools.
"""

from collections import namedtuple

import numpy as np

from .jit import jitable
from .views import rows as as_rows, window

__all__ = ["Layout", "size", "code", "flag", "real", "array", "scratch",
           "nested", "vector", "matrix", "inner", "NO_PARAMETERS"]


class _Field:
    """One declared entry of a layout."""

    scalar = True

    def __init__(self, name, default=None, check=None):
        if not isinstance(name, str) or not name.isidentifier():
            raise ValueError(f"name: expected an identifier, got {name!r}")
        if check is not None and not callable(check):
            raise TypeError(f"check: expected a callable or None, got "
                            f"{type(check).__name__}")
        self.name, self.default, self.check = name, default, check

    def encode(self, value):
        return float(value)

    def decode(self, number):
        return float(number)


class _Size(_Field):
    kind = "size"

    def encode(self, value):
        if isinstance(value, bool) or int(value) != value or value < 0:
            raise ValueError(f"{self.name}: expected a size (int >= 0), got "
                             f"{value!r}")
        return float(int(value))

    def decode(self, number):
        return int(number)


class _Code(_Field):
    kind = "code"

    def __init__(self, name, codes, default=None):
        super().__init__(name, default)
        self.codes = dict(codes)
        self.names = {number: key for key, number in self.codes.items()}

    def encode(self, value):
        if isinstance(value, str):
            if value not in self.codes:
                raise ValueError(f"{self.name}: expected one of "
                                 f"{sorted(self.codes)}, got {value!r}")
            return float(self.codes[value])
        if value not in self.names:
            raise ValueError(f"{self.name}: expected a code of "
                             f"{self.codes}, got {value!r}")
        return float(value)

    def decode(self, number):
        return self.names[int(number)]


class _Flag(_Field):
    kind = "flag"

    def encode(self, value):
        return 1.0 if value else 0.0

    def decode(self, number):
        return bool(number)


class _Real(_Field):
    kind = "real"


class _Array(_Field):
    kind = "array"
    scalar = False

    def __init__(self, name, shape, default=None, check=None):
        super().__init__(name, default, check)
        self.shape = tuple(shape)

    def dims(self, sizes):
        return tuple(int(eval(dim, {}, dict(sizes)))  # noqa: S307 - declared
                     if isinstance(dim, str) else int(dim)
                     for dim in self.shape)

    def encode_array(self, value, sizes):
        dims = self.dims(sizes)
        arr = np.asarray(value, dtype=float)
        if arr.size == int(np.prod(dims)) and arr.ndim <= 1 < len(dims):
            arr = arr.reshape(dims)   # a flat vector of the right length
        if arr.shape != dims and not (arr.size == 0 == np.prod(dims)):
            raise ValueError(f"{self.name}: expected shape {dims}, got "
                             f"{arr.shape}")
        return np.ravel(arr)


class _Scratch(_Array):
    kind = "scratch"

    def __init__(self, name, length):
        super().__init__(name, (length,), default=0.0)

    def encode_array(self, value, sizes):
        return np.zeros(self.dims(sizes))


class _Nested(_Array):
    kind = "nested"

    def __init__(self, name, layout):
        super().__init__(name, ())
        self.layout = layout

    def encode_array(self, value, sizes):
        if isinstance(value, dict):
            return self.layout.pack(value)
        theta = np.asarray(value, dtype=float)
        if theta.ndim != 1 or theta.size < len(self.layout.fields):
            raise ValueError(f"{self.name}: expected a {self.layout.name} "
                             f"parameter vector, got shape {theta.shape}")
        return theta


def size(name, default=None, *, static=True):
    """Declare a size (a non-negative int).

    A static size is part of the vector's structure (`Layout.structure`):
    a compiled loop may be specialised on it. A size that changes from
    run to run of one loop (the length of a data table) is declared
    ``static=False`` and read with ``int(theta[slot])``.
    """
    field = _Size(name, default)
    field.static = bool(static)
    return field


def code(name, codes, default=None):
    """Declare a code: one of `codes` (a name -> int mapping), by name."""
    return _Code(name, codes, default)


def flag(name, default=False):
    """Declare a bool flag (1.0 or 0.0 in theta)."""
    return _Flag(name, default)


def real(name, default=None, check=None):
    """Declare one real number.

    `check`, if given, is called as ``check(value, name)`` when the
    vector is packed and returns the value to store, or raises naming
    the field (e.g. ``as_positive_scalar``).
    """
    return _Real(name, default, check)


def array(name, *shape, default=None, check=None):
    """Declare an array; each dimension is an int, a size or an expression.

    An expression is a string over the layout's sizes (``"n + p + q"``).
    The array is stored row-major. `check` as for `real`.
    """
    return _Array(name, shape, default, check)


def scratch(name, length):
    """Declare a work area of `length` numbers the kernel overwrites.

    A compiled kernel writes its intermediate vectors there instead of
    allocating them at every call, so one parameter vector serves one
    evaluation at a time.
    """
    return _Scratch(name, length)


def nested(name, layout):
    """Declare the whole parameter vector of another `Layout`.

    Its slots are relative to its own start: pass ``inner(theta, slot)``
    (the vector from that start on) to the kernel that reads it.
    """
    return _Nested(name, layout)


class Layout:
    """The declared parameter vector of one kernel.

    Parameters
    ----------
    name : str
        What the vector parametrises (used in messages).
    *fields
        Made by `size`, `code`, `flag`, `real`, `array`, `scratch` and
        `nested`; names are unique.

    Attributes
    ----------
    slots : namedtuple
        The header index of each field: its value for a scalar, its start
        for an array.
    static : function
        ``static(theta, slot)`` returns a size, code or flag as an int.
        Kernels read their structure through it, so that a compiled loop
        can be specialised on it (`mrac_control.engine.specialise`
        replaces it by the structure's literal values).
    fields : tuple
        The declared fields, in order.
    """

    def __init__(self, name, *fields):
        names = [f.name for f in fields]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"fields: names {dup} are declared twice")
        self.name, self.fields = name, tuple(fields)
        self._check = {f.name: f.check for f in fields}
        self.slots = namedtuple(f"{name.title().replace('_', '')}Slots",
                                names)(*range(len(fields)))
        self.static = _static_reader(name)

    def __repr__(self):
        rows = ", ".join(
            f"{f.name}{list(f.shape) if isinstance(f, _Array) else ''}"
            f":{f.kind}" for f in self.fields)
        return f"Layout({self.name!r}: {rows})"

    def _sizes(self, values):
        sizes = {f.name: values[f.name] for f in self.fields
                 if f.kind == "size" and values.get(f.name) is not None}
        for f in self.fields:
            if f.kind != "array" or values.get(f.name) is None:
                continue
            shape = np.shape(values[f.name])
            if len(shape) != len(f.shape):
                continue
            for dim, length in zip(f.shape, shape):
                if isinstance(dim, str) and dim.isidentifier():
                    sizes.setdefault(dim, length)
        return sizes

    def pack(self, values=None, /, **kwargs):
        """Return theta for named values (a dict, keywords, or both).

        Sizes may be omitted where an array's shape gives them; a field
        with a default may be omitted.

        Parameters
        ----------
        values : dict, optional
            Field name -> value.
        **kwargs
            More field values (they override `values`).

        Returns
        -------
        ndarray
            1D float, C-contiguous.
        """
        values = {**(values or {}), **kwargs}
        known = {f.name for f in self.fields}
        unknown = sorted(set(values) - known)
        if unknown:
            also = f" (and {unknown[1:]})" if len(unknown) > 1 else ""
            raise TypeError(f"{unknown[0]}: unknown parameter of layout "
                            f"{self.name!r}{also}; its fields are "
                            f"{sorted(known)}")
        values = {name: value if value is None or self._check[name] is None
                  else self._check[name](value, name)
                  for name, value in values.items()}
        sizes = self._sizes(values)
        values = {f.name: sizes.get(f.name, values.get(f.name, f.default))
                  if f.kind == "size" else values.get(f.name, f.default)
                  for f in self.fields}
        missing = [f.name for f in self.fields if values[f.name] is None
                   and f.kind not in ("scratch", "nested")]
        if missing:
            raise TypeError(f"{self.name}: missing parameters {missing}")
        sizes = {f.name: int(values[f.name]) for f in self.fields
                 if f.kind == "size"}
        header = np.zeros(len(self.fields))
        body, at = [], len(self.fields)
        for k, f in enumerate(self.fields):
            if f.scalar:
                header[k] = f.encode(values[f.name])
                continue
            part = f.encode_array(values[f.name], sizes)
            header[k] = at
            body.append(part)
            at += part.size
        return np.ascontiguousarray(np.concatenate([header, *body]),
                                    dtype=float)

    def unpack(self, theta):
        """Return the named values of a vector `pack` made.

        Parameters
        ----------
        theta : array_like
            A vector of this layout.

        Returns
        -------
        dict
            Sizes as int, codes as names, flags as bool, arrays in their
            declared shapes (nested layouts as dicts); scratch areas are
            left out.
        """
        theta = np.asarray(theta, dtype=float)
        if theta.ndim != 1 or theta.size < len(self.fields):
            raise ValueError(f"theta: not a {self.name} parameter vector "
                             f"(shape {theta.shape})")
        out = {}
        for k, f in enumerate(self.fields):
            if f.scalar:
                out[f.name] = f.decode(theta[k])
        sizes = {f.name: out[f.name] for f in self.fields
                 if f.kind == "size"}
        for k, f in enumerate(self.fields):
            if f.kind == "array":
                start, dims = int(theta[k]), f.dims(sizes)
                out[f.name] = theta[start:start + int(np.prod(dims))] \
                    .reshape(dims).copy()
            elif f.kind == "nested":
                out[f.name] = f.layout.unpack(theta[int(theta[k]):])
        return out

    def structure(self, theta):
        """Return the sizes, codes and flags of `theta` (its structure).

        Two vectors with the same structure differ only in their real
        numbers and arrays, so one compiled loop serves both.

        Parameters
        ----------
        theta : array_like
            A vector of this layout.

        Returns
        -------
        tuple of (str, object)
            (name, value) of each static size, code and flag, in declared
            order (nested layouts as tuples of their own).
        """
        theta = np.asarray(theta, dtype=float)
        items = []
        for k, f in enumerate(self.fields):
            if f.kind in ("code", "flag") or (f.kind == "size"
                                              and getattr(f, "static", True)):
                items.append((f.name, f.decode(theta[k])))
            elif f.kind == "nested":
                items.append((f.name, f.layout.structure(
                    theta[int(theta[k]):])))
        return tuple(items)

    def packing(self, values):
        """Return ``pack(params, horizon)`` for a `Kernel`.

        Parameters
        ----------
        values : callable or None
            ``values(params, horizon)`` returns the named values from a
            block's python-control parameters; None takes each field
            from the parameter of the same name.

        Returns
        -------
        callable
            ``pack(params, horizon)``, with this layout as its ``layout``.
        """
        return _Packing(self, values)


class _Packing:
    """A kernel's ``pack(params, horizon)`` made from its `Layout`."""

    def __init__(self, layout, values):
        self.layout, self.values = layout, values

    def __call__(self, params, horizon):
        if self.values is None:
            # sizes come from the arrays' shapes, never from a parameter
            # of the same name that another block of the loop may have
            names = {f.name for f in self.layout.fields if f.kind != "size"}
            return self.layout.pack({k: v for k, v in params.items()
                                     if k in names})
        return self.layout.pack(self.values(params, horizon))


def _static_reader(name):
    """Return a new ``static(theta, slot)`` of the layout `name`.

    The reader carries the layout's name, so that the specialised
    engine recognises it among a kernel's globals.
    """
    def static(theta, slot):
        return int(theta[slot])
    static.layout_name = name
    return jitable(inline=True)(static)


@jitable(inline=True)
def vector(theta, slot, length):
    """Return the `length` numbers of the array at `slot` (a view)."""
    return window(theta, int(theta[slot]), length)


@jitable(inline=True)
def matrix(theta, slot, rows, cols):
    """Return the row-major (rows x cols) array at `slot` (a view)."""
    return as_rows(window(theta, int(theta[slot]), rows * cols), rows, cols)


@jitable(inline=True)
def inner(theta, slot):
    """Return the `nested` vector at `slot` (a view; its slots are its own)."""
    return theta[int(theta[slot]):]


#: The vector of a kernel without parameters (empty).
NO_PARAMETERS = Layout("no_parameters")
