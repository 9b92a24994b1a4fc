"""Rohrs' plant against its transfer function 2/(s+1) * 229/(s^2+30s+229)."""

import numpy as np

from mrac_control.examples.rohrs import rohrs_plant


def test_rohrs_plant_gain_and_poles():
    plant = rohrs_plant()
    assert plant.input_labels == ["u"] and plant.output_labels == ["y"]
    assert plant.name == "plant"
    np.testing.assert_allclose(plant.dcgain(), 2.0, rtol=1e-12)
    np.testing.assert_allclose(sorted(np.linalg.eigvals(plant.A), key=np.imag),
                               [-15 - 2j, -1, -15 + 2j], atol=1e-9)
    # the high-frequency gain: s^3 G(s) -> 2 * 229 = 458
    s = 1e4j
    G = (plant.C @ np.linalg.solve(s * np.eye(3) - plant.A, plant.B))[0, 0]
    np.testing.assert_allclose(abs(G) * 1e12, 458.0, rtol=1e-2)
