"""Array views that compiled code makes without reference counting.

A kernel takes its state, inputs and parameters as views of the loop's
arrays (``z[6:18]``, ``theta[a:b]``), and reads its matrices as views of
its parameter vector. numba counts references to every view it makes:
two calls into its runtime per view, an atomic add each. A loop's
right-hand side makes some seventy of them per evaluation and they cost
more than its arithmetic. The generated functions therefore take
`borrowed` copies of their arguments: the same arrays without their
reference count, so that every view of them is free. The caller keeps
the arrays alive for the whole call, which is all a view needs.

`window` cuts a view whose length is what the caller says, not clipped
to the array's length at run time: with a literal length, numba unrolls
the loops over it, as over a hand-written kernel's literal indices.

In Python the functions are plain: `borrowed` returns its argument,
`window` slices and `rows` reshapes.
"""

from .jit import compiled_as

__all__ = ["borrowed", "window", "rows"]


def borrowed(array):
    """Return `array`; compiled, the same array without its reference count.

    Only for an array the caller keeps alive while the result is used
    (the arguments of a function, within its call).

    Parameters
    ----------
    array : ndarray

    Returns
    -------
    ndarray
        `array` (compiled: a copy of its header with no reference count,
        so views of it cost no calls into numba's runtime).
    """
    return array


def window(array, start, length):
    """Return the `length` entries of a vector from `start` (a view).

    ``array[start:start + length]``; compiled, the view's length is
    `length` itself, not clipped to the array's: a literal length stays
    a literal, so loops over the view unroll.

    Parameters
    ----------
    array : ndarray, 1-D
    start, length : int
        The caller guarantees ``start + length <= array.size`` (not
        checked when compiled).

    Returns
    -------
    ndarray
        The view.
    """
    return array[start:start + length]


def rows(flat, nrows, ncols):
    """Return the C-ordered (nrows x ncols) view of a contiguous vector.

    Parameters
    ----------
    flat : ndarray, 1-D
        At least ``nrows * ncols`` numbers (compiled, this is not
        checked: the layouts size every array).
    nrows, ncols : int

    Returns
    -------
    ndarray
        The (nrows, ncols) view of the first ``nrows * ncols`` numbers,
        made without numba's reshape call when compiled.
    """
    return flat[:nrows * ncols].reshape((nrows, ncols))


def _step(context, builder, arraytype, source):
    """The stride of a vector: a constant when it is C-contiguous."""
    from numba.core import cgutils, types

    if arraytype.layout == "C":
        return context.get_constant(
            types.intp, context.get_abi_sizeof(
                context.get_data_type(arraytype.dtype)))
    return cgutils.unpack_tuple(builder, source.strides, 1)[0]


@compiled_as(borrowed)
def _borrowed_compiled():
    from numba.core import cgutils, types
    from numba.extending import intrinsic

    @intrinsic
    def _strip(typingctx, array):
        if not isinstance(array, types.Array):
            return None

        def codegen(context, builder, sig, args):
            view = cgutils.create_struct_proxy(sig.args[0])(
                context, builder, value=args[0])
            for field in ("meminfo", "parent"):
                setattr(view, field, cgutils.get_null_value(
                    getattr(view, field).type))
            return view._getvalue()

        return array(array), codegen

    def impl(array):
        return _strip(array)
    return lambda array: impl


@compiled_as(window)
def _window_compiled():
    from numba.core import cgutils, types
    from numba.np.arrayobj import make_array, populate_array
    from numba.extending import intrinsic

    @intrinsic
    def _view(typingctx, array, start, length):
        if not (isinstance(array, types.Array) and array.ndim == 1):
            return None

        def codegen(context, builder, sig, args):
            source = make_array(sig.args[0])(context, builder, args[0])
            view = make_array(sig.return_type)(context, builder)
            begin = context.cast(builder, args[1], sig.args[1], types.intp)
            count = context.cast(builder, args[2], sig.args[2], types.intp)
            step = _step(context, builder, sig.args[0], source)
            data = cgutils.pointer_add(builder, source.data,
                                       builder.mul(begin, step))
            populate_array(view, data=data, shape=[count], strides=[step],
                           itemsize=source.itemsize, meminfo=source.meminfo,
                           parent=source.parent)
            context.nrt.incref(builder, sig.args[0], args[0])
            return view._getvalue()

        return array(array, start, length), codegen

    def impl(array, start, length):
        return _view(array, start, length)
    return lambda array, start, length: impl


@compiled_as(rows)
def _rows_compiled():
    from numba.core import types
    from numba.np.arrayobj import make_array, populate_array
    from numba.extending import intrinsic

    @intrinsic
    def _view(typingctx, flat, nrows, ncols):
        if not (isinstance(flat, types.Array) and flat.ndim == 1):
            return None
        result = types.Array(flat.dtype, 2,
                             "C" if flat.layout == "C" else "A")

        def codegen(context, builder, sig, args):
            source = make_array(sig.args[0])(context, builder, args[0])
            view = make_array(result)(context, builder)
            n = context.cast(builder, args[1], sig.args[1], types.intp)
            m = context.cast(builder, args[2], sig.args[2], types.intp)
            step = _step(context, builder, sig.args[0], source)
            populate_array(view, data=source.data, shape=[n, m],
                           strides=[builder.mul(m, step), step],
                           itemsize=source.itemsize, meminfo=source.meminfo,
                           parent=source.parent)
            context.nrt.incref(builder, sig.args[0], args[0])
            return view._getvalue()

        return result(flat, nrows, ncols), codegen

    def impl(flat, nrows, ncols):
        return _view(flat, nrows, ncols)
    return lambda flat, nrows, ncols: impl
