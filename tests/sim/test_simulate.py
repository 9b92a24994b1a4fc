"""The initial state `simulate` starts from, case by case."""

import control as ct
import numpy as np
import pytest

from mrac_control.sim.inputs import as_initial_state


def _initial_state(sys, initial_state):
    return as_initial_state(initial_state, sys)


def test_initial_state_given_dict_or_blocks_own():
    plant = ct.ss(-1.0, 1.0, 1.0, 0.0, inputs="u", outputs="y", name="p")
    given = np.array([0.7])
    np.testing.assert_array_equal(_initial_state(plant, given), given)
    with pytest.raises(TypeError, match="^initial_state: a dict of block "
                       "names needs an interconnected system"):
        _initial_state(plant, {"p": [1.0]})
    loop = ct.interconnect([plant], inputs=["u"], outputs=["y"])
    np.testing.assert_array_equal(_initial_state(loop, None), [0.0])
    np.testing.assert_array_equal(_initial_state(loop, {"p": [2.5]}), [2.5])
