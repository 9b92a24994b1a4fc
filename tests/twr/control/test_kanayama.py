"""Kanayama's law is written once, in `kanayama_terms`.

The law of Kanayama et al. (1990), v = v_r cos e3 + Kx e1, w = w_r +
v_r (Ky e2 + Ktheta sin e3), evaluated by hand at a chosen error; the
plain law and the law with integral action agree on the same error
(bit for bit with zero integrals, by the integral terms otherwise), and
both call the one function.
"""

import math

import numpy as np

from mrac_control.twr.control import baselines, integral
from mrac_control.twr.control.baselines import kanayama_law, kanayama_terms
from mrac_control.twr.control.integral import kanayama_i_law

#: The error (x_e, y_e, psi_e) = (0.3, -0.2, 30 deg) at u_b = 2, r_b = 0.5.
ERROR, U_B, R_B = (0.3, -0.2, math.pi / 6), 2.0, 0.5
GAINS = {"Kx": 10.0, "Ky": 64.0, "Ktheta": 16.0}
#: v = 2 cos 30 deg + 10 * 0.3 = sqrt(3) + 3,
#: w = 0.5 + 2 (64 * (-0.2) + 16 * sin 30 deg) = 0.5 + 2 (-12.8 + 8) = -9.1;
#: the law's outputs are (u_b - v, r_b - w).
V, W = math.sqrt(3.0) + 3.0, -9.1


def test_kanayama_terms_by_hand():
    u_1, u_2 = kanayama_terms(*ERROR, U_B, *GAINS.values())
    np.testing.assert_allclose([u_1, u_2], [U_B - V, R_B - W], rtol=1e-14)
    np.testing.assert_allclose([u_1, u_2], [-1.0 - math.sqrt(3.0), 9.6],
                               rtol=1e-14)


def test_both_blocks_by_hand():
    e = [*ERROR, U_B]
    np.testing.assert_allclose(kanayama_law(**GAINS).output(0.0, [], e),
                               [U_B - V, R_B - W], rtol=1e-14)
    law_i = kanayama_i_law(**GAINS, Kix=2.0, Kiy=0.5)
    # the integrals add -Kix z_x and -u_b^2 Kiy z_y: -2 * 0.1, -4 * 0.5 * -0.4
    np.testing.assert_allclose(law_i.output(0.0, [0.1, -0.4], e),
                               [U_B - V - 0.2, R_B - W + 0.8], rtol=1e-14)


def test_the_two_laws_agree_on_the_same_error(rng):
    gains = dict(Kx=1.5, Ky=2.5, Ktheta=0.8)
    plain, with_i = kanayama_law(**gains), kanayama_i_law(**gains)
    for _ in range(20):
        e = [*rng.uniform(-2, 2, 2), rng.uniform(-4, 4), rng.uniform(-3, 3)]
        np.testing.assert_array_equal(plain.output(0.0, [], e),
                                      with_i.output(0.0, [0.0, 0.0], e))


def test_both_laws_call_the_one_function(monkeypatch):
    def arguments(x_e, y_e, psi_e, u_b, Kx, Ky, Ktheta):   # a stand-in
        return x_e + 10 * Kx, y_e + 10 * Ky + 100 * Ktheta + 1000 * u_b

    for module in (baselines, integral):
        assert module.kanayama_terms is kanayama_terms
        monkeypatch.setattr(module, "kanayama_terms", arguments)
    e = [0.25, 0.5, 0.0, 2.0]
    expected = [0.25 + 10 * 1.5, 0.5 + 25.0 + 80.0 + 2000.0]
    np.testing.assert_allclose(
        kanayama_law(1.5, 2.5, 0.8).output(0.0, [], e), expected)
    np.testing.assert_allclose(
        kanayama_i_law(1.5, 2.5, 0.8).output(0.0, [0.0, 0.0], e), expected)
