"""What a block declares about itself survives copies of the block.

The facts are declared when the block is built (``info=`` of
`kernel_system`), not set as attributes afterwards, and
`mrac_control.block_info` reads them from the block, its copies and the
loops it is part of. The values are checked against what was given
(B, the sample time) or worked out by hand (k_g, the predictor bound).
"""

import copy

import control as ct
import numpy as np
import pytest
import scipy.linalg

import mrac_control as mc
from mrac_control.kernel import with_param_prefix

B = np.array([[0.0], [1.0]])
P = np.eye(2)
AM = np.array([[0.0, 1.0], [-4.0, -4.0]])


def cl_law(**kwargs):
    return mc.adaptive_law(B, P, concurrent_learning=mc.concurrent_learning(
        3, A=np.zeros((2, 2))), **kwargs)


def copies(block):
    """The block, its copies and a loop that holds it."""
    plant = ct.ss(np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), 0,
                  inputs="u", outputs="y", name="other", dt=block.dt)
    return [block, copy.copy(block), copy.deepcopy(block),
            block.copy(name="renamed"),
            ct.interconnect([block, plant], inplist=[block.input_labels[0]],
                            outlist=[block.output_labels[0]],
                            check_unused=False)]


def test_concurrent_learning_law_declares_its_settings_and_b():
    law = cl_law()
    for each in copies(law) + [with_param_prefix(law, "inner_")]:
        info = mc.block_info(each)
        assert info["concurrent_learning"].size == 3
        np.testing.assert_array_equal(info["input_matrix"], B)
    # without concurrent learning, the law declares its gain matrices only
    assert mc.block_info(mc.adaptive_law(B, P)) == {
        "gain_matrices": (("K1", 1, 2), ("K2", 1, 2))}


def test_sampled_law_declares_its_sampling_and_keeps_the_laws_info():
    law = cl_law(dt=0.05, discretization="trapezoidal")
    for each in copies(law):
        info = mc.block_info(each)
        assert info["sampling"] == {"dt": 0.05, "rule": "trapezoidal"}
        np.testing.assert_array_equal(info["input_matrix"], B)


def test_l1_law_declares_its_reference_gain_and_predictor_bound():
    Bl = np.array([[0.0], [1.0]])
    law = mc.l1_adaptive_law(AM, Bl, gamma=400.0, bound=2.0)
    # k_g = -(C Am^-1 B)^-1 with C = [1, 0]: Am^-1 B = [-1/4, 0]', k_g = 4
    # the bound: sqrt(4 m b^2 / (Gamma lambda_min(P))), Am'P + P Am = -I
    Pl = scipy.linalg.solve_continuous_lyapunov(AM.T, -np.eye(2))
    bound = np.sqrt(4 * 1 * 2.0 ** 2 / (400.0 * np.linalg.eigvalsh(Pl)[0]))
    for each in copies(law):
        info = mc.block_info(each)
        np.testing.assert_allclose(info["reference_gain"], [[4.0]])
        assert info["predictor_bound"] == pytest.approx(bound)


def test_the_facts_are_not_attributes_of_the_blocks():
    blocks = (cl_law(), cl_law(dt=0.1), mc.l1_adaptive_law(AM, B))
    for block in blocks:
        for name in ("concurrent_learning", "input_matrix", "sampling",
                     "predictor_bound", "reference_gain"):
            assert not hasattr(block, name)


def test_block_info_refuses_a_non_system():
    with pytest.raises(TypeError, match="^sys: expected a control IO"):
        mc.block_info("mrac")
