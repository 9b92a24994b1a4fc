"""MIT rule (A&W 5.2) and Lyapunov rule (A&W 5.7) against hand-written ODEs.

The reference simulations type out the equations of python-control's
examples ``mrac_siso_mit.py`` / ``mrac_siso_lyapunov.py`` (plant
y' = -y + 0.5 u, model ym' = -2 ym + 2 r, r a sampled square wave,
interpolated linearly) and integrate them with scipy.
"""

import numpy as np
import pytest
import scipy.signal
from scipy.integrate import solve_ivp

from mrac_control import mit_rule_law
from mrac_control.kernel.jit import NUMBA
from mrac_control.examples.astrom import ASTROM_GAMMAS, astrom_lyapunov, astrom_mit
from _compiled import assert_compiled_matches

T_GRID = np.arange(0, 100, 0.1)
R = scipy.signal.square(2 * np.pi * 0.05 * T_GRID)
A, B, AM, BM = -1.0, 0.5, -2.0, 2.0


def r_of(t):
    return np.interp(t, T_GRID, R)


def python_control_mit(gam):
    """States x, xm, x1, kr, x3, kx of python-control's MIT example."""
    def rhs(t, z):
        x, xm, x1, kr, x3, kx = z
        r = r_of(t)
        u = kx * x + kr * r
        e = xm - x
        return [A * x + B * u, AM * xm + BM * r, AM * x1 + AM * r,
                -gam * x1 * e, AM * x3 + AM * x, -gam * x3 * e]
    return solve_ivp(rhs, (0, T_GRID[-1]), np.zeros(6), t_eval=T_GRID,
                     rtol=1e-10, atol=1e-12, max_step=0.05)


def python_control_lyapunov(gam):
    """States x, xm, kr, kx of python-control's Lyapunov example."""
    def rhs(t, z):
        x, xm, kr, kx = z
        r = r_of(t)
        e = xm - x
        return [A * x + B * (kx * x + kr * r), AM * xm + BM * r, gam * r * e, gam * x * e]
    return solve_ivp(rhs, (0, T_GRID[-1]), np.zeros(4), t_eval=T_GRID,
                     rtol=1e-10, atol=1e-12, max_step=0.05)


def state(resp, label):
    return np.asarray(resp.states)[resp.state_labels.index(label)]


@pytest.mark.parametrize("gamma", ASTROM_GAMMAS)
def test_mit_rule_matches_python_controls_example(gamma):
    resp, summary = astrom_mit(gamma, rtol=1e-9, atol=1e-11)
    ref = python_control_mit(gamma)
    # the tolerances the guide states (docs/guide/mrac_family.md), per
    # signal: y to 8.4e-8, theta to 1.8e-8 measured
    np.testing.assert_allclose(resp.outputs["y"], ref.y[0], atol=2e-7)
    np.testing.assert_allclose(state(resp, "mit_theta1"), ref.y[3], atol=5e-8)
    np.testing.assert_allclose(state(resp, "mit_theta2"), -ref.y[5], atol=5e-8)
    np.testing.assert_allclose(summary.final["theta"], [ref.y[3, -1], -ref.y[5, -1]], atol=5e-8)


@pytest.mark.parametrize("gamma", ASTROM_GAMMAS)
def test_lyapunov_rule_matches_python_controls_example(gamma):
    resp, summary = astrom_lyapunov(gamma, rtol=1e-9, atol=1e-11)
    ref = python_control_lyapunov(gamma)
    # y to 1.8e-7, K1 and K2 to 2.4e-8 measured
    np.testing.assert_allclose(resp.outputs["y"], ref.y[0], atol=5e-7)
    np.testing.assert_allclose(state(resp, "mrac_K2[0,0]"), ref.y[2], atol=6e-8)
    np.testing.assert_allclose(state(resp, "mrac_K1[0,0]"), -ref.y[3], atol=6e-8)


def test_larger_gamma_adapts_closer_to_the_ideal_parameters():
    # theta* = (b_m/b, (a - a_m)/b) = (4, 2); measured final errors at
    # gamma 0.2, 1, 5 (MIT): 0.57, 0.24, 0.0081 relative
    errors = [astrom_mit(g)[1].relative_error["theta"] for g in ASTROM_GAMMAS]
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.02


def test_mit_derivative_and_output_match_the_formula(rng):
    for normalised in (False, True):
        extra = {"alpha": 0.5} if normalised else {}   # alpha needs normalised
        law = mit_rule_law(3.0, gamma=0.7, sign_b=-1, normalised=normalised, **extra)
        for _ in range(3):
            rf, yf, t1, t2 = rng.normal(size=4)
            y, ym, r = rng.normal(size=3)
            N = 0.5 + rf ** 2 + yf ** 2 if normalised else 1.0
            e = y - ym
            want = [3 * (r - rf), 3 * (y - yf), 0.7 * rf * e / N, -0.7 * yf * e / N]
            np.testing.assert_allclose(law.dynamics(0, [rf, yf, t1, t2], [y, ym, r]), want, rtol=1e-12)
            np.testing.assert_allclose(law.output(0, [rf, yf, t1, t2], [y, ym, r]), [t1 * r - t2 * y])


def test_normalised_rule_is_amplitude_invariant_in_the_limit(rng):
    # With alpha -> 0 the normalised rule is homogeneous of degree 0 in
    # the signal amplitude: scaling (rf, yf, y, ym, r) by 100 leaves the
    # parameter derivatives unchanged, while the plain rule's grow 1e4.
    plain, norm = mit_rule_law(2.0), mit_rule_law(2.0, normalised=True, alpha=1e-12)
    z, sig = np.array([0.3, -0.4, 1.0, 2.0]), np.array([0.5, 0.2, 1.0])
    big_z, big_sig = np.array([30.0, -40.0, 1.0, 2.0]), 100 * sig
    np.testing.assert_allclose(norm.dynamics(0, big_z, big_sig)[2:], norm.dynamics(0, z, sig)[2:], rtol=1e-9)
    np.testing.assert_allclose(plain.dynamics(0, big_z, big_sig)[2:], 1e4 * plain.dynamics(0, z, sig)[2:], rtol=1e-9)


@pytest.mark.skipif(not NUMBA, reason="numba not installed")
def test_mit_kernel_compiles_with_numba():
    law = mit_rule_law(2.0, normalised=True)
    assert_compiled_matches(law, np.array([0.1, 0.2, 0.3, 0.4]),
                            np.array([1.0, 0.5, -1.0]), rtol=1e-12)


@pytest.mark.parametrize("kwargs, exc, message", [
    (dict(am=0.0), ValueError, "am: must be > 0"),
    (dict(gamma=-1.0), ValueError, "gamma: must be > 0"),
    (dict(sign_b=0.5), ValueError, "sign_b: expected 1 or -1"),
    (dict(alpha=0.0), ValueError, "alpha: must be > 0"),
    (dict(normalised="yes"), TypeError, "normalised: expected a bool"),
    (dict(theta_0=[1.0]), ValueError, "theta_0: expected two"),
])
def test_mit_rule_rejects_bad_input(kwargs, exc, message):
    args = dict(am=2.0)
    args.update(kwargs)
    with pytest.raises(exc, match=message):
        mit_rule_law(args.pop("am"), **args)


def test_gamma_is_a_python_control_parameter():
    # as in python-control's example: one loop, re-run with params=
    import control as ct
    plant = ct.ss(A, B, 1, 0, inputs=["u"], outputs=["y"], name="plant")
    model = ct.ss(AM, BM, 1, 0, inputs=["r"], outputs=["ym"], name="refmodel")
    t = np.linspace(0, 20, 201)
    runs = []
    for law, params in ((mit_rule_law(2.0, gamma=1.0), {"mit_gamma": 5.0}),
                        (mit_rule_law(2.0, gamma=5.0), None)):
        loop = ct.interconnect([plant, model, law], inputs=["r"], outputs=["y"])
        runs.append(ct.input_output_response(loop, t, np.ones_like(t), 0.0, params=params,
                                             solve_ivp_kwargs={"rtol": 1e-9}).outputs)
    np.testing.assert_allclose(runs[0], runs[1], atol=1e-7)


@pytest.mark.parametrize("states", [None, ["a", "b", "c", "d"]])
def test_the_adjusted_parameters_are_the_declared_gains(states):
    # states (r_f, y_f, theta1, theta2): the filters are not gains, the
    # two adjusted parameters are, under any names
    from mrac_control import gain_layout

    law = mit_rule_law(2.0, **({} if states is None else {"states": states}))
    assert gain_layout(law).tolist() == [False, False, True, True]
