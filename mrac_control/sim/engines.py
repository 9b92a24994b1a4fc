"""The integration engines and the default tolerances, one table for every door.

Every door that integrates a loop (`mrac_control.simulate`,
`mrac_control.twr.simulate`, `twr.batch.simulate_batch`,
`twr.batch.simulate_fused`, the sweeps, the uncertainty study) names its
engine from `ENGINES`, runs a subset of it (each door lists its own,
e.g. `mrac_control.sim.response.SIMULATE_ENGINES`) and refuses the rest
with `as_engine`'s message, which lists what that door runs.

These are *integration* engines: how the loop's equations are evaluated
and integrated. The robots of `mrac_control.twr.physics` take another
``engine``, the physics simulator (``'bullet'`` or ``'mujoco'``), a
different concept.

Every door integrating one run defaults to `DEFAULT_RTOL` and
`DEFAULT_ATOL`; the doors of many runs (`simulate_batch`, the sweeps)
default to the tighter `BATCH_RTOL` and `BATCH_ATOL`, on purpose (see
there).
"""

__all__ = ["ENGINES", "as_engine", "DEFAULT_RTOL", "DEFAULT_ATOL",
           "BATCH_RTOL", "BATCH_ATOL"]

#: Every engine name, with what it runs.
ENGINES = {
    "python": "python-control's input_output_response: the system's own "
              "Python functions (each block's, for a loop) under "
              "scipy.integrate.solve_ivp",
    "generated": "one right-hand side generated from the blocks' equations "
                 "(mrac_control.kernel), in Python, under "
                 "scipy.integrate.solve_ivp",
    "compiled": "that generated right-hand side compiled by numba, under "
                "scipy.integrate.solve_ivp (any of its methods)",
    "compiled_dopri": "that right-hand side and the package's Dormand-Prince "
                      "5(4) integrator (solve_ivp's RK45, step for step) "
                      "compiled together by numba; RK45 only",
    "auto": "the fastest engine the door runs the loop on: 'compiled_dopri' "
            "(simulate_batch, the sweeps) or 'compiled' (simulate_fused) "
            "when numba is installed and every block is a kernel, else "
            "'generated'",
}

#: Relative tolerance of every door that integrates one run: tighter
#: than `solve_ivp`'s own 1e-3, so that the engines agree to about 1e-6.
DEFAULT_RTOL = 1e-6
#: Absolute tolerance of every door that integrates one run.
DEFAULT_ATOL = 1e-9
#: Relative tolerance of the doors of many runs (`simulate_batch`, the
#: sweeps). Tighter on purpose: on the compiled integrator a step costs
#: microseconds, so 1e-9 (about 4 times the steps of 1e-6) is cheap, and
#: final position errors and gains then agree with a tightly integrated
#: loop to better than 1e-6, the figures the sweeps report.
BATCH_RTOL = 1e-9
#: Absolute tolerance of the doors of many runs (see `BATCH_RTOL`).
BATCH_ATOL = 1e-11


#: Former spellings, named in the refusal.
FORMER = {
    "numba": "the batch's former 'numba' is 'compiled_dopri'",
    "batch": "the uncertainty study's former 'batch' is 'auto' (or "
             "'compiled_dopri')",
}


def as_engine(engine, supported, door, hints=None):
    """Return `engine` if `door` runs it; else a `ValueError` naming it.

    Parameters
    ----------
    engine : object
        The caller's ``engine`` argument.
    supported : tuple of str
        The names of `ENGINES` the door runs.
    door : str
        The door, as the user calls it (e.g. ``'mc.simulate'``).
    hints : dict, optional
        Refused name -> text appended to its message (where it runs).

    Raises
    ------
    ValueError
        ``engine: ...``, listing what `door` runs, for any other value.
    """
    if isinstance(engine, str) and engine in supported:
        return engine
    hint = ({**FORMER, **(hints or {})}.get(engine, "")
            if isinstance(engine, str) else "")
    names = ", ".join(repr(name) for name in supported)
    raise ValueError(f"engine: {door} runs one of {names}; got {engine!r}"
                     f"{'; ' + hint if hint else ''}")
