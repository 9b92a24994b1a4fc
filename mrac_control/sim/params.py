"""The run-time parameters a loop knows, and a check of a call's.

python-control passes the ``params`` of a call to every block of an
interconnected system and lets each block read what it wants, so a
misspelt name (``{'gamma': 5}`` for the MIT rule's ``mit_gamma``) is
ignored without a word. `check_params` refuses a name that no block of
the loop declares in its own ``params`` (``ct.nlsys(..., params=...)``,
which every block of this package does), naming it and listing the
known ones.
"""

import difflib

__all__ = ["known_params", "check_params", "RESERVED_PARAMS"]

#: Names `mrac_control.simulate` reads itself (the concurrent-learning
#: stack to continue from).
RESERVED_PARAMS = ("cl_stack",)


def known_params(sys):
    """Return the parameter names declared by `sys` and its blocks.

    Parameters
    ----------
    sys : control.InputOutputSystem or SampledSystem
        A block, an interconnected system (searched block by block,
        nested interconnections included) or a sampled loop (its plant
        and controller).

    Returns
    -------
    set of str
    """
    names = set(getattr(sys, "params", None) or {})
    # an interconnection's blocks, or a sampled loop's plant and controller
    blocks = list(getattr(sys, "syslist", None) or ())
    blocks += [getattr(sys, part) for part in ("plant", "controller")
               if getattr(sys, part, None) is not None]
    for block in blocks:
        names |= known_params(block)
    return names


def check_params(sys, params):
    """Refuse a parameter name no block of `sys` declares.

    Parameters
    ----------
    sys : control.InputOutputSystem
        The system to be simulated.
    params : dict or None
        The call's parameters.

    Raises
    ------
    ValueError
        ``params: unknown parameter 'gamma' ...``, with the known names
        (and the closest one) listed.
    """
    if not params:
        return
    known = known_params(sys)
    for name in params:
        if name not in known and name not in RESERVED_PARAMS:
            names = sorted(map(str, known))
            close = difflib.get_close_matches(str(name), names, n=1)
            raise ValueError(
                f"params: unknown parameter {name!r}; no block of "
                f"{getattr(sys, 'name', 'the system')!r} declares it"
                + (f" (did you mean {close[0]!r}?)" if close else "")
                + f"; the known ones: {names}")
