"""The reference-model report of a matrix, against closed forms."""

import numpy as np
import pytest
import scipy.linalg

import mrac_control as mc

AM = np.array([[0.0, 1.0], [-4.0, -1.2]])     # wn = 2, zeta = 0.3


def test_report_of_a_bare_matrix_by_hand():
    Q = np.diag([1.0, 3.0])
    rep = mc.reference_model_report(AM, Q)
    np.testing.assert_allclose(rep.wn, [2.0, 2.0], rtol=1e-12)
    np.testing.assert_allclose(rep.damping, [0.3, 0.3], rtol=1e-12)
    np.testing.assert_allclose(sorted(rep.poles.imag),
                               [-np.sqrt(4 - 0.36), np.sqrt(4 - 0.36)], rtol=1e-12)
    np.testing.assert_allclose(rep.time_constants, [1 / 0.6, 1 / 0.6], rtol=1e-12)
    P = scipy.linalg.solve_continuous_lyapunov(AM.T, -Q)
    np.testing.assert_allclose(rep.P, P, rtol=1e-12)
    assert rep.decay_rate == pytest.approx(1.0 / np.linalg.eigvalsh(P).max())
    L = np.linalg.cholesky(P)
    M = np.linalg.solve(L, np.linalg.solve(L, Q).T)       # L^-1 Q L^-T
    assert rep.decay_rate_best == pytest.approx(np.linalg.eigvalsh(M).min())
    assert rep.dt is None


def test_report_table_columns_are_aligned():
    text = str(mc.reference_model_report(AM))
    lines = text.splitlines()
    assert lines[0] == "Reference model with 2 states"
    head, row1, row2 = lines[1:4]
    assert head.split() == ["pole", "wn", "[rad/s]", "damping", "tau", "[s]"]
    # right-justified columns: every row as long as the header
    assert len(row1) == len(head) == len(row2)
    assert row1.split()[1:] == ["2", "0.3", "1.667"]


def test_bounds_take_times_as_a_list():
    # V(t) <= V(0) exp(-alpha t), |e(t)| <= sqrt(kappa) |e(0)| exp(-alpha t / 2)
    rep = mc.reference_model_report(AM, np.diag([1.0, 3.0]))
    t = [0.0, 1.0, 2.5]
    alpha, kappa = rep.decay_rate, rep.condition_number
    np.testing.assert_allclose(rep.error_bound(t, 2.0),
                               2.0 * np.sqrt(kappa) * np.exp(-alpha * np.array(t) / 2),
                               rtol=1e-14)
    np.testing.assert_allclose(rep.V_bound(t, 3.0),
                               3.0 * np.exp(-alpha * np.array(t)), rtol=1e-14)
    P = rep.P
    assert kappa == pytest.approx(np.linalg.eigvalsh(P).max()
                                  / np.linalg.eigvalsh(P).min(), rel=1e-12)
