"""The readers of the gains read the law's declaration, not state names.

A law whose gain states have other names than ``K1[j,i]``/``K2[j,k]``
is read correctly by `gain_trajectories`, `tracking_summary` and
`BatchResponse.final_gains`; a state named like a gain that no block
declares as one is not taken for a gain.
"""

import warnings

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.blocks.gains import gain_blocks
from mrac_control.kernel import Kernel, kernel_system
from mrac_control.twr.control.mrac import twr_adaptive_law
from mrac_control.twr.metrics import tracking_summary
from mrac_control import gain_trajectories

B = np.array([[0.0], [1.0]])
P = np.array([[2.0, 0.5], [0.5, 1.0]])
THETA = ["a", "b", "c"]          # K1 (1 x 2) then K2 (1 x 1), other names


def _decoy():
    """A block whose one state is named like a gain but is not one: x' = 1."""
    return ct.nlsys(lambda t, x, u, params: np.ones(1),
                    lambda t, x, u, params: x, inputs=0, outputs=["yd"],
                    states=["K1[0,0]"], name="decoy")


def _law_loop():
    law = mc.adaptive_law(B, P, K1_0=[[0.5, -1.0]], K2_0=[[2.0]],
                          states=THETA, name="law")
    loop = ct.interconnect([law, _decoy()], inplist=list(law.input_labels),
                           inputs=list(law.input_labels),
                           outlist=["u[0]", "yd"], outputs=["u[0]", "yd"],
                           name="loop", check_unused=False)
    return law, loop


def _expected(t):
    """The paper's law with constant x, xm, r, by hand.

    s = (B'B)^-1 B'P (x - xm) = [0.5, 1] (x - xm): with x = (1, 2),
    xm = (0, 1), r = 3, s = 0.5 + 1 = 1.5, so K1' = s x' = (1.5, 3) and
    K2' = -s r = -4.5, both constant.
    """
    K1 = np.array([[0.5], [-1.0]]) + np.outer([1.5, 3.0], t)
    K2 = 2.0 - 4.5 * t
    return K1.reshape(1, 2, -1), K2.reshape(1, 1, -1)


def _run(loop):
    t = np.linspace(0.0, 1.0, 11)
    u = np.outer([1.0, 2.0, 0.0, 1.0, 3.0], np.ones_like(t))
    return t, u, mc.simulate(loop, t, u)


def test_the_law_declares_its_gain_matrices_under_any_names():
    law, loop = _law_loop()
    assert gain_blocks(law) == {"law": {"K1": (("a", "b"), (1, 2)),
                                        "K2": (("c",), (1, 1))}}
    # in the loop: the law's states by their loop labels; the decoy's
    # state, named like a gain, is not declared
    assert gain_blocks(loop) == {"law": {"K1": (("law_a", "law_b"), (1, 2)),
                                         "K2": (("law_c",), (1, 1))}}


def test_gain_trajectories_reads_the_declared_states():
    law, loop = _law_loop()
    t, u, resp = _run(loop)
    K1, K2 = mc.gain_trajectories(resp)
    K1_hand, K2_hand = _expected(t)
    np.testing.assert_allclose(K1, K1_hand, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(K2, K2_hand, rtol=1e-6, atol=1e-8)
    # a python-control response carries no declaration: the block gives it
    plain = ct.input_output_response(loop, t, u, mc.initial_state(loop))
    K1, K2 = mc.gain_trajectories(plain, law)
    np.testing.assert_allclose(K1, K1_hand, rtol=1e-5, atol=1e-7)
    np.testing.assert_allclose(K2, K2_hand, rtol=1e-5, atol=1e-7)


def test_a_state_named_like_a_gain_is_not_a_gain():
    # the decoy alone: its state is named K1[0,0] but nothing declares it
    t = np.linspace(0.0, 1.0, 3)
    decoy_loop = ct.interconnect([_decoy(), mc.adaptive_law(
        B, P, K2_0=[[0.0]], states=THETA, name="law")],
        inplist=[], outlist=["yd"], check_unused=False, name="loop")
    resp = mc.simulate(decoy_loop, t, 0.0)
    assert "decoy_K1[0,0]" in resp.state_labels
    K1, K2 = mc.gain_trajectories(resp)
    assert K1.shape == (1, 2, 3) and K2.shape == (1, 1, 3)
    np.testing.assert_array_equal(K1[0, :, -1], [1.0, 0.0])   # eye(1, 2)
    # a block with no declared gains: none, however its states are named
    alone = mc.simulate(_decoy(), t, 0.0)
    with pytest.raises(ValueError, match="^response: has no gain states"):
        mc.gain_trajectories(alone)


def test_a_kernel_block_declares_its_matrices_itself():
    # a user's law: x' = -x on three states, two of them declared gains
    kernel = Kernel(lambda t, x, u, th, dx: dx.__setitem__(slice(None), -x),
                    lambda t, x, u, th, y: y.__setitem__(0, x[0]),
                    lambda params, horizon: np.zeros(0), jit=False)
    block = kernel_system(kernel, inputs=["v"], outputs=["y"],
                          states=["p", "K1[0,0]", "q"], gains=["p", "q"],
                          initial_state=[1.0, 5.0, 2.0], name="user",
                          info={"gain_matrices": (("K1", 1, 1),
                                                  ("K2", 1, 1))})
    t = np.linspace(0.0, 1.0, 5)
    K1, K2 = mc.gain_trajectories(mc.simulate(block, t, 0.0))
    np.testing.assert_allclose(K1[0, 0], np.exp(-t), rtol=1e-5)
    np.testing.assert_allclose(K2[0, 0], 2.0 * np.exp(-t), rtol=1e-5)


def _renamed_mrac(scenario, decoy=True):
    """The paper's MRAC as a user's block, its gains named theta[k]."""
    law = twr_adaptive_law(scenario.lyapunov_matrix(), name="law",
                           states=[f"theta[{k}]" for k in range(12)])
    blocks = [law, mc.reference_model(scenario.Am, scenario.Bm)]
    if decoy:
        blocks.append(_decoy())
    return ct.interconnect(blocks, inputs=["x_e", "y_e", "psi_e", "r[0]",
                                           "r[1]", "r[2]"],
                           outputs=["u[0]", "u[1]"], name="ctl",
                           check_unused=False)


def test_tracking_summary_reads_the_declared_gains():
    scenario = twr.paper_scenario().replace(horizon=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        renamed = twr.simulate(scenario, controller=_renamed_mrac(scenario))
        paper = twr.simulate(scenario)
    assert "ctl_decoy_K1[0,0]" in renamed.state_labels
    summary = tracking_summary(renamed)
    # the same law under other names: the paper's final gains
    np.testing.assert_allclose(summary["K1"], tracking_summary(paper)["K1"],
                               rtol=1e-6)
    np.testing.assert_allclose(summary["K2"], tracking_summary(paper)["K2"],
                               rtol=1e-6)
    K1, _ = mc.gain_trajectories(paper)
    np.testing.assert_allclose(summary["K1"], K1[:, :, -1], rtol=1e-6)


def test_batch_final_gains_read_the_declared_gains():
    scenario = twr.paper_scenario().replace(horizon=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        batch = twr.batch.simulate_batch(
            [scenario, scenario], controller=_renamed_mrac(scenario),
            engine="generated")
        paper = twr.simulate(scenario)
    assert "ctl_decoy_K1[0,0]" in batch.state_labels
    K1, K2 = batch.final_gains("ctl_law")
    assert K1.shape == (2, 2, 3) and K2.shape == (2, 2, 3)
    # the same law under other names: the paper's final gains (another
    # integrator, so to its tolerance)
    K1_paper, K2_paper = mc.gain_trajectories(paper)
    for i in range(2):
        np.testing.assert_allclose(K1[i], K1_paper[:, :, -1], rtol=1e-4,
                                   atol=1e-6)
        np.testing.assert_allclose(K2[i], K2_paper[:, :, -1], rtol=1e-4,
                                   atol=1e-6)
        K1_i, K2_i = mc.gain_trajectories(batch.response(i))
        np.testing.assert_array_equal(K1[i], K1_i[:, :, -1])
    with pytest.raises(ValueError, match="^controller: runs have no gains "
                       "of 'mrac'"):
        batch.final_gains()


# ----------------------------------------------------------------------
# Gain trajectories read from state labels of a hand-made response.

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
