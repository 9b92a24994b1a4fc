"""No block of a generated loop reads a signal before it is set.

The generated code evaluates a block's outputs that do not read its
input before the input is known (the "early" stage). A block that reads
its input there anyway, even to multiply it by zero, turns whatever the
signal buffer held into its output: NaN, when the buffer's memory was a
finished run's. That made a whole thread's chunk of runs "diverge" at
t = 0 in the parallel batch (found in the uncertainty study). Here the
buffer is filled with NaN before one evaluation of every loop.
"""

import warnings

import numpy as np
import pytest

from mrac_control import twr
from mrac_control.engine.codegen import LoopCode
from mrac_control.twr.simulate import (loop_blocks, loop_initial_state,
                                       loop_inputs)

ROBOTS = {"kinematic": None,
          "realistic": twr.RobotOptions(max_wheel_speed=100.0,
                                        time_constant=0.1, slip=0.8,
                                        noise_std=0.01, noise_seed=3),
          "dynamic pi": twr.DynamicRobot(),
          "dynamic mrac": twr.DynamicRobot(inner="mrac")}
CASES = [(c, r) for c in sorted(twr.CONTROLLERS) for r in ROBOTS
         if not (c == "mrac_saturation" and r != "realistic")]


@pytest.mark.parametrize("controller, robot", CASES)
def test_an_evaluation_reads_no_unset_signal(controller, robot):
    sc = twr.paper_scenario().replace(robot=ROBOTS[robot]).check()
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "Unused output", UserWarning)
        loop, blocks = loop_blocks(sc, controller)
    code = LoopCode(loop)
    module = code.module(False)
    theta = code.theta({}, 30.0)
    z = loop_initial_state(loop, sc, blocks)
    u = loop_inputs(sc, loop, np.zeros(1))[:, 0]
    dz, y = np.zeros(loop.nstates), np.zeros(loop.noutputs)
    module.rhs(0.0, z, u, theta, dz, np.full(module.NSIG, np.nan))
    module.out_fn(0.0, z, u, theta, y, np.full(module.NSIG, np.nan))
    assert np.all(np.isfinite(dz)), [loop.state_labels[i]
                                     for i in np.flatnonzero(~np.isfinite(dz))]
    assert np.all(np.isfinite(y))
