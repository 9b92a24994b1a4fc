"""Check that a kernel block's equations compile with numba."""

import numpy as np
from mrac_control.kernel.jit import njit

from mrac_control.kernel.kernel import kernel_of


def assert_compiled_matches(block, x, u, rtol=1e-12):
    """Compile the block's kernel; compare with the block at (x, u)."""
    kernel = kernel_of(block)
    theta = kernel.pack(block.params, 1.0)
    output = njit(kernel.output)
    update = None if kernel.update is None else njit(kernel.update)
    ny = block.noutputs

    @njit
    def run_output(x, u, theta):
        y = np.zeros(ny)
        output(0.0, x, u, theta, y)
        return y

    x, u = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
    np.testing.assert_allclose(run_output(x, u, theta), block.output(0, x, u),
                               rtol=rtol, atol=1e-14)
    if update is not None:
        @njit
        def run_update(x, u, theta):
            dx = np.zeros(x.size)
            update(0.0, x, u, theta, dx)
            return dx

        np.testing.assert_allclose(run_update(x, u, theta),
                                   block.dynamics(0, x, u), rtol=rtol,
                                   atol=1e-14)


def assert_step_matches(module, theta, loop, t, z, u):
    """The generated rhs and outputs equal the loop's own at (t, z, u)."""
    dz, y = np.zeros(loop.nstates), np.zeros(loop.noutputs)
    sig = np.zeros(module.NSIG)
    module.rhs(t, z, u, theta, dz, sig)
    module.out_fn(t, z, u, theta, y, sig)
    np.testing.assert_allclose(dz, loop._rhs(t, z, u), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(y, loop._out(t, z, u), rtol=1e-12, atol=1e-12)
