"""Recording the history stack of concurrent learning during a run.

`concurrent_response` is the discrete helper of
`mrac_control.blocks.concurrent`: it integrates a loop holding a law with
concurrent learning from one sample instant to the next with
`control.input_output_response`, and at each instant offers the
current point to the law's `HistoryStack`, which the next segment sees
through the law's parameter ``cl_stack``.
"""

import numpy as np

from ..blocks.concurrent import CL_LAYOUT, HistoryStack
from ..blocks.gains import block_info
from ..kernel.kernel import kernel_of
from ..kernel.law_equations import feature_values, law_sizes
from .guards import guarded_response
from .inputs import as_initial_state, as_inputs, as_timepts, input_function
from ..kernel.layout import inner
from .results import SimulationResponse

__all__ = ["concurrent_response", "concurrent_law"]

#: Step of the central difference along the flow for x' at a record.
_H = 1e-6


def _law_block(loop, law):
    for index, block in enumerate(loop.syslist):
        if block.name == law:
            if block_info(block).get("concurrent_learning") is None:
                raise ValueError(f"law: block {law!r} has no "
                                 f"concurrent_learning")
            return index, block
    raise ValueError(f"law: no block named {law!r} in the loop; blocks are "
                     f"{[b.name for b in loop.syslist]}")


class _Recorder:
    """Turns the loop's state at an instant into a stack point."""

    def __init__(self, loop, index, block):
        self.loop, self.index, self.block = loop, index, block
        theta = kernel_of(block).pack(block.params, 0.0)
        self.law_theta = inner(theta, CL_LAYOUT.slots.law)
        self.n, self.m, self.p, self.q = law_sizes(self.law_theta)
        info = block_info(block)
        self.spec, self.B = info["concurrent_learning"], info["input_matrix"]
        self.Bplus = np.linalg.pinv(self.B)

    def signals(self, t, x, u):
        # python-control's own evaluation of the loop's internal signals
        ulist, ylist = self.loop._compute_static_io(t, x, u)
        at = self.loop.input_offset[self.index]
        out = self.loop.output_offset[self.index]
        return (ulist[at:at + self.block.ninputs],
                ylist[out:out + self.m])

    def point(self, t, x, u_of):
        n, p, q = self.n, self.p, self.q
        lin, u_law = self.signals(t, x, u_of(t))
        f = self.loop._rhs(t, x, u_of(t))
        ahead, _ = self.signals(t + _H, x + _H * f, u_of(t + _H))
        behind, _ = self.signals(t - _H, x - _H * f, u_of(t - _H))
        xdot = (ahead[:n] - behind[:n]) / (2 * _H)
        xs, r = lin[:n], lin[2 * n:2 * n + p]
        phi = np.zeros(q)
        if q:
            feature_values(lin, lin, self.law_theta, phi)
        if self.spec.A is not None:
            phibar = np.concatenate([np.zeros(n + p), phi])
            d = self.Bplus @ (xdot - self.spec.A @ xs) - u_law
        else:
            phibar = np.concatenate([xs, -r, phi])
            d = (self.Bplus @ (xdot - self.spec.Am @ xs - self.spec.Bm @ r)
                 - u_law)
        return phibar, d


def concurrent_law(loop):
    """Return the name of the loop's law with concurrent learning, or None.

    Raises
    ------
    ValueError
        If more than one block of the loop records a stack.
    """
    names = [block.name for block in getattr(loop, "syslist", ())
             if block_info(block).get("concurrent_learning") is not None]
    if len(names) > 1:
        raise ValueError(f"sys: the blocks {names} all record a "
                         f"concurrent-learning stack; simulate runs one")
    return names[0] if names else None


def concurrent_response(loop, timepts, inputs=0.0, initial_state=0.0, *,
                        law="mrac",
                        params=None, history=None, solve_ivp_method="RK45",
                        solve_ivp_kwargs=None, **guards):
    """Simulate a loop whose law records a concurrent-learning stack.

    The concurrent-learning mode of `mrac_control.simulate`: like
    `control.input_output_response`, integrated in segments between the
    sample instants :math:`t_0 + k T_s` of the law's
    `concurrent_learning` settings; at each instant the point of the
    current state is offered to the stack (see
    `mrac_control.blocks.concurrent`) before the next segment. Each
    segment is guarded by `guarded_response` with `guards`.

    Parameters
    ----------
    loop : control.InterconnectedSystem
        The closed loop containing the law.
    timepts : array_like
        Increasing output times.
    inputs : float or array_like, optional
        Loop inputs: a constant or an array (ninputs x len(timepts)),
        interpolated linearly as python-control does.
    initial_state : float, dict or array_like, optional
        Initial state of the loop (as `mrac_control.simulate`'s).
    law : str, optional
        Name of the law block (default ``'mrac'``).
    params : dict, optional
        Parameters passed on to each segment.
    history : HistoryStack, optional
        A stack to continue from (e.g. ``response.history`` of an
        earlier run). Default None: an empty stack (a reset).
    solve_ivp_method : str, optional
        Method of `scipy.integrate.solve_ivp`.
    solve_ivp_kwargs : dict, optional
        Further solver keywords (``rtol``, ``atol``).
    **guards
        ``gain_bound``, ``bounds``, ``max_steps`` (per segment),
        ``max_wall_time``, ``on_divergence`` of `guarded_response`.

    Returns
    -------
    SimulationResponse
        The response at `timepts` (up to a divergence flagged with
        ``on_divergence='flag'``); its ``history`` is the final
        `HistoryStack`.

    Raises
    ------
    ValueError
        If `law` names no block with concurrent learning, or `timepts`,
        `inputs` or `initial_state` is bad (`mrac_control.sim.inputs`).
    DivergenceError
        When a guard stops a segment (unless ``on_divergence='flag'``).
    """
    index, block = _law_block(loop, law)
    timepts = as_timepts(timepts)
    rec = _Recorder(loop, index, block)
    N = rec.n + rec.p + rec.q
    active = slice(0, N) if rec.spec.A is None else slice(N - rec.q, N)
    stack = (HistoryStack(rec.spec.size, N, rec.m, rec.spec.threshold,
                          active) if history is None else history)
    u_of = input_function(timepts, as_inputs(inputs, loop.ninputs, timepts))
    x = as_initial_state(initial_state, loop)
    ts = rec.spec.sample_time
    bounds = np.unique(np.concatenate([
        timepts[0] + ts * np.arange(int((timepts[-1] - timepts[0]) / ts) + 1),
        [timepts[-1]]]))
    outputs = np.zeros((loop.noutputs, timepts.size))
    states = np.zeros((loop.nstates, timepts.size))
    base = dict(params or {})
    divergence = None
    for a, b in zip(bounds[:-1], bounds[1:]):
        seg_params = dict(base, cl_stack=stack.as_param())
        loop._update_params(seg_params)
        stack.add(*rec.point(a, x, u_of))
        seg_params = dict(base, cl_stack=stack.as_param())
        inside = (timepts >= a) & ((timepts < b) | (b == bounds[-1]))
        seg = np.unique(np.concatenate([[a], timepts[inside], [b]]))
        resp = guarded_response(
            loop, seg, u_of(seg), x, params=seg_params,
            solve_ivp_method=solve_ivp_method,
            solve_ivp_kwargs=dict(solve_ivp_kwargs or {}), **guards)
        keep = np.searchsorted(seg, timepts[inside])
        if resp.diverged:
            # the flagged segment ends early: keep the times it reached
            inside &= timepts <= resp.time[-1]
            keep = np.searchsorted(resp.time, timepts[inside])
            divergence = resp.divergence
        outputs[:, inside] = np.asarray(resp.outputs).reshape(
            loop.noutputs, -1)[:, keep]
        states[:, inside] = np.asarray(resp.states)[:, keep]
        x = np.asarray(resp.states)[:, -1]
        if resp.diverged:
            last = int(np.searchsorted(timepts, resp.time[-1], side="right"))
            timepts, outputs, states = (timepts[:last], outputs[:, :last],
                                        states[:, :last])
            break
    return SimulationResponse(
        timepts, outputs, states, u_of(timepts),
        output_labels=loop.output_labels, state_labels=loop.state_labels,
        input_labels=loop.input_labels, sysname=loop.name, issiso=False,
        engine="python", history=stack, divergence=divergence)
