"""A user's kernel, not marked jitable, on every engine (issue 30, item 4).

The block is x' = -a x, y = x, x(0) = 1: y(1) = exp(-a) by hand.
"""

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control.kernel import Kernel, kernel_system

pytest.importorskip("numba")


def _pack(params, horizon):
    return np.array([params["a"]])


def plain_update(t, x, u, theta, dx):
    dx[0] = -theta[0] * x[0]


def plain_output(t, x, u, theta, y):
    y[0] = x[0]


def untyped_rate(x, a):
    return -a * x


def helped_update(t, x, u, theta, dx):
    dx[0] = untyped_rate(x[0], theta[0])


def _loop(update, name):
    block = kernel_system(Kernel(update, plain_output, _pack), {"a": 2.0},
                          inputs=[], outputs=["y"], states=["x"],
                          name=f"{name}_block", initial_state=[1.0])
    return ct.interconnect([block], inputs=[], outputs=["y"], name=name)


@pytest.mark.parametrize("engine", ["python", "generated", "compiled"])
def test_an_unmarked_kernel_runs_on_every_engine(engine):
    run = mc.simulate(_loop(plain_update, "user_decay"),
                      np.linspace(0.0, 1.0, 11), engine=engine,
                      rtol=1e-10, atol=1e-12)
    assert np.ravel(run.outputs)[-1] == pytest.approx(np.exp(-2.0),
                                                      rel=1e-8)


def test_an_untyped_helper_is_refused_by_name():
    loop = _loop(helped_update, "user_helped")
    # python-control and the generated engine call it as Python
    run = mc.simulate(loop, np.linspace(0.0, 1.0, 11), engine="generated")
    assert np.ravel(run.outputs)[-1] == pytest.approx(np.exp(-2.0), rel=1e-5)
    with pytest.raises(TypeError, match=r"^engine: the loop 'user_helped' "
                       r"does not compile with numba \(it calls "
                       r"'untyped_rate'.*kernel\.jit\.jitable"):
        mc.simulate(loop, np.linspace(0.0, 1.0, 11), engine="compiled")
