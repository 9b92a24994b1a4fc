"""The response of a simulation, with what the run found out as data.

Every simulation of the package (`mrac_control.simulate` on each
engine, with its concurrent-learning and sampled modes, the
robot's `mrac_control.twr.simulate` and its Bullet run, a batch's
per-run response) returns a `SimulationResponse`: python-control's
`control.TimeResponseData` (the same signals, labels, plotting and
legacy tuple interface) plus one read-only `SimulationResponse.info`
mapping that the run filled in when it built the response.
"""

import copy
from types import MappingProxyType

import control as ct

__all__ = ["SimulationResponse", "INFO_FIELDS"]

#: The entries every `SimulationResponse.info` has (None where a path
#: has nothing to say), each also a read-only property of the response.
INFO_FIELDS = ("engine", "divergence", "scenario", "samples", "history",
               "nfev", "steps")


def _entry(name, doc):
    """A read-only property reading entry `name` of the info."""
    def read(self):
        return self._info[name]

    read.__doc__ = doc
    return property(read)


class SimulationResponse(ct.TimeResponseData):
    """A `control.TimeResponseData` with the facts of its run.

    The data arguments are those of `control.TimeResponseData`; the run's
    facts are keywords, stored once at construction in `info` (a
    read-only mapping) and read through properties of the same names.
    `replace` returns a copy with some of them changed.

    Parameters
    ----------
    time : array_like
        Time points, as `control.TimeResponseData`.
    outputs : array_like
        Outputs by output and time (1D for one output).
    states : array_like, optional
        States by state and time.
    inputs : array_like, optional
        Inputs by input and time (1D for one input).
    engine : str, optional
        What computed the run: ``'python'``, ``'generated'`` or
        ``'compiled'`` (the engines of `mrac_control.simulate`), or
        ``'bullet'`` (the physics engine of `mrac_control.twr.bullet`).
    divergence : DivergenceError, optional
        The unraised error of a run that stopped early (``on_divergence=
        'flag'``); its ``response`` becomes this response. Default None:
        the run reached its last time point.
    scenario : mrac_control.twr.Scenario, optional
        The checked scenario of a robot run.
    samples : control.TimeResponseData, optional
        The controller's signals at its samples (a sampled loop, see
        `mrac_control.sampled_system`).
    history : HistoryStack, optional
        The final stack of a concurrent-learning run (see
        `mrac_control.concurrent_response`).
    nfev : int, optional
        Right-hand-side evaluations (the generated engines count them).
    steps : int, optional
        Accepted solver steps (the ``'python'`` engine counts them).
    extra : dict, optional
        Entries of one path beyond `INFO_FIELDS` (e.g. the Bullet run's
        ``flipped``), keyed by identifier strings.
    **kwargs
        Passed on to `control.TimeResponseData`.

    Notes
    -----
    The info survives `copy.copy`, `copy.deepcopy`, pickling and
    python-control's `control.TimeResponseData.__call__` (which copies
    the response with other processing keywords). What python-control
    returns as plain data keeps the data only: the ``(t, y)`` tuple of
    iteration and indexing, `control.TimeResponseData.to_pandas` (a
    `pandas.DataFrame` of the signals) and
    `control.combine_time_responses` (a new `control.TimeResponseData`
    of several runs).

    Examples
    --------
    >>> resp = mc.SimulationResponse([0.0, 1.0], [0.0, 1.0], None,
    ...                              [1.0, 1.0], engine='python', steps=3)
    >>> resp.diverged, resp.info['steps']
    (False, 3)
    >>> resp.replace(steps=4).steps
    4
    """

    def __init__(self, time, outputs, states=None, inputs=None, *,
                 engine=None, divergence=None, scenario=None, samples=None,
                 history=None, nfev=None, steps=None, extra=None, **kwargs):
        super().__init__(time, outputs, states, inputs, **kwargs)
        self._info = _checked_info(
            {"engine": engine, "divergence": divergence, "scenario": scenario,
             "samples": samples, "history": history, "nfev": nfev,
             "steps": steps}, extra)
        self._bind()

    @classmethod
    def from_response(cls, response, *, extra=None, **info):
        """Return a python-control response with the facts of its run.

        Parameters
        ----------
        response : control.TimeResponseData
            E.g. what `control.input_output_response` returned.
        extra : dict, optional
            A path's own entries, as in `SimulationResponse`.
        **info
            The other keywords of `SimulationResponse` (``engine``,
            ``divergence``, ...).

        Returns
        -------
        SimulationResponse
            The same data, labels and processing keywords.

        Raises
        ------
        TypeError
            If `response` is not a `control.TimeResponseData`, or a
            keyword is unknown.
        """
        if not isinstance(response, ct.TimeResponseData):
            raise TypeError(f"response: expected a control.TimeResponseData,"
                            f" got {type(response).__name__}")
        new = cls.__new__(cls)
        new.__dict__.update({key: value for key, value in
                             vars(response).items() if key != "_info"})
        new._info = _checked_info(_changed(
            getattr(response, "_info", dict.fromkeys(INFO_FIELDS)), info,
            "from_response"), extra)
        new._bind()
        return new

    def replace(self, **changes):
        """Return a copy with some entries of `info` changed.

        Parameters
        ----------
        **changes
            Entries of `info` (``scenario=...``, ``divergence=...``, or a
            path's own entries).

        Returns
        -------
        SimulationResponse
            A shallow copy (the arrays are shared) with the new entries.

        Raises
        ------
        TypeError
            If a keyword is not an entry of `info`.
        """
        new = copy.copy(self)
        new._info = _changed(self._info, changes, "replace")
        new._bind()
        return new

    def _bind(self):
        """Point the divergence's partial response at this response."""
        error = self._info["divergence"]
        if error is not None:
            error.response = self

    @property
    def info(self):
        """The facts of the run: `INFO_FIELDS` and a path's own entries.

        A read-only mapping.
        """
        return MappingProxyType(self._info)

    @property
    def diverged(self):
        """True if the run stopped early (`divergence` is not None)."""
        return self._info["divergence"] is not None

    divergence = _entry("divergence",
                        "The unraised `DivergenceError` of an early stop, or "
                        "None.")
    engine = _entry("engine", "What computed the run (see "
                    "`SimulationResponse`), or None.")
    scenario = _entry("scenario", "The robot run's checked scenario, or None.")
    samples = _entry("samples", "The controller's signals at its samples, or "
                     "None.")
    history = _entry("history", "The final concurrent-learning "
                     "`HistoryStack`, or None.")
    nfev = _entry("nfev", "Right-hand-side evaluations, or None where not "
                  "counted.")
    steps = _entry("steps", "Accepted solver steps, or None where not "
                   "counted.")


def _changed(info, changes, caller):
    """A copy of `info` with `changes`, each an existing entry."""
    unknown = [key for key in changes if key not in info]
    if unknown:
        raise TypeError(f"{unknown[0]}: not an entry of "
                        f"SimulationResponse.info (of {caller}); entries "
                        f"are {sorted(info)}")
    return _counted({**info, **changes})


def _checked_info(fields, extra):
    """`fields` with a path's own entries added."""
    if extra is None:
        return _counted(fields)
    if not isinstance(extra, dict):
        raise TypeError(f"extra: expected a dict, got "
                        f"{type(extra).__name__}")
    for key in extra:
        if not isinstance(key, str) or not key.isidentifier() \
                or key in fields or key == "diverged":
            raise ValueError(f"extra: entry names are identifiers other "
                             f"than {INFO_FIELDS} and 'diverged', got "
                             f"{key!r}")
    return _counted({**fields, **extra})


def _counted(info):
    """`info` with its counts as int."""
    for key in ("nfev", "steps"):
        if info[key] is not None:
            info[key] = int(info[key])
    return info
