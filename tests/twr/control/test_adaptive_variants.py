"""The robot's MRAC variants: their documented rates and matched design."""

import control as ct
import numpy as np
import pytest

from mrac_control import twr
from mrac_control.twr.control import adaptive_variants as av
from mrac_control.twr.control.baselines import LQR_Q, LQR_R

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")


def test_documented_learning_rates_of_the_features():
    assert av.BIAS_GAMMA_W == 2.0 and av.FEEDFORWARD_GAMMA_W == 1.0
    s = twr.paper_scenario()
    bias = av.mrac_bias_controller(s).blocks[0]
    np.testing.assert_array_equal(bias.params["gamma_w"], [[2.0]])
    ff = av.mrac_feedforward_controller(s).blocks[0]
    np.testing.assert_array_equal(ff.params["gamma_w"], np.eye(2))
    assert ff.input_labels[-2:] == ["u_b", "r_b"]
    mb = av.mrac_matched_bias_controller(s).blocks[0]
    np.testing.assert_array_equal(mb.params["gamma_w"], [[2.0]])
    assert bias.name == ff.name == mb.name == "mrac"
    # the bias weight starts at zero after K1(0), K2(0) of the paper
    start = av.mrac_bias_controller(s).initial_state["mrac"]
    np.testing.assert_array_equal(start, np.concatenate(
        [np.ravel(s.K1_0), np.ravel(s.K2_0), [0.0, 0.0]]))


def test_matched_variant_is_the_lqr_design_at_the_operating_point():
    s = twr.paper_scenario()
    plant = twr.linearized_plant(*s.operating_point())
    A, B = np.asarray(plant.A), np.asarray(plant.B)
    K, _, _ = ct.lqr(A, B, LQR_Q, LQR_R)
    blocks = av.mrac_matched_controller(s)
    law, refmodel = blocks.blocks
    np.testing.assert_allclose(refmodel.A, A - B @ K, atol=1e-9)
    np.testing.assert_allclose(refmodel.B, B, atol=1e-12)
    np.testing.assert_allclose(blocks.initial_state["mrac"],
                               np.concatenate([K.ravel(), np.eye(2).ravel()]),
                               atol=1e-9)
    # fixed gains: another scenario's K1(0) does not change them
    other = blocks.state_of(s)
    np.testing.assert_allclose(other["mrac"], blocks.initial_state["mrac"])
