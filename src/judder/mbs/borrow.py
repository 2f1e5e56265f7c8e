"""Arrays in compiled code without reference counts or heap allocations (issue 15).

Numba counts references to every array it was given from Python: each view, slice, tuple field or
row taken of it increments and decrements an atomic counter in the array's memory record. And a
kernel's ``np.empty(3)`` scratch vector is a heap allocation with its own record, counted the same
way. On the car both together were about a third of the right-hand side's time (perf, a loop of
right-hand sides: NRT_incref and NRT_decref 22 % of the samples, the allocations 8 %).

- ``borrowed(x)``: the same arrays (an array, or a tuple or NamedTuple of them, nested) with a null
  memory record, which Numba never counts (its NRT_incref returns at once on null). The
  integrator takes its arguments through it once at entry, so everything derived from them is
  free. Safe while the owners outlive the views: the calling Python frame holds the arguments for
  the whole call, and nothing borrowed is returned or stored.
- ``scratch(n)``: a float64 vector of the literal length ``n`` on the calling function's stack
  (uninitialised, as ``np.empty``), for a kernel's small work vectors. It lives until that
  function returns, so it must not be returned or stored; and each call site has one buffer for
  the whole call, so a ``scratch`` inside a loop hands out the same memory at every pass.

Both are Numba intrinsics, built when Numba activates (``judder.jit.built``): importing this module
imports no Numba.
"""

from __future__ import annotations

from judder.jit import built


def _make_borrowed():
    from numba.core import cgutils, types
    from numba.extending import intrinsic

    def strip(context, builder, ty, val):
        if isinstance(ty, types.Array):
            ary = context.make_array(ty)(context, builder, value=val)
            ary.meminfo = cgutils.get_null_value(ary.meminfo.type)
            ary.parent = cgutils.get_null_value(ary.parent.type)
            return ary._getvalue()
        if isinstance(ty, types.BaseTuple):
            vals = [strip(context, builder, t, builder.extract_value(val, i)) for i, t in enumerate(ty.types)]
            return context.make_tuple(builder, ty, vals)
        return val

    @intrinsic
    def borrowed(typingctx, x):
        def codegen(context, builder, sig, args):
            return strip(context, builder, sig.args[0], args[0])
        return x(x), codegen
    return borrowed


def _make_scratch():
    from numba.core import cgutils, types
    from numba.extending import intrinsic
    from numba.np.arrayobj import populate_array

    vec = types.Array(types.float64, 1, "C")

    @intrinsic(prefer_literal=True)
    def scratch(typingctx, n):
        if not isinstance(n, types.IntegerLiteral) or n.literal_value < 1:
            return None

        def codegen(context, builder, sig, args):
            size = n.literal_value
            dbl = context.get_value_type(types.float64)
            ptr = cgutils.alloca_once(builder, dbl, size=size)     # in the entry block: once a call
            ary = context.make_array(vec)(context, builder)
            item = context.get_constant(types.intp, context.get_abi_sizeof(dbl))
            populate_array(ary, data=ptr, shape=cgutils.pack_array(builder, [context.get_constant(types.intp, size)]),
                           strides=cgutils.pack_array(builder, [item]), itemsize=item, meminfo=None)
            return ary._getvalue()
        return vec(n), codegen
    return scratch


borrowed = built(_make_borrowed)
scratch = built(_make_scratch)
