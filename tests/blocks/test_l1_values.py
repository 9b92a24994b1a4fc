"""The L1 predictor's documented parameters (Lyapunov weight, defaults)."""

import numpy as np
import pytest
import scipy.linalg

from mrac_control.blocks.l1 import l1_predictor

pytestmark = pytest.mark.filterwarnings("ignore:Unused output")

AM = np.array([[0.0, 1.0], [-1.0, -1.4]])
B = np.array([[0.0, 1.0], [1.0, 0.5]])       # two inputs


def test_predictor_parameters_and_their_defaults():
    Q = np.diag([2.0, 5.0])
    pred = l1_predictor(AM, B, gamma=50.0, bound=3.0, Q=Q)
    np.testing.assert_allclose(pred.params["l1_P"],
                               scipy.linalg.solve_continuous_lyapunov(AM.T, -Q),
                               rtol=1e-12)
    assert pred.params["l1_gamma"] == 50.0 and pred.params["l1_bound"] == 3.0
    default = l1_predictor(AM, B, gamma=50.0, bound=3.0)
    np.testing.assert_allclose(default.params["l1_P"],
                               scipy.linalg.solve_continuous_lyapunov(
                                   AM.T, -np.eye(2)), rtol=1e-12)
    assert default.params["l1_epsilon"] == 0.1
    assert default.name == "predictor"
    with pytest.raises(ValueError, match="^gamma: must be > 0"):
        l1_predictor(AM, B, gamma=0.0, bound=3.0)
    with pytest.raises(ValueError, match="^Am: not Hurwitz"):
        l1_predictor(-AM, B, gamma=1.0, bound=3.0)


def test_predictor_follows_the_model_with_zero_estimates():
    # Omega = 0: eta_hat = 0 and xhat' = Am xhat + B u (the first n states)
    pred = l1_predictor(AM, B, gamma=50.0, bound=3.0)
    n, m = 2, 2
    xh = np.array([0.3, -0.2])
    z = np.concatenate([xh, np.zeros(pred.nstates - n)])
    x, u = np.array([0.1, 0.4]), np.array([0.5, -1.0])
    v = np.concatenate([x, u])
    np.testing.assert_allclose(pred.dynamics(0.0, z, v)[:n], AM @ xh + B @ u,
                               rtol=1e-13)
    np.testing.assert_allclose(pred.output(0.0, z, v)[:m + n],
                               np.concatenate([np.zeros(m), xh]), atol=1e-15)
