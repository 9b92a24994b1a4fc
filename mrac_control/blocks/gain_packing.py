"""Naming and packing of the gains K1 and K2 as the law's states.

`mrac_control.adaptive_law` stores K1 (m x n) then K2 (m x p), row-major,
by default under the names `gain_labels` gives; `pack_gains` and
`unpack_gains` convert between the matrices and that state vector.
"""

import numpy as np

__all__ = ["gain_labels", "pack_gains", "unpack_gains"]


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
