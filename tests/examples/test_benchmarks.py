"""The indirect-MRAC benchmark's excitation, by its formula."""

import numpy as np
import pytest

from mrac_control.blocks.gains import gain_trajectories
from mrac_control.examples.benchmarks import mass_spring_damper, satellite_spin

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")


def test_mass_spring_damper_reference_is_two_unit_sines():
    # r(t) = sin(0.5 t) + sin(1.7 t): two frequencies, so that the two
    # entries of A-hat and B-hat are identifiable (persistent excitation)
    resp, summary = mass_spring_damper(horizon=2.0, output_spacing=0.1)
    t = resp.time
    np.testing.assert_allclose(resp.outputs["r[0]"],
                               np.sin(0.5 * t) + np.sin(1.7 * t), atol=1e-12)
    assert summary.window == (1.0, 2.0)


def test_satellite_spin_starts_at_the_stated_gains_and_targets_the_ideal():
    # a = 10: A = [[0, a], [-a, -a/2]], its estimate A0 = A with a/2 in
    # the coupling; Am = -5 I, Bm = 5 I, B = I. Ideal K1* = A - Am,
    # K2* = Bm; the law starts at K1 = A0 - Am, K2 = Bm.
    resp, summary = satellite_spin(horizon=0.04, output_spacing=0.01)
    K1, K2 = gain_trajectories(resp)
    np.testing.assert_allclose(K1[:, :, 0], [[5.0, 5.0], [-5.0, 0.0]])
    np.testing.assert_allclose(K2[:, :, 0], 5.0 * np.eye(2))
    np.testing.assert_allclose(summary.true["K1"], [[5.0, 10.0], [-10.0, 0.0]])
    np.testing.assert_allclose(summary.true["K2"], 5.0 * np.eye(2))
    # the reference model x_m' = -5 x_m + 5 r from rest, r = (1, 1) at first
    # (sign(sin 0.5t) = sign(cos 0.3t) = 1 for small t > 0)
    t = resp.time
    np.testing.assert_allclose(resp.outputs["xm[0]"], 1.0 - np.exp(-5.0 * t),
                               rtol=1e-4, atol=1e-9)
