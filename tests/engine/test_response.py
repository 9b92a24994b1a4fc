"""The generated-code response of a first-order loop, by its closed form."""

import control as ct
import numpy as np
import pytest

from mrac_control.engine.response import input_output_response

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")


def _loop(outputs=("y",)):
    plant = ct.ss(-1.0, 1.0, [[1.0], [2.0]], 0.0, inputs="u",
                  outputs=["y", "y2"], name="plant")
    return ct.interconnect([plant], inputs=["u"], outputs=list(outputs),
                           name="first_order")


def test_step_response_and_siso_flag():
    t = np.linspace(0.0, 2.0, 21)
    resp = input_output_response(_loop(), t, 1.0, 0.0, engine="generated",
                                 rtol=1e-10,
                                 atol=1e-12)
    np.testing.assert_allclose(resp.outputs, 1.0 - np.exp(-t), atol=1e-8)
    assert resp.issiso
    two = input_output_response(_loop(("y", "y2")), t, 1.0, 0.0,
                                engine="generated",
                                rtol=1e-10, atol=1e-12)
    assert not two.issiso
    np.testing.assert_allclose(two.outputs[1], 2.0 * (1.0 - np.exp(-t)),
                               atol=1e-8)
    with pytest.raises(ValueError, match="^inputs: has non-finite"):
        input_output_response(_loop(), t, np.full(t.size, np.nan),
                              engine="generated")
