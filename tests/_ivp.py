"""Helpers of the compiled integrators' tests (RK45 and DOP853)."""

import numpy as np

#: The output times of a run: 0, 1, ..., 10 s.
T_EVAL = np.linspace(0.0, 10.0, 11)


def run(module, z0, rtol, atol, *, t_eval=T_EVAL, max_step=np.inf,
        watch=(), bounds=(), max_steps=10**9):
    """(status, t_stop, index, nfev, states) of one run of `module`."""
    z0 = np.asarray(z0, dtype=float)
    out = np.full((z0.size, t_eval.size), -7.0)
    status, t_stop, index, nfev = module.integrate_run(
        z0, np.zeros(1), np.zeros((1, t_eval.size)), t_eval, rtol, atol,
        max_step, np.asarray(watch, dtype=np.int64),
        np.asarray(bounds, dtype=float), max_steps, out)
    return status, t_stop, index, nfev, out


def scipy_steps(solver, A, z0, t_end, rtol, atol, max_step=np.inf):
    """Accepted steps and evaluations of a scipy `solver` on x' = A x."""
    stepper = solver(lambda t, y: A @ y, 0.0, np.asarray(z0, dtype=float),
                     t_end, rtol=rtol, atol=atol, max_step=max_step)
    steps = 0
    while stepper.status == "running":
        stepper.step()
        steps += 1
    assert stepper.status == "finished"
    return steps, stepper.nfev
