"""Concurrent learning's settings and history stack, by hand."""

import numpy as np
import pytest

from mrac_control.blocks.concurrent import (HistoryStack, check_concurrent,
                                            concurrent_learning)


def test_documented_defaults():
    spec = concurrent_learning(A=np.eye(2))
    assert (spec.size, spec.sample_time, spec.gain, spec.threshold) == (
        20, 0.1, 1.0, 0.01)
    assert spec.Am is None and spec.Bm is None


def test_check_concurrent_checks_the_model_that_was_given():
    check_concurrent(concurrent_learning(A=np.eye(2)), 2, 1)
    with pytest.raises(ValueError, match="^A: expected shape 3x3"):
        check_concurrent(concurrent_learning(A=np.eye(2)), 3, 1)
    spec = concurrent_learning(Am=-np.eye(2), Bm=np.ones((2, 1)))
    check_concurrent(spec, 2, 1)
    with pytest.raises(ValueError, match="^Am: expected shape 3x3"):
        check_concurrent(spec, 3, 1)
    with pytest.raises(ValueError, match="^Bm: expected shape 2x2"):
        check_concurrent(spec, 2, 2)
    with pytest.raises(TypeError, match="^concurrent_learning: expected"):
        check_concurrent({"size": 3}, 2, 1)
    with pytest.raises(ValueError, match="^A, Am, Bm: give A"):
        concurrent_learning(A=np.eye(2), Am=-np.eye(2))
    with pytest.raises(ValueError, match="^A, Am, Bm: give the nominal A"):
        concurrent_learning(Am=-np.eye(2))


def test_stack_novelty_threshold_and_replacement():
    stack = HistoryStack(2, 2, 1, threshold=0.5)
    assert not stack.add([0.0, 0.0], [1.0])              # zero regressor
    assert stack.add([1.0, 0.0], [1.0])
    # |dphi|^2 / |phi| = 0.25 / 1.118 < 0.5: not novel
    assert not stack.add([1.0, 0.5], [2.0])
    # exactly on the threshold: |[-1, 1]|^2 / |[0, 1]| = 2 -- accepted
    stack = HistoryStack(3, 2, 1, threshold=2.0)
    assert stack.add([1.0, 0.0], [1.0]) and stack.add([0.0, 1.0], [2.0])
    assert not stack.add([0.0, 1.9], [2.0])     # 0.81 / 1.9 < 2
    stack = HistoryStack(2, 2, 1)
    assert stack.add([1.0, 0.0], [1.0]) and stack.add([1.0, 0.1], [2.0])
    # full: [0, 1] replaces the row whose removal leaves the larger
    # smallest singular value (the second, nearly parallel to the first)
    assert stack.add([0.0, 1.0], [3.0])
    np.testing.assert_array_equal(stack.Phi, [[1.0, 0.0], [0.0, 1.0]])
    np.testing.assert_array_equal(stack.D, [[1.0], [3.0]])
    # nothing beats the identity's smallest singular value 1
    assert not stack.add([1.0, 1.0], [4.0])
    Phi, D = stack.as_param()
    Phi[0, 0] = 9.0
    assert stack.Phi[0, 0] == 1.0
