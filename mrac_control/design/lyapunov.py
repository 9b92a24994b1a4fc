"""The Lyapunov function of the MRAC proof, evaluated along a response."""

import numpy as np

from .._validation import as_learning_rate, as_matrix
from ..blocks.gains import gain_trajectories

__all__ = ["lyapunov_function"]


def lyapunov_function(response, B, P, K1_star, K2_star, *, law=None,
                      gamma_x=None, gamma_r=None, x="x", xm="xm",
                      W_star=None, gamma_w=None, law_form="paper"):
    """Evaluate the Lyapunov function of Sec. 3 along a response.

    .. math::

        V = e^T P e + \\mathrm{tr}(\\tilde A \\Gamma_x^{-1} \\tilde A^T)
            + \\mathrm{tr}(\\tilde B \\Gamma_r^{-1} \\tilde B^T),
        \\quad \\tilde A = B (K_1^* - K_1),\\ \\tilde B = B (K_2 - K_2^*)

    With identity learning rates this is the paper's eq. 29
    (:math:`\\tilde A = A - B K_1 - A_m`, :math:`\\tilde B = B K_2 - B_m`
    when the matching conditions hold). When the reference model is
    matched, :math:`\\dot V = -e^T Q e \\le 0`.

    With features (`W_star` given) V adds the term of W; in the stacked
    notation of `adaptive_law`, :math:`\\Delta\\Theta = [K_1 - K_1^*,\\;
    K_2 - K_2^*,\\; (W - W^*)^T]`, the two law forms have

    .. math::

        V_\\text{paper} = e^T P e + \\operatorname{tr}(B^T B\\,
            \\Delta\\Theta\\, \\Gamma^{-1} \\Delta\\Theta^T), \\qquad
        V_\\text{transpose} = e^T P e + \\operatorname{tr}(
            \\Delta\\Theta\\, \\Gamma^{-1} \\Delta\\Theta^T)

    (the first is the expression above), both with
    :math:`\\dot V = -e^T Q e` for a plant
    :math:`\\dot x = A x + B (u + W^{*T} \\phi(x))` with matched
    :math:`A - B K_1^* = A_m`, :math:`B K_2^* = B_m`.

    Parameters
    ----------
    response : control.TimeResponseData
        Response with outputs ``x[i]`` and ``xm[i]`` and the gain
        states.
    B, P : array_like
        The plant input matrix and Lyapunov matrix of the law.
    K1_star, K2_star : array_like
        The ideal gains (see `ideal_gains`).
    law : str, optional
        Name of the law block if the response holds several.
    gamma_x, gamma_r : float or array_like, optional
        The learning rates the law used (default identity).
    x, xm : str, optional
        Base names of the plant-state and model-state signals.
    W_star : array_like, (q, m), optional
        True uncertainty weights; the response must hold the law's
        states ``W[k,j]``. Default None: no W term.
    gamma_w : float or array_like (q, q), optional
        Learning rate of W (default identity).
    law_form : {'paper', 'transpose'}, optional
        The law's form (see `adaptive_law`). Default ``'paper'``.

    Returns
    -------
    ndarray
        V at each time of the response.
    """
    K1, K2 = gain_trajectories(response, law)
    m, n, ntime = K1.shape
    p = K2.shape[1]
    B = as_matrix(B, "B", shape=(n, m))
    P = as_matrix(P, "P", shape=(n, n))
    K1_star = as_matrix(K1_star, "K1_star", shape=(m, n))
    K2_star = as_matrix(K2_star, "K2_star", shape=(m, p))
    gx_inv = np.linalg.inv(as_learning_rate(gamma_x, "gamma_x", n))
    gr_inv = np.linalg.inv(as_learning_rate(gamma_r, "gamma_r", p))

    def signal(base, size):
        labels = [f"{base}[{i}]" for i in range(size)]
        missing = [name for name in labels if name not in response.output_labels]
        if missing:
            raise ValueError(f"response: has no output {missing[0]!r}")
        return np.array([np.asarray(response.outputs[name]) for name in labels])

    e = signal(x, n) - signal(xm, n)
    V = np.einsum("it,ij,jt->t", e, P, e)
    dK1 = K1_star[:, :, None] - K1
    dK2 = K2 - K2_star[:, :, None]
    At = np.einsum("ij,jkt->ikt", B, dK1)
    Bt = np.einsum("ij,jkt->ikt", B, dK2)
    if law_form == "transpose":
        At, Bt = dK1, dK2
    elif law_form != "paper":
        raise ValueError(f"law_form: expected 'paper' or 'transpose', got "
                         f"{law_form!r}")
    V += np.einsum("ikt,kl,ilt->t", At, gx_inv, At)
    V += np.einsum("ikt,kl,ilt->t", Bt, gr_inv, Bt)
    if W_star is not None:
        V += _w_term(response, law, B, as_matrix(W_star, "W_star", (None, m)),
                     gamma_w, law_form)
    return V


def _w_term(response, law, B, W_star, gamma_w, law_form):
    """Return tr(M dW^T Gw^-1 dW) over time, M = B'B or I."""
    q, m = W_star.shape
    prefix = "" if law is None else f"{law}_"
    labels = list(response.state_labels)
    rows = []
    for k in range(q):
        for j in range(m):
            hits = [i for i, lab in enumerate(labels)
                    if lab == f"{prefix}W[{k},{j}]"
                    or (law is None and lab.endswith(f"_W[{k},{j}]"))]
            if len(hits) != 1:
                raise ValueError(f"response: needs one state W[{k},{j}] of "
                                 f"the law, found {len(hits)}")
            rows.append(hits[0])
    W = np.asarray(response.states)[rows].reshape(q, m, -1)
    dW = W - W_star[:, :, None]
    M = np.eye(m) if law_form == "transpose" else B.T @ B
    gw_inv = np.linalg.inv(as_learning_rate(gamma_w, "gamma_w", q))
    return np.einsum("kjt,kl,lit,ij->t", dW, gw_inv, dW, M)
