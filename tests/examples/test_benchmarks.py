"""The indirect-MRAC benchmark's excitation, by its formula."""

import numpy as np
import pytest

from mrac_control.examples.benchmarks import mass_spring_damper

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")


def test_mass_spring_damper_reference_is_two_unit_sines():
    # r(t) = sin(0.5 t) + sin(1.7 t): two frequencies, so that the two
    # entries of A-hat and B-hat are identifiable (persistent excitation)
    resp, summary = mass_spring_damper(horizon=2.0, output_spacing=0.1)
    t = resp.time
    np.testing.assert_allclose(resp.outputs["r[0]"],
                               np.sin(0.5 * t) + np.sin(1.7 * t), atol=1e-12)
    assert summary.window == (1.0, 2.0)
