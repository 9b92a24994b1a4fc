"""The integral controllers' documented signal names and limits."""

import numpy as np

from mrac_control.twr.control.integral import kanayama_i_law, lqi_law
from mrac_control.twr.models.limits import CommandLimits


def test_lqi_law_default_signals():
    law = lqi_law(2.0, 0.5)
    assert law.name == "lqi"
    assert law.input_labels == ["x_e", "y_e", "psi_e"]
    assert law.output_labels == ["u[0]", "u[1]"]
    assert law.state_labels == ["z[0]", "z[1]"]
    assert law.params["lqi_K"].shape == (2, 3)
    assert law.params["lqi_Ki"].shape == (2, 2)
    assert law.params["limit_speed"] == 0 and law.params["limit_turn_rate"] == 0
    limited = lqi_law(2.0, 0.5, limits=CommandLimits(speed=3.0, turn_rate=1.0))
    assert limited.input_labels == ["x_e", "y_e", "psi_e", "u_b", "r_b"]
    assert limited.params["limit_speed"] == 3.0
    assert limited.params["limit_turn_rate"] == 1.0


def test_kanayama_i_law_default_signals():
    law = kanayama_i_law()
    assert law.name == "kanayama_i"
    assert law.input_labels == ["x_e", "y_e", "psi_e", "u_b"]
    limited = kanayama_i_law(limits=CommandLimits(speed=3.0, turn_rate=1.0))
    assert limited.input_labels == ["x_e", "y_e", "psi_e", "u_b", "r_b"]
    assert law.output_labels == ["u[0]", "u[1]"]
    assert law.state_labels == ["z[0]", "z[1]"]


def _kanayama_output(e, z, g):
    x_e, y_e, psi_e, u_b = e[:4]
    return np.array([
        u_b * (1 - np.cos(psi_e)) - g["Kx"] * x_e - g["Kix"] * z[0],
        -u_b * (g["Ky"] * y_e + g["Ktheta"] * np.sin(psi_e))
        - u_b ** 2 * g["Kiy"] * z[1]])


def test_kanayama_i_output_and_its_windup_gate_per_channel():
    g = dict(Kx=1.5, Ky=2.0, Ktheta=3.0, Kix=0.4, Kiy=0.2)
    law = kanayama_i_law(**g, limits=CommandLimits(speed=3.0, turn_rate=1.0))
    z = np.array([0.5, -0.3])
    e = np.array([0.2, -0.1, 0.3, 2.0, 0.0])     # x_e, y_e, psi_e, u_b, r_b
    y = _kanayama_output(e, z, g)                # (-0.41, -1.13)
    np.testing.assert_allclose(law.output(0.0, z, e), y, rtol=1e-13)
    # the command is (u_b - y0, r_b - y1); u_b - y0 = 2.41 < 3
    e[4] = y[1] + 0.5                            # turn rate 0.5 < 1: runs
    np.testing.assert_allclose(law.dynamics(0.0, z, e), e[:2])
    e[4] = y[1] + 1.5                            # turn rate 1.5 > 1: frozen
    np.testing.assert_array_equal(law.dynamics(0.0, z, e), [0.0, 0.0])
    e[4], e[3] = y[1], 3.5                       # speed 3.9 > 3: frozen
    y = _kanayama_output(e, z, g)
    assert e[3] - y[0] > 3.0
    np.testing.assert_array_equal(law.dynamics(0.0, z, e), [0.0, 0.0])
