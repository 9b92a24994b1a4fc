"""Closed MRAC loop around a plant, after `control.create_statefbk_iosystem`."""

import control as ct
import numpy as np

from .._validation import (as_matrix, check_keywords, keywords_of,
                          refuse_timebase)
from ..blocks.law import adaptive_law
from ..blocks.modifications import refuse_removed_keywords
from ..design.matching import check_matching
from ..blocks.refmodel import lyapunov_matrix

__all__ = ["create_mrac_iosystem"]

#: Keywords of `create_mrac_iosystem` passed on to `control.interconnect`.
_INTERCONNECT_KEYWORDS = keywords_of(ct.interconnect, exclude=(
    "syslist", "connections")) + ["name", "inputs", "outputs", "states", "dt"]
#: Keywords of `adaptive_law` that `create_mrac_iosystem` sets itself.
_LAW_SET_HERE = ("B", "P", "K1_0", "K2_0", "gamma_x", "gamma_r", "A", "Am",
                 "Bm")


def _check_blocks(plant, refmodel, law_name):
    """Types, timebases and distinct block names of the loop."""
    if not isinstance(plant, ct.InputOutputSystem):
        raise TypeError(f"plant: expected a control IO system, got "
                        f"{type(plant).__name__}")
    if not isinstance(refmodel, ct.StateSpace):
        raise TypeError(f"refmodel: expected a control.StateSpace, got "
                        f"{type(refmodel).__name__}")
    for label, block in (("plant", plant), ("refmodel", refmodel)):
        if block.dt not in (0, None):
            raise ValueError(
                f"{label}: is discrete-time (dt = {block.dt}); this MRAC law "
                f"is continuous-time. Pass the continuous-time model (the "
                f"one control.sample_system was applied to); for a digital "
                f"controller see mrac_control.sampled_system")
    if not isinstance(law_name, str) or not law_name:
        raise TypeError(f"law_name: expected a non-empty str, got "
                        f"{law_name!r}")
    names = {"plant": plant.name, "refmodel": refmodel.name,
             "law_name": law_name}
    for a, b in (("plant", "refmodel"), ("plant", "law_name"),
                 ("refmodel", "law_name")):
        if names[a] == names[b]:
            raise ValueError(
                f"{a}: its block name {names[a]!r} is also the {b} block's; "
                f"the loop's blocks need distinct names (rename with "
                f"name=... when creating the block, or pass law_name=...)")


def _plant_signals(plant, n, state_signals, input_signals):
    """The plant's outputs that are its states, and its control inputs."""
    outputs, inputs = list(plant.output_labels), list(plant.input_labels)
    want_x = [f"x[{i}]" for i in range(n)]
    if state_signals is None:
        missing = [s for s in want_x if s not in outputs]
        if missing:
            raise ValueError(
                f"plant: outputs must be {want_x} (its full state), got "
                f"{outputs}; name them so, or map the plant's own names "
                f"with state_signals=[...] (e.g. state_signals="
                f"{outputs[:n]})")
        state_signals = want_x
    state_signals = _signal_list(state_signals, "state_signals", outputs,
                                 "outputs", n)
    if input_signals is None:
        want_u = [f"u[{j}]" for j in range(plant.ninputs)]
        if inputs != want_u:
            raise ValueError(
                f"plant: inputs must be {want_u}, got {inputs}; name them "
                f"so, or map them with input_signals=[...]")
        input_signals = want_u
    input_signals = _signal_list(input_signals, "input_signals", inputs,
                                 "inputs", None)
    return state_signals, input_signals


def _signal_list(signals, name, available, kind, size):
    if isinstance(signals, str) or not isinstance(signals, (list, tuple)):
        raise TypeError(f"{name}: expected a list of signal names, got "
                        f"{type(signals).__name__}")
    signals = list(signals)
    if size is not None and len(signals) != size:
        raise ValueError(f"{name}: expected {size} names (the reference "
                         f"model's states), got {len(signals)}")
    if not signals or len(set(signals)) != len(signals):
        raise ValueError(f"{name}: expected distinct names, got {signals}")
    for signal in signals:
        if signal not in available:
            raise ValueError(f"{name}: {signal!r} is not one of the plant's "
                             f"{kind} {available}")
    return signals


def _check_state_outputs(plant, state_signals, input_signals, declared):
    """State feedback needs the state: C = I, D = 0 on the fed-back rows."""
    outputs = list(plant.output_labels)
    rows = [outputs.index(s) for s in state_signals]
    if isinstance(plant, ct.StateSpace):
        for label in ("A", "B", "C", "D"):   # finite, not huge
            as_matrix(getattr(plant, label), f"plant.{label}")
        C, D = np.asarray(plant.C)[rows], np.asarray(plant.D)[rows]
        if plant.nstates != len(rows) or not np.allclose(
                C, np.eye(len(rows)), rtol=0, atol=1e-12):
            raise ValueError(
                f"plant: state feedback needs the state, but its outputs "
                f"{state_signals} are not its {plant.nstates} states (C must "
                f"be the identity), got C = {np.round(C, 6).tolist()}; give "
                f"the plant C = I, or use an output-feedback design")
        if np.any(D != 0):
            raise ValueError(
                f"plant: D must be zero on the outputs {state_signals}: a "
                f"feedthrough closes an algebraic loop through the law, got "
                f"D = {np.round(D, 6).tolist()}")
        return
    if not declared and list(plant.state_labels) != state_signals:
        raise ValueError(
            f"plant: its outputs {state_signals} are not named like its "
            f"states {list(plant.state_labels)}; state feedback needs the "
            f"state. Name the states so, or declare which outputs are the "
            f"states with state_signals=[...]")
    x, u = np.zeros(plant.nstates), np.zeros(plant.ninputs)
    try:
        y0 = np.asarray(plant.output(0.0, x, u), dtype=float)[rows]
        y1 = np.asarray(plant.output(0.0, x, u + 1.0), dtype=float)[rows]
    except (ArithmeticError, ValueError, TypeError):
        return  # the output function is not defined at rest: cannot tell
    if not np.allclose(y0, y1):
        raise ValueError(f"plant: its outputs {state_signals} depend on its "
                         f"inputs directly (a feedthrough D != 0), which "
                         f"closes an algebraic loop through the law")


def _check_loop_keywords(kwargs, law_options, refmodel):
    # the function's own keywords are listed too, for the close matches
    own = keywords_of(create_mrac_iosystem)
    check_keywords(kwargs, _INTERCONNECT_KEYWORDS + own, "create_mrac_iosystem")
    refuse_timebase(kwargs, "create_mrac_iosystem")
    if law_options is None:
        return {}
    if not isinstance(law_options, dict):
        raise TypeError(f"law_options: expected a dict, got "
                        f"{type(law_options).__name__}")
    refuse_removed_keywords(law_options, "adaptive_law (in law_options)")
    allowed = keywords_of(adaptive_law, exclude=_LAW_SET_HERE) + ["params"]
    check_keywords(law_options, [k for k in allowed if k not in (
        "name", "inputs", "outputs")], "law_options of create_mrac_iosystem")
    return dict(law_options)


def create_mrac_iosystem(plant, refmodel, Q=None, *, B=None, K1_0=None,
                         K2_0=None, gamma_x=None, gamma_r=None,
                         law_name="mrac", law_options=None,
                         state_signals=None, input_signals=None, **kwargs):
    """Create an MRAC law for a plant and the closed loop around it.

    The law (see `adaptive_law`) drives the plant so that its state
    follows the reference model:

    .. math::

        \\dot x = A x + B u, \\quad \\dot x_m = A_m x_m + B_m r, \\quad
        u = -K_1 x + K_2 r

    with P from :math:`A_m^T P + P A_m = -Q` (paper eq. 32).

    **The gains are states of the loop.** Simulate it with
    `mrac_control.simulate`, which starts the law at its initial gains
    (``mc.initial_state(law)``, i.e. `K1_0`, `K2_0`); a plain
    ``control.input_output_response(clsys, T, U)`` starts every gain at
    **zero** unless its ``X0`` says otherwise (see `initial_state`).

    Parameters
    ----------
    plant : control.InputOutputSystem
        Continuous-time plant whose outputs include its full state: a
        `control.StateSpace` with C = I and D = 0 on those outputs, or a
        nonlinear system whose outputs are named like its states (or are
        declared by `state_signals`). By default its inputs are ``u[j]``
        and its state outputs ``x[i]``.
    refmodel : control.StateSpace
        Reference model with inputs ``r[k]`` and outputs ``xm[i]``, for
        example from `reference_model`.
    Q : array_like, optional
        SPD weight of the Lyapunov equation. Default identity.
    B : array_like, optional
        Input matrix the law uses. Default ``plant.B`` (the columns of
        `input_signals`) for a `control.StateSpace` plant; required for a
        nonlinear plant.
    K1_0, K2_0 : array_like, optional
        Initial gains, see `adaptive_law`; default ``K2_0``: the first p
        columns of the identity.
    gamma_x, gamma_r : float or array_like, optional
        Learning rates, see `adaptive_law`.
    law_name : str, optional
        Name of the law block (default ``'mrac'``); its gain states are
        named ``<law_name>_K1[j,i]`` in the closed loop. The plant, the
        reference model and the law need distinct names.
    law_options : dict, optional
        Further keywords of `adaptive_law`, e.g. a robust modification
        ``{'modification': mc.e_modification(0.5)}``.
    state_signals : list of str, optional
        The plant's outputs that are its states x[0..n-1], in order, e.g.
        ``['y[0]', 'y[1]']`` for ``ct.ss(A, B, np.eye(2), 0)`` with
        python-control's default names. Default ``x[i]``. For a
        nonlinear plant this declares that these outputs are its states.
    input_signals : list of str, optional
        The plant's inputs the law drives, in the order of the columns of
        B. Default ``u[j]`` (all the plant's inputs).
    **kwargs
        Passed on to `control.interconnect`: ``name`` (default
        ``'mrac_loop'``), ``params``, ``inputs`` and ``outputs`` (names of
        the closed loop's inputs and outputs), ``inplist``, ``outlist``,
        ... An unknown keyword raises `TypeError` naming close matches.

    Returns
    -------
    law : control.NonlinearIOSystem
        The adaptive law; `initial_state` reads its initial state (the
        initial gains).
    clsys : control.InterconnectedSystem
        The closed loop with inputs ``r[k]`` and outputs ``x[i]``,
        ``xm[i]``, ``u[j]`` (whatever the plant's own names); states: the
        plant's, the reference model's, then the gains.

    Raises
    ------
    ValueError
        If the plant's outputs are not its states (C != I, D != 0, or
        misnamed), a block is discrete-time, block names clash, sizes do
        not agree, ``dt`` is given, or any argument fails the checks of
        `adaptive_law`.
    TypeError
        For an argument of the wrong type or an unknown keyword.

    Warns
    -----
    MatchingWarning
        When the plant is a `control.StateSpace` and no gains satisfy
        :math:`A - B K_1^* = A_m`, :math:`B K_2^* = B_m` (see
        `mrac_control.ideal_gains`): the loop is built and runs, but the
        Lyapunov proof of Sec. 3 does not apply. This is the case of the
        paper's own TWR example (row 2, :doc:`/paper_reading`);
        `mrac_control.matched_reference_model` gives a matched model.

    Examples
    --------
    >>> plant = ct.ss([[0, 1], [0, -1]], [[0], [16]], np.eye(2), 0)
    >>> ref = mc.reference_model([[0, 1], [-4, -4]], [[0], [4]])
    >>> law, clsys = mc.create_mrac_iosystem(
    ...     plant, ref, state_signals=['y[0]', 'y[1]'],
    ...     input_signals=['u[0]'])
    >>> resp = mc.simulate(clsys, np.linspace(0, 10, 101), 1.0)
    """
    _check_blocks(plant, refmodel, law_name)
    law_options = _check_loop_keywords(kwargs, law_options, refmodel)
    if (law_options or {}).get("dt") not in (None, 0):
        raise ValueError("law_options: 'dt' would make the law discrete in a "
                         "continuous loop; for a sampled loop see "
                         "mrac_control.sampled_system")
    n = refmodel.nstates
    want_xm = [f"xm[{i}]" for i in range(n)]
    want_r = [f"r[{k}]" for k in range(refmodel.ninputs)]
    if (list(refmodel.output_labels) != want_xm
            or list(refmodel.input_labels) != want_r):
        raise ValueError(f"refmodel: inputs must be {want_r} and outputs "
                         f"{want_xm}, got {list(refmodel.input_labels)} and "
                         f"{list(refmodel.output_labels)}")
    declared = state_signals is not None
    xs, us = _plant_signals(plant, n, state_signals, input_signals)
    clash = sorted(set(xs + us) & set(want_xm + want_r))
    if clash:
        raise ValueError(f"plant: its signals {clash} clash with the "
                         f"reference model's; rename them")
    _check_state_outputs(plant, xs, us, declared)
    if B is None:
        if not isinstance(plant, ct.StateSpace):
            raise ValueError("B: required when the plant is not a "
                             "control.StateSpace")
        inputs = list(plant.input_labels)
        B = np.asarray(plant.B)[:, [inputs.index(u) for u in us]]
    B = as_matrix(B, "B", shape=(n, len(us)))
    P = lyapunov_matrix(refmodel.A, np.eye(n) if Q is None else Q)
    if isinstance(plant, ct.StateSpace):
        check_matching(plant.A, B, refmodel.A, refmodel.B, stacklevel=2)
    p = refmodel.ninputs
    if K2_0 is None:
        K2_0 = np.eye(B.shape[1], p)
    law = adaptive_law(B, P, K1_0=K1_0, K2_0=K2_0, gamma_x=gamma_x,
                       gamma_r=gamma_r, name=law_name,
                       inputs=xs + want_xm + want_r, outputs=us,
                       **law_options)
    if law.ninputs != 2 * n + p:
        raise ValueError(f"K2_0: must have {p} columns (the reference "
                         f"model's inputs), got {law.ninputs - 2 * n}")
    kwargs.setdefault("name", "mrac_loop")
    kwargs.setdefault("inplist", want_r)
    kwargs.setdefault("outlist", xs + want_xm + us)
    kwargs.setdefault("inputs", want_r)
    kwargs.setdefault("outputs", [f"x[{i}]" for i in range(n)] + want_xm
                      + [f"u[{j}]" for j in range(len(us))])
    clsys = ct.interconnect([plant, refmodel, law], **kwargs)
    return law, clsys
