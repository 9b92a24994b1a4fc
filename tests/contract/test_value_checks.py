"""Values where other tests check only a shape, a key or a bound.

Each expected value here is derived independently of the package: by
hand on a constructed response, in closed form, from a theorem, or from
a hand-written scipy simulation of the loop (issue 13, item 3).
"""

import json

import control as ct
import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp, trapezoid

import mrac_control as mc
from mrac_control import twr
from mrac_control.twr.metrics.tracking import METRIC_NAMES
from mrac_control.twr.metrics import (signal, tracking_error_stats,
                                      tracking_summary, true_position_error)
from mrac_control.cli import main


# -- a constructed response ---------------------------------------------

TIME = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
# Measured error: distances 1, 0.5, 0.01, 0.2, 0.05 (3-4-5 triangles).
X_E = np.array([0.6, 0.3, 0.006, 0.12, 0.03])
Y_E = np.array([0.8, 0.4, 0.008, 0.16, 0.04])
# -3 pi / 2 wraps to pi / 2 in (-pi, pi].
PSI_E = np.array([0.1, -0.2, 3.0, 0.5, -1.5 * np.pi])
# Robot B and the true robot A: differences (3, 4), (0, 2), (6, 8),
# (0, 1), (0.3, 0.4): true distances 5, 2, 10, 1, 0.5.
X_B = np.array([10.0, 11.0, 12.0, 13.0, 14.0])
Y_B = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
X_A_TRUE = X_B - np.array([3.0, 0.0, 6.0, 0.0, 0.3])
Y_A_TRUE = Y_B - np.array([4.0, 2.0, 8.0, 1.0, 0.4])
# The measured robot A is elsewhere (noise): distances 1 everywhere.
X_A, Y_A = X_B - 1.0, Y_B.copy()


def constructed(true_outputs=True, gains=True):
    """A TimeResponseData with the signals above (no simulation)."""
    outputs = {"x_a": X_A, "y_a": Y_A, "x_b": X_B, "y_b": Y_B,
               "x_e": X_E, "y_e": Y_E, "psi_e": PSI_E}
    if true_outputs:
        outputs.update(x_a_true=X_A_TRUE, y_a_true=Y_A_TRUE)
    states, labels = None, None
    if gains:
        # mrac_K1[j,i] (2 x 3) then mrac_K2[j,k] (2 x 3), row-major; the
        # value of state s at time t is 10 s + t, so the final (t = 4)
        # value of state s is 10 s + 4.
        labels = ([f"mrac_K1[{j},{i}]" for j in range(2) for i in range(3)]
                  + [f"mrac_K2[{j},{k}]" for j in range(2) for k in range(3)])
        states = np.array([10.0 * s + TIME for s in range(12)])
    return ct.TimeResponseData(
        TIME, np.array(list(outputs.values())), states,
        output_labels=list(outputs), state_labels=labels, return_x=gains,
        issiso=False)


def test_tracking_summary_final_values_by_hand():
    s = tracking_summary(constructed(), band=0.05)
    assert s["horizon"] == 4.0
    assert s["final_position_error"] == pytest.approx(0.05, rel=1e-12)
    assert s["final_heading_error"] == pytest.approx(np.pi / 2, rel=1e-12)
    # distances 1, 0.5, 0.01, 0.2, 0.05: the last one is not < 0.05
    assert s["settling_time"] is None
    assert s["K1"] == [[4.0, 14.0, 24.0], [34.0, 44.0, 54.0]]
    assert s["K2"] == [[64.0, 74.0, 84.0], [94.0, 104.0, 114.0]]
    # a wider band: outside only at t = 0, 1 (1 and 0.5 >= 0.3)
    assert tracking_summary(constructed(), band=0.3)["settling_time"] == 2.0
    assert tracking_summary(constructed(), band=0.06)["settling_time"] == 4.0
    assert "K1" not in tracking_summary(constructed(gains=False))


def test_true_position_error_exact():
    np.testing.assert_allclose(true_position_error(constructed()),
                               [5.0, 2.0, 10.0, 1.0, 0.5], rtol=1e-14)
    # without x_a_true (kinematic robot) it is the measured distance
    np.testing.assert_allclose(
        true_position_error(constructed(true_outputs=False)), 1.0,
        rtol=1e-14)


def test_tracking_error_stats_exact():
    stats = tracking_error_stats(constructed())
    assert stats == pytest.approx(
        {"after": 0.0, "max": 10.0, "final": 0.5,
         "rms": np.sqrt((25 + 4 + 100 + 1 + 0.25) / 5)}, rel=1e-14)
    late = tracking_error_stats(constructed(), after=1.5)
    # t >= 1.5: distances 10, 1, 0.5; the RMS (5.81) is not the mean (3.83)
    assert late == pytest.approx(
        {"after": 1.5, "max": 10.0, "final": 0.5,
         "rms": np.sqrt((100 + 1 + 0.25) / 3)}, rel=1e-14)
    assert tracking_error_stats(constructed(), after=4.0)["rms"] == \
        pytest.approx(0.5, rel=1e-14)


# -- the decay bound of a reference model: equality for Am = -a I -------

@pytest.mark.parametrize("a, q", [(2.0, 3.0), (0.5, 10.0)])
def test_error_bound_is_exact_for_a_scaled_identity(a, q):
    # Am = -a I, Q = q I: P = q / (2 a) I, alpha = q / (q / (2 a)) = 2 a,
    # condition number 1, so the bound sqrt(1) |e0| exp(-alpha t / 2) is
    # |e0| exp(-a t) = |expm(Am t) e0|, the error itself.
    n = 3
    Am = -a * np.eye(n)
    rep = mc.reference_model_report(mc.reference_model(Am, np.eye(n)),
                                    q * np.eye(n))
    np.testing.assert_allclose(rep.P, q / (2 * a) * np.eye(n), rtol=1e-12)
    assert rep.decay_rate == pytest.approx(2 * a, rel=1e-12)
    assert rep.decay_rate_best == pytest.approx(2 * a, rel=1e-12)
    e0 = np.array([0.3, -1.2, 0.4])
    t = np.linspace(0.0, 3.0, 7)
    norms = [np.linalg.norm(scipy.linalg.expm(Am * tk) @ e0) for tk in t]
    np.testing.assert_allclose(rep.error_bound(t, np.linalg.norm(e0)), norms,
                               rtol=1e-12)
    V0 = e0 @ rep.P @ e0
    V = [(x @ rep.P @ x) for x in (scipy.linalg.expm(Am * tk) @ e0
                                    for tk in t)]
    np.testing.assert_allclose(rep.V_bound(t, V0), V, rtol=1e-12)


# -- the realistic robot -------------------------------------------------

R, B = 0.1, 0.4


def drive(options, horizon, u, r, n=201):
    """Drive `realistic_robot(options)` alone with constant (u_a, r_a)."""
    robot = twr.realistic_robot(options)
    t = np.linspace(0.0, horizon, n)
    U = np.vstack([np.full(n, u), np.full(n, r)])
    return ct.input_output_response(
        robot, t, U, options.initial_state((0.0, 0.0, 0.0)),
        solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})


def test_scale_saturation_keeps_the_commanded_arc():
    # Command (1, 0.5): wheels (11, 9) rad/s; 'scale' divides both by
    # 11/10: (10, 90/11), so u = R/2 (10 + 90/11) = 10/11 m/s and
    # r = R/b (10 - 90/11) = 5/11 rad/s, radius u/r = 2 m = 1/0.5, the
    # commanded one: x = 2 sin(5 t/11), y = 2 (1 - cos(5 t/11)).
    # ('clip' would drive (0.95, 0.25), radius 3.8 m.)
    opts = twr.RobotOptions(R, B, max_wheel_speed=10.0, saturation="scale")
    resp = drive(opts, 4.0, 1.0, 0.5)
    t, w = resp.time, 5.0 / 11.0
    np.testing.assert_allclose(signal(resp, "x_a_true"), 2 * np.sin(w * t),
                               atol=1e-8)
    np.testing.assert_allclose(signal(resp, "y_a_true"),
                               2 * (1 - np.cos(w * t)), atol=1e-8)
    np.testing.assert_allclose(signal(resp, "psi_a_true"), w * t, atol=1e-8)
    np.testing.assert_allclose(signal(resp, "u_a_true"), 10.0 / 11.0)
    np.testing.assert_allclose(signal(resp, "w_R"), 10.0)
    np.testing.assert_allclose(signal(resp, "w_L"), 90.0 / 11.0)
    # turning the other way the left wheel is the fast one: (9, 11) ->
    # (90/11, 10), r = -5/11, y = -2 (1 - cos(5 t/11))
    mirror = drive(opts, 4.0, 1.0, -0.5)
    np.testing.assert_allclose(signal(mirror, "y_a_true"),
                               -2 * (1 - np.cos(w * t)), atol=1e-8)
    np.testing.assert_allclose(signal(mirror, "w_L"), 10.0)


def test_slip_acts_on_the_lagged_velocity():
    # Lag tau v' = v_cmd - v from rest, then the ground sees kappa v:
    # u(t) = kappa_u u_cmd (1 - exp(-t/tau_u)), likewise r, and
    # psi(t) = kappa_r r_cmd (t - tau_r (1 - exp(-t/tau_r))).
    tau_u, tau_r, k_u, k_r = 0.3, 0.1, 0.8, 0.9
    opts = twr.RobotOptions(time_constant=(tau_u, tau_r), slip=(k_u, k_r))
    resp = drive(opts, 2.0, 1.5, 0.4)
    t = resp.time
    np.testing.assert_allclose(signal(resp, "u_a_true"),
                               k_u * 1.5 * (1 - np.exp(-t / tau_u)),
                               atol=1e-8)
    np.testing.assert_allclose(signal(resp, "r_a_true"),
                               k_r * 0.4 * (1 - np.exp(-t / tau_r)),
                               atol=1e-8)
    np.testing.assert_allclose(
        signal(resp, "psi_a_true"),
        k_r * 0.4 * (t - tau_r * (1 - np.exp(-t / tau_r))), atol=1e-8)
    # straight on (r = 0): x = kappa_u u_cmd (t - tau_u (1 - exp(-t/tau_u)))
    line = drive(opts, 2.0, 1.5, 0.0)
    np.testing.assert_allclose(
        signal(line, "x_a_true"),
        k_u * 1.5 * (line.time - tau_u * (1 - np.exp(-line.time / tau_u))),
        atol=1e-8)
    np.testing.assert_allclose(signal(line, "y_a_true"), 0.0, atol=1e-12)


def test_slip_step_jumps_the_ground_velocity_not_the_lag():
    # A wet floor from t = 1 (slip 1 -> 0.5) under a lag: the lag state
    # goes on as 1 - exp(-t/tau); the velocity on the ground jumps with
    # the slip: u(t) = kappa(t) (1 - exp(-t/tau)).
    tau = 0.4
    opts = twr.RobotOptions(time_constant=tau,
                            schedule=((1.0, {"slip": 0.5}),))
    resp = drive(opts, 2.0, 1.0, 0.0, n=401)
    t = resp.time
    kappa = np.where(t < 1.0, 1.0, 0.5)
    away = np.abs(t - 1.0) > 1e-9
    np.testing.assert_allclose(signal(resp, "u_a_true")[away],
                               (kappa * (1 - np.exp(-t / tau)))[away],
                               atol=1e-7)
    # x integrates it: x(t) = g(t) - 0.5 (g(t) - g(1)) for t >= 1 with
    # g(t) = t - tau (1 - exp(-t/tau)).
    g = t - tau * (1 - np.exp(-t / tau))
    g1 = 1.0 - tau * (1 - np.exp(-1.0 / tau))
    np.testing.assert_allclose(signal(resp, "x_a_true"),
                               np.where(t < 1.0, g, g - 0.5 * (g - g1)),
                               atol=1e-7)


# -- pole placement with complex poles ------------------------------------

def test_place_controller_with_complex_reference_poles():
    # Am with eigenvalues -2 +- 3j and -5: place_controller places the
    # poles of A - B K (eq. 19 at u_b = 2, r_a = r_b = 0.5) there.
    Am = np.array([[-2.0, 3.0, 0.0], [-3.0, -2.0, 0.0], [0.0, 0.0, -5.0]])
    scenario = twr.paper_scenario().replace(Am=Am)
    law = twr.controller_blocks("place", scenario).blocks[0]
    # u = -K x: the block's output at the unit vectors gives -K
    K = -np.column_stack([law.output(0.0, [], np.eye(3)[i])
                          for i in range(3)])
    A = np.array([[0.0, 0.5, 0.0], [-0.5, 0.0, 2.0], [0.0, 0.0, 0.0]])
    Bmat = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    poles = np.sort_complex(np.linalg.eigvals(A - Bmat @ K))
    np.testing.assert_allclose(poles, [-5.0, -2.0 - 3.0j, -2.0 + 3.0j],
                               atol=1e-9)
    # and the loop runs: the nonlinear posture error decays from 1 m
    resp = twr.simulate(scenario, horizon=6.0, controller="place")
    d = np.hypot(signal(resp, "x_e"), signal(resp, "y_e"))
    assert d[0] == pytest.approx(np.hypot(1.0, 0.2))
    assert d[-1] < 1e-3


# -- the CLI's JSON against hand-written simulations ------------------------

def _body_error(s):
    """Posture error (eq. 13) of states [xa, ya, psia, xb, yb, psib]."""
    dx, dy = s[3] - s[0], s[4] - s[1]
    c, sn = np.cos(s[2]), np.sin(s[2])
    return np.array([c * dx + sn * dy, -sn * dx + c * dy, s[5] - s[2]])


def _robots(s, u_a, r_a, u_b, r_b):
    return [u_a * np.cos(s[2]), u_a * np.sin(s[2]), r_a,
            u_b * np.cos(s[5]), u_b * np.sin(s[5]), r_b]


def reference_kanayama(horizon, dt=0.01):
    """Kanayama on the line scenario, written out (u_b = 2, r_b = 0)."""
    u_b, Kx, Ky, Kth = 2.0, 10.0, 64.0, 16.0

    def law(e):
        u1 = u_b * (1 - np.cos(e[2])) - Kx * e[0]
        u2 = -u_b * (Ky * e[1] + Kth * np.sin(e[2]))
        return u1, u2

    def rhs(t, s):
        u1, u2 = law(_body_error(s))
        return _robots(s, u_b - u1, 0.0 - u2, u_b, 0.0)

    t = np.arange(0.0, horizon + dt / 2, dt)
    sol = solve_ivp(rhs, (0.0, horizon), [0.2, 3.0, np.pi / 2, 0.0, 2.0, 0.0],
                    t_eval=t, rtol=1e-11, atol=1e-12, method="DOP853")
    e = np.array([_body_error(s) for s in sol.y.T]).T
    u1, u2 = np.array([law(ek) for ek in e.T]).T
    return t, e, u1, u2, u_b - u1, -u2


def test_compare_json_every_key(tmp_path, capsys):
    T, band = 1.0, 2.0
    assert main(["compare", "--scenario", "line", "--controller",
                 "kanayama", "--horizon", str(T), "--band", str(band), "--json",
                 "--out", str(tmp_path)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) == {"band", "rows", "figures"}
    assert data["band"] == band
    assert sorted(data["figures"]) == sorted(
        str(tmp_path / f"compare_line_{k}.png") for k in ("error", "paths"))
    for path in data["figures"]:
        assert (tmp_path / path).read_bytes()[:4] == b"\x89PNG"
    [row] = data["rows"]
    assert list(row) == ["scenario", "controller", *METRIC_NAMES]
    assert (row["scenario"], row["controller"]) == ("line", "kanayama")
    t, e, u1, u2, u_a, r_a = reference_kanayama(T)
    d = np.hypot(e[0], e[1])
    head = np.abs((e[2] + np.pi) % (2 * np.pi) - np.pi)
    # the initial distance is hypot(-1, 0.2) < 2 m and it then shrinks,
    # so within the 2 m band from the start
    expected = {
        "iae_position": trapezoid(d, t), "ise_position": trapezoid(d**2, t),
        "itae_position": trapezoid(t * d, t),
        "rms_position": np.sqrt(trapezoid(d**2, t) / T),
        "peak_position": d.max(), "final_position": d[-1],
        "settling_time": 0.0,
        "iae_heading": trapezoid(head, t), "ise_heading": trapezoid(head**2, t),
        "itae_heading": trapezoid(t * head, t),
        "control_effort": trapezoid(u1**2 + u2**2, t),
        "peak_u_a": np.abs(u_a).max(), "peak_r_a": np.abs(r_a).max()}
    for key, value in expected.items():
        assert row[key] == pytest.approx(value, rel=2e-4, abs=1e-9), key
    assert row["peak_position"] == pytest.approx(np.hypot(1.0, 0.2))


def test_compare_json_band_reaches_the_settling_time(capsys):
    # A band below the final error: never settles, null in JSON.
    assert main(["compare", "--scenario", "line", "--controller",
                 "kanayama", "--horizon", "0.2", "--band", "0.001",
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["band"] == 0.001 and data["figures"] == []
    assert data["rows"][0]["settling_time"] is None


def reference_paper_mrac(horizon, dt=0.01):
    """The paper's MRAC loop written out (Sec. 3-4, DESIGN's reading).

    With r = 0 and x_m(0) = 0 the reference model stays at rest, e = x
    (the posture error), K2 keeps its initial eye(2, 3), and with
    Am = diag(-10, -2, -50), Q = diag(100, 10, 10): P = diag(5, 2.5,
    0.1), B^T P = [[5, 0, 0], [0, 0, 0.1]], K1' = B^T P x x^T, u = -K1 x.
    """
    u_b, r_b = 2.0, 0.5
    BtP = np.array([[5.0, 0.0, 0.0], [0.0, 0.0, 0.1]])

    def rhs(t, s):
        K1 = s[6:].reshape(2, 3)
        x = _body_error(s)
        u = -K1 @ x
        return [*_robots(s, u_b - u[0], r_b - u[1], u_b, r_b),
                *np.outer(BtP @ x, x).ravel()]

    s0 = [0.2, 3.0, np.pi / 2, 0.0, 2.0, 0.0, *np.eye(2, 3).ravel()]
    sol = solve_ivp(rhs, (0.0, horizon), s0, t_eval=[horizon], rtol=1e-11, atol=1e-12,
                    method="DOP853")
    return _body_error(sol.y[:, -1]), sol.y[6:, -1].reshape(2, 3)


def test_paper_json_every_key(tmp_path, capsys):
    T = 3.0
    assert main(["paper", "--horizon", str(T), "--json", "--out",
                 str(tmp_path)]) == 0
    s = json.loads(capsys.readouterr().out)
    assert set(s) == {"horizon", "final_position_error",
                      "final_heading_error", "band", "settling_time", "K1",
                      "K2", "figures"}
    assert s["horizon"] == T and s["band"] == 0.05
    assert sorted(s["figures"]) == sorted(
        str(tmp_path / name)
        for name in ("fig3_paths.png", "fig4_postures.png", "gains.png"))
    e, K1 = reference_paper_mrac(T)
    assert s["final_position_error"] == pytest.approx(np.hypot(e[0], e[1]),
                                                      rel=1e-4)
    wrapped = (e[2] + np.pi) % (2 * np.pi) - np.pi
    assert s["final_heading_error"] == pytest.approx(wrapped, rel=1e-4,
                                                     abs=1e-7)
    # the package integrates at rtol 1e-6: agreement to ~1e-5
    np.testing.assert_allclose(s["K1"], K1, rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(s["K2"], np.eye(2, 3), atol=1e-12)
    # 3 s is too short to settle in 5 cm (the error is still > 5 cm)
    assert (s["settling_time"] is None) == (np.hypot(e[0], e[1]) >= 0.05)


def test_paper_json_digital_adds_the_sample_time(capsys):
    assert main(["paper", "--horizon", "0.5", "--json", "--sample-time",
                 "0.01"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["sample_time"] == 0.01 and s["figures"] == []
    assert set(s) == {"horizon", "final_position_error",
                      "final_heading_error", "band", "settling_time", "K1",
                      "K2", "figures", "sample_time"}
