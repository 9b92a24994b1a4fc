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


def test_each_run_starts_from_its_own_gains_unless_the_design_fixes_them():
    s = twr.paper_scenario()
    K1, K2 = np.arange(6.0).reshape(2, 3) / 10, -np.arange(6.0).reshape(2, 3)
    run = s.replace(K1_0=K1, K2_0=K2, xm0=(0.1, -0.2, 0.3))
    # the paper's variants: the run's K1(0), K2(0), then W(0) = 0
    for factory, q in ((av.mrac_bias_controller, 1),
                       (av.mrac_feedforward_controller, 2)):
        blocks = factory(s)
        state = blocks.state_of(run)
        np.testing.assert_array_equal(state["mrac"], np.concatenate(
            [K1.ravel(), K2.ravel(), np.zeros(2 * q)]))
        refmodel = blocks.blocks[1].name
        np.testing.assert_array_equal(state[refmodel], [0.1, -0.2, 0.3])
    # the matched variants: K1(0) = K, K2(0) = I of the design, whatever
    # the run's; the reference model's x_m(0) is still the run's
    for factory, q in ((av.mrac_matched_controller, 0),
                       (av.mrac_matched_bias_controller, 1)):
        blocks = factory(s)
        state = blocks.state_of(run)
        np.testing.assert_array_equal(state["mrac"],
                                      blocks.initial_state["mrac"])
        assert state["mrac"].size == 6 + 4 + 2 * q
        np.testing.assert_array_equal(state["mrac"][6:10], np.eye(2).ravel())
        np.testing.assert_array_equal(state[blocks.blocks[1].name],
                                      [0.1, -0.2, 0.3])
