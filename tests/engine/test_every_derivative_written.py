"""Every block equation writes every entry of its derivative and outputs.

The compiled integrator hands the generated right-hand side buffers made
with ``np.empty``: an entry a kernel forgets to write, or reads before it
writes (``0 * dx[i]`` is NaN when the buffer holds NaN), carries whatever
the memory held. Filling the buffers with NaN makes such an entry show,
on the generated Python module, which calls the same kernel functions
the compiled one does.
"""

import numpy as np
import pytest

from mrac_control import twr
from mrac_control.engine.codegen import LoopCode

LIMITS = twr.CommandLimits(speed=3.0, turn_rate=2.0)
ROBOT = twr.RobotOptions(slip=(1.0, 0.4), time_constant=0.1,
                         max_wheel_speed=40.0)
INNER_LOOPS = [None, "pi", "adaptive",
               twr.InnerLoop("adaptive", {"drive": "servo"}),
               twr.InnerLoop("adaptive", {"harmonics": 1,
                                          "rate_feature": True})]
CONTROLLERS = sorted(set(twr.CONTROLLERS) - {"mrac_saturation"})


def _unwritten(loop, x0):
    code = LoopCode(loop)
    module = code.module(False)
    theta = code.theta(None, 5.0)
    uin = np.zeros(max(loop.ninputs, 1))
    dz = np.full(loop.nstates, np.nan)
    y = np.full(loop.noutputs, np.nan)
    module.rhs(0.3, np.asarray(x0, float), uin, theta, dz,
               np.zeros(module.NSIG))
    module.out_fn(0.3, np.asarray(x0, float), uin, theta, y,
                  np.zeros(module.NSIG))
    return ([loop.state_labels[i] for i in np.flatnonzero(~np.isfinite(dz))]
            + [loop.output_labels[i] for i in np.flatnonzero(~np.isfinite(y))])


@pytest.mark.parametrize("inner_loop", INNER_LOOPS, ids=str)
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_every_state_derivative_and_output_is_written(controller, inner_loop):
    scenario = twr.paper_scenario().replace(horizon=5.0, robot=ROBOT,
                                            limits=LIMITS,
                                            inner_loop=inner_loop)
    loop, x0 = twr.build_loop(scenario, controller)
    assert _unwritten(loop, x0) == []


def test_mrac_saturation_writes_every_entry():
    robot = twr.RobotOptions(max_wheel_speed=10.0, time_constant=0.1)
    loop, x0 = twr.build_loop(twr.paper_scenario().replace(robot=robot),
                              "mrac_saturation")
    assert _unwritten(loop, x0) == []


def _skip_update(t, x, u, theta, dx):
    dx[0] = -x[0]            # planted: dx[1] is never written


def _skip_output(t, x, u, theta, y):
    y[0] = x[0]


def test_the_probe_sees_an_unwritten_derivative():
    import control as ct

    from mrac_control.kernel import Kernel, kernel_system

    kernel = Kernel(_skip_update, _skip_output,
                    lambda params, horizon: np.zeros(0), feedthrough=False)
    block = kernel_system(kernel, {}, inputs=["u"], outputs=["y"],
                          states=["a", "b"], name="skip")
    gain = ct.ss([], [], [], [[1.0]], inputs="y", outputs="v", name="gain")
    loop = ct.interconnect([block, gain], inputs="u", outputs="v")
    assert _unwritten(loop, [1.0, 1.0]) == ["skip_b"]
