"""The MRAC adaptive law as an IO system whose states are the gains."""

import numpy as np
import scipy.linalg

from .._validation import (as_learning_rate, as_matrix, as_square_matrix,
                          check_full_column_rank, check_hurwitz, check_spd,
                          check_system_keywords)
from .concurrent import check_concurrent, concurrent_kernel
from .features import resolve_features
from .gain_packing import gain_labels, pack_gains
from ..kernel.kernel import Kernel, kernel_system
from ..kernel.law_equations import LAW_LAYOUT, law_output, law_update
from .discrete import discretize_law
from ..design.matching import check_matching
from .modifications import (as_modification, kernel_modification,
                            refuse_removed_keywords)
from .shl import shl_initial_V, shl_kernel

__all__ = ["adaptive_law", "LAW_FORMS", "law_error_gain", "adaptation_inputs"]

#: Forms of the law's error signal s, see `adaptive_law`.
LAW_FORMS = ("paper", "transpose")


def law_error_gain(B, P, law_form="paper"):
    """Return S of the law's error signal s = S e.

    ``'paper'``: :math:`S = (B^T B)^{-1} B^T P` (eqs. 39, 41);
    ``'transpose'``: :math:`S = B^T P` (Lavretsky & Wise; Ioannou & Sun).
    """
    if law_form not in LAW_FORMS:
        raise ValueError(f"law_form: expected one of {LAW_FORMS}, got "
                         f"{law_form!r}")
    S = B.T @ P if law_form == "transpose" else \
        np.linalg.solve(B.T @ B, B.T) @ P
    try:
        return as_matrix(S, "law_gain")
    except ValueError as exc:     # B and P are fine, their S is not
        what = str(exc).split(": ", 1)[-1]
        raise ValueError(f"B: with P it gives the law's error gain S "
                         f"({law_form!r} form), and S: {what}") from None


def adaptive_law(B, P, *, K1_0=None, K2_0=None, gamma_x=None, gamma_r=None,
                 A=None, Am=None, Bm=None, modification=None, features=None,
                 gamma_w=None, W_0=None, law_form="paper", adapt_input=False,
                 concurrent_learning=None, dt=None, discretization=None,
                 **kwargs):
    """Create the MRAC adaptive law (paper eqs. 22, 39, 41-43).

    The law outputs the control and integrates its gains:

    .. math::

        u &= -K_1 x + K_2 r - W^T \\phi(x) \\\\
        \\dot K_1 &= s\\, x^T \\Gamma_x, \\qquad
        \\dot K_2 = -s\\, r^T \\Gamma_r, \\qquad
        \\dot W = \\Gamma_w \\phi(x)\\, s^T, \\\\
        s &= (B^T B)^{-1} B^T P e \\ \\ (\\text{paper}) \\quad \\text{or}
        \\quad s = B^T P e \\ \\ (\\text{transpose}),
        \\qquad e = x - x_m

    Without features (the default) W is absent; with
    :math:`\\Gamma_x = I`, :math:`\\Gamma_r = I` (the defaults) and
    ``law_form='paper'`` this is exactly the paper's law; the learning
    rates, the features and the textbook form are additions of ours.

    **The two forms.** The paper divides by :math:`B^T B`; the
    textbooks (Lavretsky & Wise 2013, Ioannou & Sun 1996) and Simulink's
    MRAC block use :math:`s = B^T P e`. They differ by the factor
    :math:`(B^T B)^{-1}`: for a DC motor with B = [0; 16] the paper's
    form adapts 256 times more slowly. Each has its Lyapunov function,
    with :math:`\\Delta\\Theta = \\Theta - \\Theta^*`:

    .. math::

        V_\\text{paper} = e^T P e + \\operatorname{tr}(B^T B\\,
            \\Delta\\Theta\\, \\Gamma^{-1} \\Delta\\Theta^T), \\qquad
        V_\\text{transpose} = e^T P e + \\operatorname{tr}(
            \\Delta\\Theta\\, \\Gamma^{-1} \\Delta\\Theta^T),

    and for a matched plant :math:`\\dot V = -e^T Q e` for both.

    A robust `modification`, one object with its parameters
    (``modification=mc.sigma_modification(0.1)``), replaces the gain
    derivative
    (`mrac_control.blocks.modifications`); with the stacked gains
    :math:`\\Theta = [K_1\\; K_2\\; W^T]`, :math:`\\bar\\phi = [x; -r;
    \\phi]` and :math:`\\Gamma = \\operatorname{blkdiag}(\\Gamma_x,
    \\Gamma_r, \\Gamma_w)`:

    .. math::

        \\text{sigma:} \\quad \\dot\\Theta &= (s \\bar\\phi^T - \\sigma
            \\Theta) \\Gamma \\\\
        \\text{e:} \\quad \\dot\\Theta &= (s \\bar\\phi^T - \\sigma \\|s\\|
            \\Theta) \\Gamma \\\\
        \\text{deadzone:} \\quad \\dot\\Theta &= \\max(0, 1 - d/\\|e\\|)
            \\, s \\bar\\phi^T \\Gamma

    and `mrac_control.projection` keeps each row of :math:`\\Theta` in
    the ball of radius ``bound`` (see
    `mrac_control.blocks.modifications.Projection`).

    Parameters
    ----------
    B : array_like, (n, m)
        Plant input matrix; must have full column rank.
    P : array_like, (n, n)
        Symmetric positive definite solution of the Lyapunov equation,
        see `lyapunov_matrix`.
    K1_0 : array_like, (m, n), optional
        Initial feedback gain. Default ``numpy.eye(m, n)``.
    K2_0 : array_like, (m, p), optional
        Initial feedforward gain; its column count sets the number p of
        reference inputs. Default ``numpy.eye(m, n)`` (p = n).
    gamma_x : float or array_like (n, n), optional
        Learning rate of K1: a positive scalar or an SPD matrix.
        Default identity.
    gamma_r : float or array_like (p, p), optional
        Learning rate of K2. Default identity.
    A, Am, Bm : array_like, optional
        Plant state matrix and reference model. When given (all three),
        the matching conditions :math:`A - B K_1^* = A_m`,
        :math:`B K_2^* = B_m` are checked with
        `mrac_control.ideal_gains` and a `mrac_control.MatchingWarning`
        is issued when they fail; Am must be Hurwitz (else a
        `ValueError` naming ``Am`` and its unstable eigenvalues). They do
        not change the law.
    modification : None or Modification, optional
        None (default): the unmodified law. Else one object with its
        parameters: `mrac_control.sigma_modification` ``(sigma)``
        (Ioannou & Kokotovic 1983), `mrac_control.e_modification`
        ``(sigma)`` (Narendra & Annaswamy 1987),
        `mrac_control.projection` ``(bound, epsilon=0.1)`` (Pomet &
        Praly 1992; Lavretsky & Wise 2013; the initial gains must lie
        inside the bound) or `mrac_control.dead_zone` ``(width)``
        (Peterson & Narendra 1982).
    features : None, str or Features, optional
        Uncertainty features phi of the adaptive term
        :math:`u_{ad} = W^T \\phi`: ``'bias'`` (phi = 1), ``'states'``
        (phi = x), `mrac_control.rbf`, `mrac_control.external_features`
        (inputs ``phi[k]``), `mrac_control.custom_features` or
        `mrac_control.shl` (a neural network whose hidden layer V
        adapts too: states ``V[i,k]`` after W, parameters ``gamma_v``,
        ``shl_kappa``; see `mrac_control.shl`). Default None: no W.
    gamma_w : float or array_like (q, q), optional
        Learning rate of W. Default identity.
    W_0 : array_like, (q, m), optional
        Initial W. Default zeros.
    law_form : {'paper', 'transpose'}, optional
        The error signal s, see above. Default ``'paper'``.
    adapt_input : bool or 'outward', optional
        True: add an input ``adapt`` (last); the gain derivatives are
        multiplied by it (1 adapts, 0 freezes every gain). ``'outward'``:
        add inputs ``clip[j]`` (last), the signed fraction (-1 to 1) by
        which each output u_j is clipped downstream (positive above its
        upper limit); the gains of u_j (row j of K1, K2 and column j of
        W) then adapt at ``1 - abs(clip[j])`` of their rate wherever that rate
        would push u_j further out, and fully where it brings u_j back
        (`mrac_control.kernel.law_equations.hold_outward`): conditional
        integration for an adaptive law. Default False.
    concurrent_learning : ConcurrentLearning, optional
        Settings from `mrac_control.concurrent_learning`: the law adds
        the error of its gains on a history stack of recorded points
        (parameter ``cl_stack``, empty by default, filled by
        `mrac_control.simulate`; see
        `mrac_control.blocks.concurrent`); the law declares the settings
        and B in its `mrac_control.block_info` (``concurrent_learning``,
        ``input_matrix``). Default None.
    dt : float, optional
        Sample time Ts > 0: return the sampled law of
        `mrac_control.blocks.discrete.discretize_law` (python-control's ``dt``).
        Default None: continuous time. 0 is python-control's continuous
        time base (as in ``ct.ss(..., dt=0)``) and means the same as
        None (with a `discretization` it is refused: that needs a
        sample time).
    discretization : {'euler', 'trapezoidal'}, optional
        Rule of the sampled gain update (default ``'euler'``); see
        `mrac_control.blocks.discrete.DISCRETIZATIONS`. Needs `dt`.
    **kwargs
        Passed on to `control.nlsys`. Defaults: ``name='mrac'``, inputs
        ``x[i]``, ``xm[i]``, ``r[k]`` (then ``phi[k]``, ``adapt`` or
        ``clip[j]``),
        outputs ``u[j]`` (then ``u_ad[j]`` with features), states
        ``K1[j,i]``, ``K2[j,k]`` (then ``W[k,j]``), row-major.

    Returns
    -------
    control.NonlinearIOSystem
        The law. Its parameters (``law.params``, changeable with
        ``input_output_response(..., params=...)``) are ``law_gain``
        (S), ``gamma_x``, ``gamma_r``, ``modification`` and, with
        features, ``gamma_w``.
        Its declared initial state, `mrac_control.initial_state` of the
        law, is the packed ``[K1_0.ravel(), K2_0.ravel(), W_0.ravel()]``
        (then V_0 with ``shl`` features): `mrac_control.simulate` starts
        the law there (python-control starts every state at 0 unless
        ``X0`` says otherwise); `mrac_control.blocks.gain_packing.unpack_gains`
        undoes the packing. It declares every state a gain
        (`mrac_control.gain_layout`) and their matrices, ``K1`` (m x n),
        ``K2`` (m x p), then ``W`` and ``V``
        (``block_info(law)['gain_matrices']``), so the readers of the
        gains find them under any state names.

    Raises
    ------
    ValueError
        If `B` is rank deficient, `P` is not SPD, `Am` (given) is not
        Hurwitz, a gain or learning rate
        has the wrong shape, or an entry is not finite; if the
        initial gains lie outside a projection bound; for unknown
        features or law forms.
    TypeError
        If `modification` is not None or a `Modification` (a name is
        refused with the factory to call), or a keyword the law no
        longer takes (``sigma``, ``bound``, ``epsilon``, ``width``) is
        given: the message says what to pass instead.

    Notes
    -----
    The gains are states, so they appear in a response as
    ``<name>_K1[j,i]``; `mrac_control.blocks.gains.gain_trajectories` returns
    them as arrays. The equations are `mrac_control.kernel.law_equations`'s, the
    functions the fast paths compile.
    """
    refuse_removed_keywords(kwargs, "adaptive_law")
    check_system_keywords(kwargs, adaptive_law)
    B = as_matrix(B, "B")
    n, m = B.shape
    check_full_column_rank(B, "B")
    P = as_matrix(P, "P", shape=(n, n))
    check_spd(P, "P")
    if A is not None or Am is not None or Bm is not None:
        if A is None or Am is None or Bm is None:
            raise ValueError("A, Am, Bm: give all three to check the "
                             "matching condition, or none")
        # a reference model that diverges is no model to follow: the
        # matching residuals say nothing about it, so refuse it first
        check_hurwitz(as_square_matrix(Am, "Am"), "Am")
        check_matching(A, B, Am, Bm, stacklevel=2)
    K1_0 = np.eye(m, n) if K1_0 is None else as_matrix(K1_0, "K1_0", (m, n))
    K2_0 = np.eye(m, n) if K2_0 is None else as_matrix(K2_0, "K2_0", (m, None))
    p = K2_0.shape[1]
    feats = resolve_features(features, n)
    q = 0 if feats is None else feats.q
    if feats is None and (gamma_w is not None or W_0 is not None):
        raise ValueError("gamma_w, W_0: given without features")
    W_0 = np.zeros((q, m)) if W_0 is None else as_matrix(W_0, "W_0", (q, m))
    if not (isinstance(adapt_input, bool) or (
            isinstance(adapt_input, str) and adapt_input == "outward")):
        raise TypeError(f"adapt_input: expected a bool or 'outward', got "
                        f"{adapt_input!r}")
    modification = as_modification(modification)
    if modification is not None:
        modification.check_gains(np.hstack([K1_0, K2_0, W_0.T]))
    params = {"law_gain": law_error_gain(B, P, law_form),
              "gamma_x": as_learning_rate(gamma_x, "gamma_x", n),
              "gamma_r": as_learning_rate(gamma_r, "gamma_r", p),
              "modification": modification}
    if q:
        params["gamma_w"] = as_learning_rate(gamma_w, "gamma_w", q)
    kernel = _law_kernel(feats, n, m, p, q, adapt_input)
    shl_net = feats is not None and feats.kind == "shl"
    if shl_net:
        kernel = shl_kernel(kernel, feats)
        params.update(gamma_v=feats.gamma_v, shl_kappa=feats.kappa)
    if concurrent_learning is not None and shl_net:
        raise ValueError("concurrent_learning: not available with shl "
                         "features")
    if concurrent_learning is not None:
        check_concurrent(concurrent_learning, n, p)
        kernel = concurrent_kernel(kernel, concurrent_learning, n + p + q, m)
        params.update(cl_stack=None, cl_gain=concurrent_learning.gain)
    kernel.pack(params, 0.0)  # the defaults must pack

    inputs = ([f"x[{i}]" for i in range(n)] + [f"xm[{i}]" for i in range(n)]
              + [f"r[{k}]" for k in range(p)])
    if feats is not None and feats.kind == "external":
        inputs += [f"phi[{k}]" for k in range(q)]
    inputs += adaptation_inputs(adapt_input, m)
    outputs = [f"u[{j}]" for j in range(m)]
    if q:
        outputs += [f"u_ad[{j}]" for j in range(m)]
    states = gain_labels(m, n, p) + [f"W[{k},{j}]" for k in range(q)
                                     for j in range(m)]
    if shl_net:
        states += [f"V[{i},{k}]" for i in range(n + 1)
                   for k in range(feats.hidden)]
    kwargs.setdefault("name", "mrac")
    kwargs.setdefault("inputs", inputs)
    kwargs.setdefault("outputs", outputs)
    kwargs.setdefault("states", states)
    start = np.concatenate([pack_gains(K1_0, K2_0), np.ravel(W_0)] + (
        [np.ravel(shl_initial_V(feats, n))] if shl_net else []))
    info = {"gain_matrices": (("K1", m, n), ("K2", m, p))
            + ((("W", q, m),) if q else ())
            + ((("V", n + 1, feats.hidden),) if shl_net else ())}
    if concurrent_learning is not None:
        info.update(concurrent_learning=concurrent_learning, input_matrix=B)
    law = kernel_system(kernel, params, gains=True, initial_state=start,
                        info=info, **kwargs)
    return discretize_law(law, dt, discretization)


_ADAPT_CODE = {False: "none", True: "switch", "outward": "outward"}


def adaptation_inputs(adapt_input, m):
    """The labels of a law's adaptation inputs (see `adaptive_law`).

    Parameters
    ----------
    adapt_input : bool or 'outward'
    m : int
        The number of the law's outputs.

    Returns
    -------
    list of str
        ``[]``, ``['adapt']`` or ``['clip[0]', ..., 'clip[m-1]']``.
    """
    if adapt_input == "outward":
        return [f"clip[{j}]" for j in range(m)]
    return ["adapt"] if adapt_input else []


def _law_kernel(feats, n, m, p, q, adapt_input):
    """Return the law's `Kernel` for its (fixed) sizes and features."""
    centers = () if feats is None or feats.centers is None else feats.centers
    nc = len(centers)
    inv_two_width2 = (0.0 if feats is None or feats.width is None
                      else 1.0 / (2.0 * feats.width ** 2))
    code = 0 if feats is None else feats.code

    def values(params, horizon):
        S = as_matrix(params["law_gain"], "law_gain", (m, n))
        gamma = scipy.linalg.block_diag(
            as_learning_rate(params["gamma_x"], "gamma_x", n),
            as_learning_rate(params["gamma_r"], "gamma_r", p),
            *([as_learning_rate(params["gamma_w"], "gamma_w", q)] if q
              else []))
        mod, mod_1, mod_2 = kernel_modification(
            as_modification(params.get("modification")))
        return dict(n=n, m=m, p=p, q=q, feature=code, modification=mod,
                    mod_1=mod_1, mod_2=mod_2,
                    adapt_input=_ADAPT_CODE[adapt_input],
                    S=S, gamma=gamma, centers=centers, nc=nc,
                    inv_two_width2=inv_two_width2,
                    rbf_bias=False if feats is None else feats.bias)

    pack = LAW_LAYOUT.packing(values)
    if feats is None or feats.kind != "custom":
        return Kernel(law_update, law_output, pack)
    func, at = feats.func, 2 * n + p

    def with_phi(x_in):
        # Custom features enter the kernel as external ones.
        phi = np.asarray(func(np.array(x_in[:n])), dtype=float).reshape(-1)
        if phi.size != q or not np.all(np.isfinite(phi)):
            raise ValueError(f"features: the callable must return {q} "
                             f"finite numbers, got {phi.tolist()}")
        return np.concatenate([x_in[:at], phi, x_in[at:]])

    return Kernel(lambda t, x, u, th, dx: law_update(t, x, with_phi(u), th, dx),
                  lambda t, x, u, th, y: law_output(t, x, with_phi(u), th, y),
                  pack, jit=False)
