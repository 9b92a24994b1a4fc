"""Naming, packing and extraction of the adaptive gains.

The adaptive law stores K1 (m x n) and K2 (m x p) as states named
``K1[j,i]`` and ``K2[j,k]``, row-major. Inside an interconnected system
python-control prefixes them with the block name, e.g. ``mrac_K1[0,0]``.
A block declares which of its states are gains and where its states
start when it is built (``gains=`` and ``initial_state=`` of
`mrac_control.kernel.kernel_system`), and any other fact about it that
is not a parameter (``info=``); `gain_layout`, `initial_state` and
`block_info` read the declarations, of a block or of a loop block by
block. Declared there, not set as attributes, they survive copies.
"""

import re

import control as ct
import numpy as np

from .._validation import as_vector

__all__ = ["gain_labels", "pack_gains", "unpack_gains", "gain_trajectories",
           "gain_layout", "initial_state", "block_info"]


def gain_layout(sys):
    """Return which states of a system are adaptive gains.

    Each law declares its gains when it is built (``gains=`` of
    `mrac_control.kernel.kernel_system`): K1, K2, W and V of
    `adaptive_law`, theta of `mit_rule_law`, the estimates of
    `indirect_adaptive_law`, Omega of `l1_adaptive_law`. A sampled law
    keeps its layout. The divergence guards (``gain_bound``) watch
    exactly these states, on every engine.

    Parameters
    ----------
    sys : control.InputOutputSystem
        A block or an interconnected system (searched block by block).

    Returns
    -------
    ndarray of bool
        One flag per entry of ``sys.state_labels``.

    Examples
    --------
    >>> law = mc.mit_rule_law(am=2.0, gamma=1.0)
    >>> [s for s, g in zip(law.state_labels, mc.gain_layout(law)) if g]
    ['theta1', 'theta2']
    """
    if not isinstance(sys, ct.InputOutputSystem):
        raise TypeError(f"sys: expected a control IO system, got "
                        f"{type(sys).__name__}")
    if isinstance(sys, ct.InterconnectedSystem):
        flags = np.zeros(sys.nstates, dtype=bool)
        for block, offset in zip(sys.syslist, sys.state_offset):
            flags[offset:offset + block.nstates] = gain_layout(block)
        return flags
    declared = getattr(getattr(sys, "updfcn", None), "gain_flags", None)
    if declared is None or len(declared) != sys.nstates:
        return np.zeros(sys.nstates, dtype=bool)
    return np.array(declared, dtype=bool)


def initial_state(sys, values=None):
    """Return where a block's states start, or a loop's, by block.

    A block starts at the initial state it declares (``initial_state=``
    of `mrac_control.kernel.kernel_system`: `adaptive_law` its initial
    gains K1_0, K2_0, W_0, `mit_rule_law` [0, 0, theta_0],
    `indirect_adaptive_law` [A_0, B_0, 0]; a sampled law keeps its
    law's), any other block at zero. An interconnected system stacks its
    blocks' (nested ones by the same rule) unless `values` says
    otherwise.

    Parameters
    ----------
    sys : control.NonlinearIOSystem or control.StateSpace
        A block, or the interconnected system to simulate.
    values : dict, optional
        Maps a subsystem name to the initial state of that subsystem
        (array_like of its state size); only for an interconnected
        system.

    Returns
    -------
    ndarray
        The initial state, in the order of ``sys.state_labels``.

    Raises
    ------
    ValueError
        If a name is not a subsystem with states, or a vector has the
        wrong size.
    TypeError
        If `sys` is not a system with a state (e.g. a transfer
        function), or `values` is not a dict or is given for a single
        block.

    Examples
    --------
    >>> law = mc.mit_rule_law(am=2.0, gamma=1.0, theta_0=(0.5, 1.0))
    >>> mc.initial_state(law).tolist()
    [0.0, 0.0, 0.5, 1.0]
    """
    if not isinstance(sys, (ct.NonlinearIOSystem, ct.StateSpace)):
        raise TypeError(f"sys: expected a control.NonlinearIOSystem or "
                        f"StateSpace (a system with a state), got "
                        f"{type(sys).__name__}")
    if values is not None and not isinstance(values, dict):
        raise TypeError(f"values: expected a dict of block name to initial "
                        f"state, got {type(values).__name__}")
    if not isinstance(sys, ct.InterconnectedSystem):
        if values is not None:
            raise TypeError("values: a dict of block names needs an "
                            "interconnected system")
        declared = getattr(getattr(sys, "updfcn", None), "initial_state",
                           None)
        return (np.zeros(sys.nstates) if declared is None
                else np.array(declared, dtype=float))
    values = dict(values or {})
    x0 = []
    for block in sys.syslist:
        value = values.pop(block.name, None)
        x0.append(initial_state(block) if value is None else as_vector(
            np.ravel(value), f"values[{block.name!r}]", block.nstates))
    if values:
        raise ValueError(f"values: no subsystem with states named "
                         f"{sorted(values)}; subsystems are "
                         f"{sorted(s.name for s in sys.syslist)}")
    return np.concatenate(x0) if x0 else np.zeros(0)


def block_info(sys):
    """Return what a block declares about itself beyond its parameters.

    The entries of ``info=`` of `mrac_control.kernel.kernel_system`, the
    factories' facts: an `adaptive_law` with concurrent learning
    declares ``concurrent_learning`` (its settings) and
    ``input_matrix`` (B); a sampled law (`discretize_law`) its law's
    entries and ``sampling``, ``{'dt': Ts, 'rule': rule}``; an
    `l1_adaptive_law` ``predictor_bound`` and ``reference_gain``. An
    interconnected system has its blocks' entries (nested ones by the
    same rule; the first block that declares a name gives it).

    Parameters
    ----------
    sys : control.InputOutputSystem
        A block or an interconnected system.

    Returns
    -------
    dict
        Name to value; empty for a block that declares nothing.

    Examples
    --------
    >>> law = mc.discretize_law(mc.mit_rule_law(am=2.0, gamma=1.0), 0.1)
    >>> mc.block_info(law)["sampling"]
    {'dt': 0.1, 'rule': 'euler'}
    """
    if not isinstance(sys, ct.InputOutputSystem):
        raise TypeError(f"sys: expected a control IO system, got "
                        f"{type(sys).__name__}")
    info = {}
    if isinstance(sys, ct.InterconnectedSystem):
        for block in sys.syslist:
            for key, value in block_info(block).items():
                info.setdefault(key, value)
        return info
    for function in (getattr(sys, "outfcn", None),
                     getattr(sys, "updfcn", None)):
        info.update(getattr(function, "info", None) or {})
    return info


def gain_labels(m, n, p):
    """Return the state names of the gains, K1 first, row-major.

    Parameters
    ----------
    m, n, p : int
        Number of plant inputs, plant states and reference inputs.

    Returns
    -------
    list of str
        ``K1[j,i]`` (m x n) then ``K2[j,k]`` (m x p), row-major.
    """
    return ([f"K1[{j},{i}]" for j in range(m) for i in range(n)]
            + [f"K2[{j},{k}]" for j in range(m) for k in range(p)])


def pack_gains(K1, K2):
    """Stack K1 and K2 into the law's state vector (row-major).

    Parameters
    ----------
    K1, K2 : array_like
        The gains, m x n and m x p.

    Returns
    -------
    ndarray
        The m (n + p) entries, in the order of `gain_labels`.
    """
    return np.concatenate([np.ravel(K1), np.ravel(K2)])


def unpack_gains(state, m, n, p):
    """Split the law's state vector into K1 (m x n) and K2 (m x p).

    Parameters
    ----------
    state : array_like
        The m (n + p) gain entries (the inverse of `pack_gains`), or an
        array of them with further axes (e.g. time) after the first.
    m, n, p : int
        Number of plant inputs, plant states and reference inputs.

    Returns
    -------
    K1 : ndarray
        Shape (m, n) followed by the further axes of `state`.
    K2 : ndarray
        Shape (m, p) followed by the further axes of `state`.

    Raises
    ------
    ValueError
        If `state` does not have m (n + p) entries along its first axis.
    """
    state = np.asarray(state, dtype=float)
    if state.shape[0] != m * (n + p):
        raise ValueError(f"state: expected {m * (n + p)} gain entries, "
                         f"got {state.shape[0]}")
    K1 = state[:m * n].reshape((m, n) + state.shape[1:])
    K2 = state[m * n:].reshape((m, p) + state.shape[1:])
    return K1, K2


_GAIN = re.compile(r"^(?:(?P<block>.+)_)?(?P<which>K[12])\[(?P<j>\d+),(?P<i>\d+)\]$")


def gain_trajectories(response, law=None):
    """Extract K1(t) and K2(t) from a simulation response.

    Parameters
    ----------
    response : control.TimeResponseData
        A response whose states include the gains (``K1[j,i]``,
        ``K2[j,k]``, possibly prefixed with ``<block>_``).
    law : str, optional
        Name of the adaptive-law block. Needed only when the response
        holds the gains of more than one law.

    Returns
    -------
    K1 : ndarray, (m, n, len(time))
        K1(t), entry [j, i] at every time of the response.
    K2 : ndarray, (m, p, len(time))
        K2(t), entry [j, k] at every time of the response.

    Raises
    ------
    TypeError
        If `response` is not a response (no ``states`` and
        ``state_labels``), e.g. an array.
    ValueError
        If the response has no gain states, or gains of several blocks
        and `law` is not given.
    """
    if not hasattr(response, "state_labels") or not hasattr(response,
                                                             "states"):
        raise TypeError(f"response: expected a simulation response "
                        f"(control.TimeResponseData, with states and "
                        f"state_labels), got {type(response).__name__}")
    labels = list(response.state_labels or [])
    found = {}
    for row, label in enumerate(labels):
        match = _GAIN.match(label)
        if match:
            found.setdefault(match["block"], []).append((match, row))
    if not found:
        raise ValueError("response: has no gain states named K1[j,i]/K2[j,k]")
    if law is None:
        if len(found) > 1:
            raise ValueError(f"law: the response has gains of several blocks "
                             f"{sorted(map(str, found))}; name one")
        law = next(iter(found))
    if law not in found:
        raise ValueError(f"law: no gains of a block named {law!r}; found "
                         f"{sorted(map(str, found))}")
    entries = found[law]
    states = np.asarray(response.states)
    size = {"K1": [0, 0], "K2": [0, 0]}
    for match, _ in entries:
        dims = size[match["which"]]
        dims[0] = max(dims[0], int(match["j"]) + 1)
        dims[1] = max(dims[1], int(match["i"]) + 1)
    ntime = states.shape[-1]
    K1 = np.zeros((size["K1"][0], size["K1"][1], ntime))
    K2 = np.zeros((size["K2"][0], size["K2"][1], ntime))
    for match, row in entries:
        target = K1 if match["which"] == "K1" else K2
        target[int(match["j"]), int(match["i"])] = states[row]
    return K1, K2
