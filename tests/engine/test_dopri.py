"""The compiled integrator's template against closed forms and scipy.

`mrac_control.engine.dopri.SOURCE` is the Dormand-Prince 5(4) integrator
every compiled loop module carries. Here its text runs in Python (numba's
decorators replaced by the identity, ``prange`` by ``range``) on systems
written out by hand, so that each check costs milliseconds and no
compile: the harmonic oscillator p' = q, q' = -p (p = sin t or cos t),
the decay y' = -a y (y = exp(-a t)) and the zero state. The references:

- scipy's RK45, which the template follows step for step: the same
  accepted steps (counted by stepping `scipy.integrate.RK45`), the same
  evaluations (``nfev``) and the same dense output at the output times;
- the tolerance proportionality of a Dormand-Prince pair with local
  extrapolation: the controller keeps the embedded 4th-order estimate,
  O(h^5), at the tolerance, so h ~ tol^(1/5); the 5th-order solution's
  local error O(h^6) ~ tol^(6/5), summed over ~tol^(-1/5) steps, gives a
  global error ~ tol (slope 1 in log-log) and steps ~ tol^(-1/5) (ten
  times the steps for a tolerance 1e5 times tighter);
- the crossing times of the bounds in closed form (sin t = 1/2 at pi/6).

One slow test checks that the compiled integrator is this template: the
same steps and numbers on the oscillator as a loop of python-control.
"""

import types

import numpy as np
import pytest
from scipy.integrate import RK45, solve_ivp

import _ivp
import mrac_control.sim.inputs  # noqa: F401  (the template's import)
from _ivp import run
from mrac_control.engine import dopri

T = 10.0
T_EVAL = np.linspace(0.0, T, 11)


def template(A, C=None):
    """The integrator's template run in Python on x' = A x, y = C x."""
    A = np.asarray(A, dtype=float)
    C = np.eye(len(A)) if C is None else np.asarray(C, dtype=float)

    def rhs(t, y, uin, theta, dz, sig):
        dz[:] = A @ y

    def out_fn(t, y, uin, theta, y_out, sig):
        y_out[:] = C @ y

    namespace = {"np": np, "njit": lambda *a, **k: (lambda f: f),
                 "prange": range, "_RK45": RK45, "_RK45_C": RK45.C.copy(),
                 "rhs": rhs, "out_fn": out_fn, "NSIG": 1, "NOUT": len(C)}
    exec(compile(dopri.SOURCE, "dopri.SOURCE", "exec"), namespace)
    return types.SimpleNamespace(**namespace)


OSCILLATOR = np.array([[0.0, 1.0], [-1.0, 0.0]])
DECAY = np.diag([-1.0, -10.0])


def scipy_steps(A, z0, t_end, rtol, atol, max_step=np.inf):
    """Accepted steps and evaluations of scipy's RK45 on x' = A x."""
    return _ivp.scipy_steps(RK45, A, z0, t_end, rtol, atol, max_step)


@pytest.mark.parametrize("A, z0, rtol, atol, max_step", [
    (OSCILLATOR, (1.0, 0.0), 1e-3, 1e-6, np.inf),
    (OSCILLATOR, (1.0, 0.0), 1e-6, 1e-9, np.inf),
    (OSCILLATOR, (0.0, 1.0), 1e-9, 1e-12, np.inf),
    (OSCILLATOR, (1.0, 0.0), 1e-6, 1e-9, 0.3),      # the max_step bound
    (DECAY, (1.0, 1.0), 1e-6, 1e-9, np.inf),        # atol matters late
    (DECAY, (0.0, 0.0), 1e-6, 1e-9, np.inf),        # zero: the h0 branch
], ids=["osc-3", "osc-6", "osc-9", "osc-max-step", "decay", "zero"])
def test_steps_evaluations_and_dense_output_are_scipy_rk45s(A, z0, rtol, atol,
                                                           max_step):
    module = template(A)
    steps, nfev = scipy_steps(A, z0, T, rtol, atol, max_step)
    status, t_stop, index, count, out = run(module, z0, rtol, atol,
                                            max_step=max_step,
                                            max_steps=steps)
    assert (status, t_stop, index, count) == (0, T, -1, nfev)
    want = solve_ivp(lambda t, y: A @ y, (0.0, T), z0, t_eval=T_EVAL,
                     rtol=rtol, atol=atol, max_step=max_step)
    np.testing.assert_allclose(out, want.y, rtol=1e-12, atol=1e-15)
    # a budget of one accepted step less is spent by the last step
    status, t_stop, _, count, _ = run(module, z0, rtol, atol,
                                      max_step=max_step, max_steps=steps - 1)
    assert (status, t_stop, count) == (3, T, nfev)


def test_global_error_is_proportional_to_the_tolerance():
    module = template(OSCILLATOR)
    rtols = 10.0 ** -np.arange(5, 11)
    errors, steps = [], []
    for rtol in rtols:
        _, _, _, _, out = run(module, (1.0, 0.0), rtol, 1e-3 * rtol)
        errors.append(np.hypot(out[0, -1] - np.cos(T), out[1, -1] + np.sin(T)))
        steps.append(scipy_steps(OSCILLATOR, (1.0, 0.0), T, rtol,
                                 1e-3 * rtol)[0])
    errors = np.array(errors)
    # error ~ C tol, C of order one, slope 1 in log-log
    assert np.all((errors / rtols > 0.3) & (errors / rtols < 3.0))
    slope = np.polyfit(np.log(rtols), np.log(errors), 1)[0]
    assert 0.9 < slope < 1.1
    # steps ~ tol^(-1/5): ten times the steps for 1e5 times the tolerance
    assert 8.0 < steps[-1] / steps[0] < 12.5


def test_a_state_bound_stops_at_its_closed_form_crossing():
    module = template(OSCILLATOR)
    status, t_stop, index, _, out = run(module, (0.0, 1.0), 1e-10, 1e-13,
                                        watch=[0], bounds=[0.5])
    assert (status, index) == (2, 0)          # p = sin t reaches 1/2 ...
    assert abs(t_stop - np.pi / 6) < 1e-8     # ... at pi/6
    np.testing.assert_allclose(out[:, 0], [0.0, 1.0])
    assert np.isnan(out[:, 1:]).all()         # t = 1, 2, ... are past it


def test_an_output_bound_is_watched_on_the_output():
    # y1 = 2 q = -2 sin t (z0 = (1, 0)): |y1| = 1/2 at asin(1/4); the
    # state q itself stays inside the bound until pi/6
    module = template(OSCILLATOR, C=np.diag([1.0, 2.0]))
    status, t_stop, index, _, _ = run(module, (1.0, 0.0), 1e-10, 1e-13,
                                      watch=[1, 3], bounds=[0.5, 0.5])
    assert (status, index) == (2, 3)          # n + 1: the second output
    assert abs(t_stop - np.arcsin(0.25)) < 1e-8


def test_the_signal_that_reaches_its_bound_is_named():
    # both states bounded: |q| = sin t reaches 0.3 at asin(0.3), while
    # |p| = |cos t| never reaches 1.5
    module = template(OSCILLATOR)
    status, t_stop, index, _, _ = run(module, (1.0, 0.0), 1e-10, 1e-13,
                                      watch=[0, 1], bounds=[1.5, 0.3])
    assert (status, index) == (2, 1)
    assert abs(t_stop - np.arcsin(0.3)) < 1e-8


def test_a_spent_budget_names_the_fastest_state():
    # after the first accepted step of y' = (-y0, -10 y1) from (1, 1) the
    # rate |f| / (1 + |y|) is 10 e^(-10t) / (1 + e^(-10t)) for y1 against
    # e^(-t) / (1 + e^(-t)) for y0: y1 is the faster
    module = template(DECAY)
    status, t_stop, index, nfev, _ = run(module, (1.0, 1.0), 1e-6, 1e-9,
                                         max_steps=0)
    solver = RK45(lambda t, y: DECAY @ y, 0.0, [1.0, 1.0], T, rtol=1e-6,
                  atol=1e-9)
    solver.step()
    assert (status, index, nfev) == (3, 1, solver.nfev)
    assert t_stop == solver.t


def test_every_run_of_a_batch_is_the_run_alone():
    module = template(OSCILLATOR)
    z0 = np.array([[1.0, 0.0], [0.0, 1.0], [0.5, -2.0]])
    for entry in ("integrate_serial", "integrate_parallel"):
        M = len(z0)
        out = np.full((M, 2, T_EVAL.size), -7.0)
        status, t_stop = np.full(M, -1), np.zeros(M)
        which, nfev = np.full(M, -2), np.zeros(M, dtype=np.int64)
        bounds = np.array([[np.inf], [0.5], [np.inf]])
        getattr(module, entry)(z0, np.zeros((M, 1)),
                               np.zeros((M, 1, T_EVAL.size)), T_EVAL, 1e-8,
                               1e-11, np.inf, np.array([0]), bounds, 10**9,
                               out, status, t_stop, which, nfev)
        for i in range(M):
            alone = run(module, z0[i], 1e-8, 1e-11, watch=[0],
                        bounds=bounds[i])
            assert (status[i], t_stop[i], which[i], nfev[i]) == alone[:4]
            np.testing.assert_array_equal(out[i], alone[4])
    assert list(status) == [0, 2, 0]          # sin t reaches 1/2


def test_outputs_of_every_run_are_the_output_map():
    C = np.array([[1.0, 0.0], [0.0, 2.0], [3.0, -1.0]])
    module = template(OSCILLATOR, C)
    states = np.random.default_rng(3).normal(size=(2, 2, 4))
    out = np.empty((2, 3, 4))
    module.outputs_runs(states, np.zeros((2, 1)), np.zeros((2, 1, 4)),
                        np.arange(4.0), out)
    np.testing.assert_allclose(out, np.einsum("jk,ikt->ijt", C, states),
                               rtol=1e-14)


def test_the_step_controller_is_scipys():
    # the constants of the controller, from the pair's order (4 + 1 = 5)
    # and scipy's RK45 (which hard-codes the factors)
    from scipy.integrate._ivp import rk

    assert dopri._EXPONENT == -1.0 / 5.0
    assert (dopri._SAFETY, dopri._MIN_FACTOR, dopri._MAX_FACTOR) == (
        rk.SAFETY, rk.MIN_FACTOR, rk.MAX_FACTOR)


@pytest.mark.numba
def test_the_compiled_integrator_is_the_template():
    control = pytest.importorskip("control")
    pytest.importorskip("numba")
    from mrac_control.engine.codegen import LoopCode
    from mrac_control.engine.runners import integrate_group

    plant = control.ss(OSCILLATOR, np.zeros((2, 1)), np.eye(2),
                       np.zeros((2, 1)), name="osc", inputs="u",
                       outputs=["p", "q"], states=["p", "q"])
    loop = control.interconnect([plant], inplist=["osc.u"],
                                outlist=["osc.p", "osc.q"], name="osc_loop")
    code = LoopCode(loop)
    group = types.SimpleNamespace(
        code=code, z0=np.array([[1.0, 0.0]]),
        theta=np.atleast_2d(code.theta(None, T)),
        table=np.zeros((1, 1, T_EVAL.size)))
    steps, nfev = scipy_steps(OSCILLATOR, (1.0, 0.0), T, 1e-9, 1e-12)
    want = run(template(OSCILLATOR), (1.0, 0.0), 1e-9, 1e-12)[4]
    for budget, status in ((steps, 0), (steps - 1, 3)):
        outcome = integrate_group(group, T_EVAL, rtol=1e-9, atol=1e-12,
                                  max_step=np.inf, gain_bound=None,
                                  max_steps=budget, engine="compiled_dopri",
                                  parallel=False)
        assert (outcome.status[0], outcome.nfev[0]) == (status, nfev)
        np.testing.assert_allclose(outcome.states[0], want, rtol=1e-13,
                                   atol=1e-15)
