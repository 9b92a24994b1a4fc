"""Kernels specialised on the structure of their parameter vectors.

A kernel reads its sizes, codes and flags through its layout's
``static(theta, slot)`` (`mrac_control.kernel.Layout`). Compiled with
those read from theta, its loops have run-time bounds that numba cannot
unroll. `specialise` returns the same function -- the same code object,
so the same equations -- with ``static`` bound to the literal values of
one structure, and so are the package functions it calls that read the
same layouts; numba then compiles constants where there were reads.
"""

import types

from ..kernel.jit import NUMBA, jitable

__all__ = ["specialise", "structure_tables"]

_PACKAGE = __name__.split(".")[0]


def structure_tables(layout, theta):
    """Return ``{layout name: {slot: value}}`` of a packed vector.

    Nested layouts contribute their own tables. Only sizes, codes and
    flags are included (declared ``static``).
    """
    tables = {}
    table = {}
    for slot, field in enumerate(layout.fields):
        if field.kind in ("size", "code", "flag") and getattr(
                field, "static", True):
            table[slot] = int(theta[slot])
        elif field.kind == "nested":
            inner = structure_tables(field.layout, theta[int(theta[slot]):])
            for name, values in inner.items():
                if tables.get(name, values) != values:
                    return None     # one layout, two structures: no tables
                tables[name] = values
    if tables.get(layout.name, table) != table:
        return None
    tables[layout.name] = table
    return tables


def _constant_reader(table):
    """A ``static(theta, slot)`` returning the literal values of `table`.

    One lookup in a tuple of literals (-1 where theta is read): an
    ``if`` per slot, inlined at each of a kernel's reads, made numba's
    compile of a specialised loop take twice as long.
    """
    values = tuple(table.get(slot, -1)
                   for slot in range(max(table, default=-1) + 1))
    count = len(values)

    def static(theta, slot):
        if slot < count:
            value = values[slot]
            if value >= 0:
                return value
        return int(theta[slot])
    return jitable(inline=True)(static)


def _readers(tables):
    return {name: _constant_reader(table) for name, table in tables.items()}


def specialise(func, tables, _memo=None):
    """Return `func` with its layouts' structure as literals.

    Parameters
    ----------
    func : function
        A kernel function (``update`` or ``output``) of the package or
        any module-level function that calls one.
    tables : dict
        ``{layout name: {slot: value}}`` (`structure_tables`).

    Returns
    -------
    function
        `func` itself when nothing it calls reads those layouts, else a
        copy with the same code and specialised globals, registered with
        numba like the original.
    """
    memo = {"readers": _readers(tables)} if _memo is None else _memo
    readers = memo["readers"]
    if id(func) in memo:
        return memo[id(func)]
    memo[id(func)] = func                 # recursion guard
    code = getattr(func, "__code__", None)
    if code is None or not readers:
        return func
    scope = dict(func.__globals__)
    changed = False
    for name in code.co_names:
        value = scope.get(name)
        layout = getattr(value, "layout_name", None)
        if layout in readers:
            scope[name] = readers[layout]
            changed = True
        elif (isinstance(value, types.FunctionType)
              and getattr(value, "__module__", "").startswith(_PACKAGE)):
            new = specialise(value, tables, memo)
            if new is not value:
                scope[name] = new
                changed = True
    if not changed:
        return func
    copy = types.FunctionType(code, scope, func.__name__, func.__defaults__,
                              func.__closure__)
    copy.__qualname__ = func.__qualname__
    copy.__module__ = func.__module__
    copy.__doc__ = func.__doc__
    if NUMBA:
        jitable(copy, inline=getattr(func, "_jit_inline", False))
    memo[id(func)] = copy
    return copy
