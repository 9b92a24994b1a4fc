"""Declarations of the adaptive gains, and their extraction.

The adaptive law stores K1 (m x n) and K2 (m x p) as states, by default
named ``K1[j,i]`` and ``K2[j,k]``, row-major
(`mrac_control.blocks.gain_packing.gain_labels`).
Inside an interconnected system python-control prefixes them with the
block name, e.g. ``mrac_K1[0,0]``. A block declares which of its states
are gains and where its states start when it is built (``gains=`` and
``initial_state=`` of `mrac_control.kernel.kernel_system`), and any
other fact about it that is not a parameter (``info=``); `gain_layout`,
`initial_state` and `block_info` read the declarations, of a block or of
a loop block by block. Declared there, not set as attributes, they
survive copies.

A law whose gains are matrices declares their shapes too, in the order
of its gain states (``info={'gain_matrices': (('K1', m, n), ('K2', m,
p))}``, as `mrac_control.adaptive_law` does); `gain_blocks` reads them,
and `gain_trajectories` finds K1 and K2 through them, whatever the
states are named.
"""

import re

import control as ct
import numpy as np

from .._validation import as_vector

__all__ = ["gain_trajectories", "gain_layout", "gain_blocks",
           "initial_state", "block_info", "response_gain_blocks"]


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


def gain_blocks(sys):
    """Return the gain matrices each block of a system declares.

    A block declares which of its states are gains (``gains=`` of
    `mrac_control.kernel.kernel_system`, see `gain_layout`) and, for a
    law whose gains are matrices, their names and shapes in the order of
    those states (the entry ``gain_matrices`` of its `block_info`, e.g.
    ``(('K1', m, n), ('K2', m, p))``, each row-major). Names of the
    states play no part.

    Parameters
    ----------
    sys : control.InputOutputSystem
        A block or an interconnected system (searched block by block,
        nested ones too).

    Returns
    -------
    dict
        Block to ``{matrix name: (state labels, shape)}``, the labels
        as they appear in ``sys.state_labels``, row-major. A block is
        named by its place in `sys`: its name, prefixed by the names of
        the systems it is nested in and ``'_'`` (python-control's prefix
        of its states). Blocks that declare no gain matrices (or whose
        declaration does not fit their gain states) are left out.

    Examples
    --------
    >>> from mrac_control.blocks.gains import gain_blocks
    >>> law = mc.adaptive_law([[0.0], [1.0]], np.eye(2), K2_0=[[1.0]])
    >>> {name: shape for name, (_, shape) in gain_blocks(law)["mrac"].items()}
    {'K1': (1, 2), 'K2': (1, 1)}
    """
    if not isinstance(sys, ct.InputOutputSystem):
        raise TypeError(f"sys: expected a control IO system, got "
                        f"{type(sys).__name__}")
    found = {}
    _collect_gain_blocks(sys, None, list(sys.state_labels), found)
    return found


def _collect_gain_blocks(sys, path, labels, found):
    """Add the declared gain matrices of `sys` (states `labels`)."""
    if isinstance(sys, ct.InterconnectedSystem):
        for block, start in zip(sys.syslist, sys.state_offset):
            inner = block.name if path is None else f"{path}_{block.name}"
            _collect_gain_blocks(block, inner,
                                 labels[start:start + block.nstates], found)
        return
    rows = [label for label, flag in zip(labels, gain_layout(sys)) if flag]
    declared = block_info(sys).get("gain_matrices") or ()
    sizes = [int(r) * int(c) for _, r, c in declared]
    if not declared or sum(sizes) != len(rows):
        return
    matrices, start = {}, 0
    for (name, r, c), size in zip(declared, sizes):
        matrices[name] = (tuple(rows[start:start + size]), (int(r), int(c)))
        start += size
    found[sys.name if path is None else path] = matrices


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
    return stacked_initial_state(sys, values, "values")


def stacked_initial_state(sys, values, name):
    """`initial_state` of a system, its errors naming `name`.

    The dict parser of every door (`mrac_control.sim.inputs`), where
    `values` is the caller's argument `name` (e.g. ``initial_state``).
    """
    if not isinstance(sys, (ct.NonlinearIOSystem, ct.StateSpace)):
        raise TypeError(f"sys: expected a control.NonlinearIOSystem or "
                        f"StateSpace (a system with a state), got "
                        f"{type(sys).__name__}")
    if values is not None and not isinstance(values, dict):
        raise TypeError(f"{name}: expected a dict of block name to initial "
                        f"state, got {type(values).__name__}")
    if not isinstance(sys, ct.InterconnectedSystem):
        if values is not None:
            raise TypeError(f"{name}: a dict of block names needs an "
                            f"interconnected system")
        declared = getattr(getattr(sys, "updfcn", None), "initial_state",
                           None)
        return (np.zeros(sys.nstates) if declared is None
                else np.array(declared, dtype=float))
    values = dict(values or {})
    x0 = []
    for block in sys.syslist:
        value = values.pop(block.name, None)
        x0.append(initial_state(block) if value is None else as_vector(
            np.ravel(value), f"{name}[{block.name!r}]", block.nstates))
    if values:
        raise ValueError(f"{name}: no subsystem with states named "
                         f"{sorted(values)}; subsystems are "
                         f"{sorted(s.name for s in sys.syslist)}")
    return np.concatenate(x0) if x0 else np.zeros(0)


def block_info(sys):
    """Return what a block declares about itself beyond its parameters.

    The entries of ``info=`` of `mrac_control.kernel.kernel_system`, the
    factories' facts: an `adaptive_law` declares ``gain_matrices``
    (names and shapes of its gains, see `gain_blocks`), with concurrent
    learning also ``concurrent_learning`` (its settings) and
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


#: The standard names of the gains, ``<block>_K1[j,i]``: read only from
#: a response that does not carry its system's declaration.
_GAIN = re.compile(r"^(?:(?P<block>.+)_)?(?P<which>K[12])\[(?P<j>\d+),(?P<i>\d+)\]$")


def response_gain_blocks(response, law=None):
    """Return the gain matrices of a response, block by block.

    From the declaration of `law` when it is a block, else from the one
    `mrac_control.simulate` records in the response (``info['gains']``,
    see `gain_blocks`); a response without one (e.g. of
    `control.input_output_response`) is read by the standard names
    ``<block>_K1[j,i]``, ``<block>_K2[j,k]``.

    Parameters
    ----------
    response : control.TimeResponseData
        A response with ``states`` and ``state_labels``.
    law : str or control.InputOutputSystem, optional
        A block: its declaration is read, its states found in the
        response under their labels or prefixed by ``<name>_``.

    Returns
    -------
    dict
        As `gain_blocks`, with labels of the response's states.
    """
    labels = list(response.state_labels or [])
    if isinstance(law, ct.InputOutputSystem):
        known = set(labels)
        found = {}
        for block, matrices in gain_blocks(law).items():
            for prefix in ("", f"{law.name}_"):
                if all(prefix + lab in known for rows, _ in matrices.values()
                       for lab in rows):
                    found[block] = {name: (tuple(prefix + lab for lab in rows),
                                           shape)
                                    for name, (rows, shape) in matrices.items()}
                    break
        return found
    info = getattr(response, "info", None) or {}
    if info.get("gains") is not None:
        return dict(info["gains"])
    return _gains_by_name(labels)


def _gains_by_name(labels):
    """Gain matrices from the standard state names (see `_GAIN`)."""
    entries = {}
    for label in labels:
        match = _GAIN.match(label)
        if match:
            entries.setdefault(match["block"], []).append(match)
    found = {}
    for block, matches in entries.items():
        matrices = {}
        for which in ("K1", "K2"):
            own = [m for m in matches if m["which"] == which]
            rows = 1 + max((int(m["j"]) for m in own), default=-1)
            cols = 1 + max((int(m["i"]) for m in own), default=-1)
            by_index = {(int(m["j"]), int(m["i"])): m.string for m in own}
            matrices[which] = (tuple(by_index.get((j, i)) for j in range(rows)
                                     for i in range(cols)), (rows, cols))
        found[block] = matrices
    return found


def gain_trajectories(response, law=None):
    """Extract K1(t) and K2(t) from a simulation response.

    The gains are the states the law declares (see `gain_blocks`),
    whatever their names: `mrac_control.simulate` records the
    declaration in its response. A response without it (e.g. of
    `control.input_output_response`) is read by the standard names
    ``K1[j,i]``, ``K2[j,k]`` (possibly prefixed with ``<block>_``),
    unless `law` is the block itself.

    Parameters
    ----------
    response : control.TimeResponseData
        A response whose states include the gains.
    law : str or control.InputOutputSystem, optional
        The adaptive-law block, by name (needed only when the response
        holds the gains of more than one law) or itself (its
        declaration is then read).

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
    found = {block: matrices for block, matrices in
             response_gain_blocks(response, law).items()
             if "K1" in matrices and "K2" in matrices}
    if not found:
        raise ValueError("response: has no gain states K1, K2 (declared by "
                         "the law, or named K1[j,i]/K2[j,k])")
    if isinstance(law, ct.InputOutputSystem) or law is None:
        if len(found) > 1:
            raise ValueError(f"law: the response has gains of several blocks "
                             f"{sorted(map(str, found))}; name one")
        law = next(iter(found))
    if law not in found:
        raise ValueError(f"law: no gains of a block named {law!r}; found "
                         f"{sorted(map(str, found))}")
    states = np.asarray(response.states)
    states = states.reshape(len(response.state_labels), -1)
    row = {label: k for k, label in enumerate(response.state_labels)}
    out = []
    for which in ("K1", "K2"):
        labels, shape = found[law][which]
        values = np.zeros((len(labels), states.shape[-1]))
        for k, label in enumerate(labels):
            if label is not None:
                values[k] = states[row[label]]
        out.append(values.reshape(shape + (states.shape[-1],)))
    return out[0], out[1]
