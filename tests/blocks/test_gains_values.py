"""Gain trajectories read from state labels of a hand-made response."""

import control as ct
import numpy as np
import pytest

from mrac_control import gain_trajectories


def _response(labels):
    t = np.linspace(0.0, 1.0, 4)
    states = np.outer(np.arange(1.0, len(labels) + 1), 1 + t)
    return ct.TimeResponseData(t, np.zeros((1, t.size)), states,
                               np.zeros((1, t.size)), state_labels=labels,
                               issiso=False), states


def test_shapes_and_entries_by_label():
    labels = ([f"mrac_K1[{j},{i}]" for j in range(2) for i in range(3)]
              + [f"mrac_K2[{j},{k}]" for j in range(2) for k in range(4)]
              + ["x[0]"])
    resp, states = _response(labels)
    K1, K2 = gain_trajectories(resp)
    assert K1.shape == (2, 3, 4) and K2.shape == (2, 4, 4)
    np.testing.assert_array_equal(K1[1, 2], states[labels.index("mrac_K1[1,2]")])
    np.testing.assert_array_equal(K2[0, 3], states[labels.index("mrac_K2[0,3]")])


def test_several_laws_need_a_name():
    labels = ["a_K1[0,0]", "a_K2[0,0]", "b_K1[0,0]", "b_K2[0,0]"]
    resp, states = _response(labels)
    with pytest.raises(ValueError, match="^law: the response has gains of "
                       "several blocks"):
        gain_trajectories(resp)
    K1, _ = gain_trajectories(resp, "b")
    np.testing.assert_array_equal(K1[0, 0], states[2])
    with pytest.raises(ValueError, match="^law: no gains of a block named 'c'"):
        gain_trajectories(resp, "c")
    with pytest.raises(ValueError, match="^response: has no gain states"):
        gain_trajectories(_response(["x[0]"])[0])
