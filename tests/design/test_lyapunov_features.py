"""The Lyapunov function with W, for both law forms (issue 9, item 8).

On random matched plants with a matched uncertainty W*^T phi(x), V never
increases and V(0) - V(T) equals the integral of e'Qe (the theorem
dV/dt = -e'Qe), the integral computed independently from the response.
"""

import control as ct
import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

import mrac_control as mc

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")


def random_matched_case(rng, n, m):
    """Return A, B, Am, Bm, K1*, K2* with A - B K1* = Am, B K2* = Bm."""
    M = rng.normal(size=(n, n))
    Am = -(M @ M.T + np.eye(n)) + 0.5 * (M - M.T)      # Hurwitz
    B = rng.normal(size=(n, m))
    K1s, K2s = rng.normal(size=(m, n)), rng.normal(size=(m, m))
    return Am + B @ K1s, B, Am, B @ K2s, K1s, K2s


@pytest.mark.parametrize("form", ["paper", "transpose"])
@pytest.mark.parametrize("n, m", [(2, 1), (3, 2)])
def test_V_decreases_by_the_integral_of_eQe(rng, form, n, m):
    A, B, Am, Bm, K1s, K2s = random_matched_case(rng, n, m)
    centers, width = rng.normal(size=(3, n)), 1.2
    feats = mc.rbf(centers, width, bias=True)
    Ws = rng.normal(size=(4, m))

    def phi(x):
        return np.append(np.exp(-np.sum((x - centers) ** 2, axis=1) / (2 * width ** 2)), 1.0)

    plant = ct.nlsys(lambda t, x, u, p: A @ x + B @ (u + Ws.T @ phi(x)),
                     lambda t, x, u, p: x, inputs=[f"u[{j}]" for j in range(m)],
                     outputs=[f"x[{i}]" for i in range(n)],
                     states=[f"x[{i}]" for i in range(n)], name="plant")
    source = ct.nlsys(None, lambda t, x, u, p: np.array(
        [np.sin(0.7 * t + j) + 0.5 * np.sin(2.3 * t) for j in range(m)]),
        inputs=0, outputs=[f"r[{j}]" for j in range(m)], name="source")
    Q = np.diag(rng.uniform(0.5, 2.0, size=n))
    P = mc.lyapunov_matrix(Am, Q)
    gx, gr, gw = 2.0, 0.5 * np.eye(m), np.diag(rng.uniform(1.0, 3.0, size=4))
    law = mc.adaptive_law(B, P, K1_0=np.zeros((m, n)), K2_0=np.zeros((m, m)),
                          gamma_x=gx, gamma_r=gr, features=feats, gamma_w=gw,
                          law_form=form)
    loop = ct.interconnect([source, plant, mc.reference_model(Am, Bm), law],
                           inputs=[], outputs=[f"x[{i}]" for i in range(n)]
                           + [f"xm[{i}]" for i in range(n)])
    x0 = mc.initial_state(loop, {"plant": rng.normal(size=n)})
    t = np.linspace(0.0, 8.0, 1601)
    resp = ct.input_output_response(loop, t, 0.0, x0, solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})
    V = mc.lyapunov_function(resp, B, P, K1s, K2s, gamma_x=gx, gamma_r=gr,
                             W_star=Ws, gamma_w=gw, law_form=form)
    x = np.array([resp.outputs[f"x[{i}]"] for i in range(n)])
    xm = np.array([resp.outputs[f"xm[{i}]"] for i in range(n)])
    e = x - xm
    eQe = np.einsum("it,ij,jt->t", e, Q, e)
    drop = V[0] - V
    integral = cumulative_trapezoid(eQe, t, initial=0.0)
    assert drop[-1] > 0.05 * V[0]            # the run does adapt
    assert np.all(np.diff(V) <= 1e-7 * V[0])
    np.testing.assert_allclose(drop, integral, atol=1e-3 * drop[-1])


def test_V_of_the_wrong_form_is_not_a_Lyapunov_function(rng):
    # The check can fail: V_paper along a transpose-form run does not
    # decrease by the integral of e'Qe when B'B != I.
    A, B, Am, Bm, K1s, K2s = random_matched_case(rng, 2, 1)
    B = 3.0 * B
    A, Bm = Am + B @ K1s, B @ K2s
    plant = ct.ss(A, B, np.eye(2), 0, inputs=["u[0]"], outputs=["x[0]", "x[1]"], name="plant")
    P = mc.lyapunov_matrix(Am, np.eye(2))
    law = mc.adaptive_law(B, P, K1_0=np.zeros((1, 2)), K2_0=np.zeros((1, 1)),
                          features="bias", law_form="transpose")
    loop = ct.interconnect([plant, mc.reference_model(Am, Bm), law], inputs=["r[0]"],
                           outputs=["x[0]", "x[1]", "xm[0]", "xm[1]"])
    t = np.linspace(0, 5, 1001)
    resp = ct.input_output_response(loop, t, np.sin(t), mc.initial_state(loop),
                                    solve_ivp_kwargs={"rtol": 1e-9, "atol": 1e-11})
    e = np.array([resp.outputs["x[0]"] - resp.outputs["xm[0]"], resp.outputs["x[1]"] - resp.outputs["xm[1]"]])
    integral = cumulative_trapezoid(np.sum(e * e, axis=0), t, initial=0)
    right = mc.lyapunov_function(resp, B, P, K1s, K2s, W_star=np.zeros((1, 1)), law_form="transpose")
    wrong = mc.lyapunov_function(resp, B, P, K1s, K2s, W_star=np.zeros((1, 1)), law_form="paper")
    np.testing.assert_allclose(right[0] - right, integral, atol=1e-3 * integral[-1])
    assert abs((wrong[0] - wrong[-1]) - integral[-1]) > 0.1 * integral[-1]


def test_lyapunov_function_rejects_a_response_without_W(rng):
    A, B, Am, Bm, K1s, K2s = random_matched_case(rng, 2, 1)
    plant = ct.ss(A, B, np.eye(2), 0, inputs=["u[0]"], outputs=["x[0]", "x[1]"], name="plant")
    law = mc.adaptive_law(B, np.eye(2), K2_0=np.zeros((1, 1)))
    loop = ct.interconnect([plant, mc.reference_model(Am, Bm), law], inputs=["r[0]"],
                           outputs=["x[0]", "x[1]", "xm[0]", "xm[1]"])
    resp = ct.input_output_response(loop, [0, 0.1], 0.0, mc.initial_state(loop))
    with pytest.raises(ValueError, match=r"response: needs one state W\[0,0\]"):
        mc.lyapunov_function(resp, B, np.eye(2), K1s, K2s, W_star=[[1.0]])
    with pytest.raises(ValueError, match="law_form: expected"):
        mc.lyapunov_function(resp, B, np.eye(2), K1s, K2s, law_form="x")
