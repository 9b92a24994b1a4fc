"""The compiled integrator's DOP853 method against closed forms and scipy.

`mrac_control.engine.dopri.source('DOP853')` is the 8(5,3) pair of
`scipy.integrate.DOP853` inside the step every method shares. As in
test_dopri.py its text runs in Python (numba's decorators replaced by
the identity) on systems written out by hand: the harmonic oscillator
p' = q, q' = -p (p = cos t from (1, 0), sin t from (0, 1)) and the decay
y' = -a y (y = exp(-a t)). The references:

- scipy's DOP853, which the method follows step for step: the same
  accepted steps (counted by stepping `scipy.integrate.DOP853`), the same
  evaluations (``nfev`` of ``solve_ivp``, which counts the three stages
  of every dense output it takes, the first step's included: it
  interpolates t0 there) and the same dense output;
- the tolerance proportionality of a pair with local extrapolation: the
  controller keeps the 7th-order estimate, O(h^8), at the tolerance, so
  h ~ tol^(1/8); the 8th-order solution's local error O(h^9) ~
  tol^(9/8), summed over ~tol^(-1/8) steps, gives a global error ~ tol
  (slope 1 in log-log) and steps ~ tol^(-1/8) (10^(5/8) = 4.2 times the
  steps for a tolerance 1e5 times tighter);
- the crossing times of the bounds in closed form (sin t = 1/2 at pi/6).

Step for step means to rounding: the error estimate is a sum with
cancellation, which numpy's BLAS adds in another order, so the step
sizes differ in their last digits (1e-12 to 1e-7 of the step) and the
states at the output times by less than 1e-12. Where the estimate itself
is rounding noise -- the first step of the oscillator at rtol 1e-10 is
1e-3 s long, its true error 1e-24 -- the two runs choose a different
second step (9.37 against 10 times the first), take as many steps and
evaluations, and agree to a fraction of their global error (``osc-10``).

The compiled integrator (slow: one numba compile of a two-state loop)
gives the same numbers as scipy's through `integrate_group`.
"""

import types

import numpy as np
import pytest
from scipy.integrate import DOP853, solve_ivp
from scipy.integrate._ivp import dop853_coefficients

import _ivp
import mrac_control.sim.inputs  # noqa: F401  (the template's import)
from _ivp import run
from mrac_control.engine import dop853, dopri

T = 10.0
T_EVAL = np.linspace(0.0, T, 11)
OSCILLATOR = np.array([[0.0, 1.0], [-1.0, 0.0]])
DECAY = np.diag([-1.0, -10.0])
#: The range of the proportionality checks (atol = rtol / 1000).
RTOLS = 10.0 ** -np.arange(4, 10)


def template(A, method="DOP853"):
    """The integrator's template for `method` run in Python on x' = A x."""
    A = np.asarray(A, dtype=float)

    def rhs(t, y, uin, theta, dz, sig):
        dz[:] = A @ y

    def out_fn(t, y, uin, theta, y_out, sig):
        y_out[:] = y

    namespace = {"np": np, "njit": lambda *a, **k: (lambda f: f),
                 "prange": range, "rhs": rhs, "out_fn": out_fn, "NSIG": 1,
                 "NOUT": len(A)}
    exec(compile(dopri.source(method), f"dopri.source({method!r})", "exec"),
         namespace)
    return types.SimpleNamespace(**namespace)


def scipy_steps(A, z0, t_end, rtol, atol, max_step=np.inf):
    """Accepted steps of scipy's DOP853 on x' = A x."""
    return _ivp.scipy_steps(DOP853, A, z0, t_end, rtol, atol, max_step)[0]


def agreement(rtol):
    """How close the states are to scipy's (see the module's docstring)."""
    return 1e-12 if rtol >= 1e-9 else 0.2 * rtol


def oscillator_error(out):
    """Distance of the final state from (cos T, -sin T)."""
    return np.hypot(out[0, -1] - np.cos(T), out[1, -1] + np.sin(T))


@pytest.mark.parametrize("A, z0, rtol, atol, max_step", [
    (OSCILLATOR, (1.0, 0.0), 1e-3, 1e-6, np.inf),
    (OSCILLATOR, (1.0, 0.0), 1e-6, 1e-9, np.inf),
    (OSCILLATOR, (0.0, 1.0), 1e-9, 1e-12, np.inf),
    (OSCILLATOR, (0.0, 1.0), 1e-10, 1e-13, np.inf),  # noise: see above
    (OSCILLATOR, (1.0, 0.0), 1e-8, 1e-11, 0.3),      # the max_step bound
    (DECAY, (1.0, 1.0), 1e-6, 1e-9, np.inf),         # atol matters late
    (DECAY, (0.0, 0.0), 1e-6, 1e-9, np.inf),         # zero: the h0 branch
], ids=["osc-3", "osc-6", "osc-9", "osc-10", "osc-max-step", "decay",
        "zero"])
def test_steps_evaluations_and_dense_output_are_scipy_dop853s(
        A, z0, rtol, atol, max_step):
    module = template(A)
    steps = scipy_steps(A, z0, T, rtol, atol, max_step)
    want = solve_ivp(lambda t, y: A @ y, (0.0, T), z0, method="DOP853",
                     t_eval=T_EVAL, rtol=rtol, atol=atol, max_step=max_step)
    status, t_stop, index, count, out = run(module, z0, rtol, atol,
                                            max_step=max_step,
                                            max_steps=steps)
    assert (status, t_stop, index, count) == (0, T, -1, want.nfev)
    np.testing.assert_allclose(out, want.y, rtol=0, atol=agreement(rtol))
    # a budget of one accepted step less is spent by the last step
    status, t_stop, _, count, _ = run(module, z0, rtol, atol,
                                      max_step=max_step, max_steps=steps - 1)
    assert (status, t_stop, count) == (3, T, want.nfev)


def test_the_dense_output_of_a_step_is_scipys():
    # 101 output times inside the first step (the same initial step as
    # scipy's), against scipy's Dop853DenseOutput of that step
    solver = DOP853(lambda t, y: OSCILLATOR @ y, 0.0, np.array([0.3, 1.0]),
                    T, rtol=1e-6, atol=1e-9)
    solver.step()
    inside = np.linspace(0.0, solver.t, 101)
    t_eval = np.append(inside, T)
    _, _, _, _, out = run(template(OSCILLATOR), (0.3, 1.0), 1e-6, 1e-9,
                          t_eval=t_eval)
    np.testing.assert_allclose(out[:, :101], solver.dense_output()(inside),
                               rtol=0, atol=1e-15)
    # 7th order between the steps: the interpolant is near the solution
    exact = np.array([0.3 * np.cos(inside) + np.sin(inside),
                      -0.3 * np.sin(inside) + np.cos(inside)])
    assert np.abs(out[:, :101] - exact).max() < 1e-8


def test_global_error_is_proportional_to_the_tolerance():
    module = template(OSCILLATOR)
    errors, steps = [], []
    for rtol in RTOLS:
        errors.append(oscillator_error(run(module, (1.0, 0.0), rtol,
                                           1e-3 * rtol)[4]))
        steps.append(scipy_steps(OSCILLATOR, (1.0, 0.0), T, rtol,
                                 1e-3 * rtol))
    check_proportional(np.array(errors), np.array(steps))


def check_proportional(errors, steps):
    """Error ~ C tol with C of order one; steps ~ tol^(-1/8)."""
    ratio = errors / RTOLS
    assert np.all((ratio > 0.03) & (ratio < 3.0)), ratio
    slope = np.polyfit(np.log(RTOLS), np.log(errors), 1)[0]
    assert 0.85 < slope < 1.15, slope
    # 10^(5/8) = 4.2 times the steps for a tolerance 1e5 times tighter,
    # less for the few steps of the start (each at most 10 times the
    # one before from a first step of 1e-3 s), which both runs take
    assert 2.5 < steps[-1] / steps[0] < 6.0, steps


def test_fewer_evaluations_than_rk45_at_tight_tolerances():
    # the point of an 8th-order pair: at rtol 1e-10 it takes about 1/4
    # of RK45's evaluations on the oscillator (scipy's counts)
    for rtol in (1e-10, 1e-12):
        counts = [run(template(OSCILLATOR, m), (1.0, 0.0), rtol,
                      1e-3 * rtol)[3] for m in ("RK45", "DOP853")]
        ref = [solve_ivp(lambda t, y: OSCILLATOR @ y, (0.0, T), (1.0, 0.0),
                         method=m, t_eval=T_EVAL, rtol=rtol,
                         atol=1e-3 * rtol).nfev for m in ("RK45", "DOP853")]
        assert counts == ref
        assert counts[1] < counts[0] / 2.5


def test_a_state_bound_stops_at_its_closed_form_crossing():
    status, t_stop, index, nfev, out = run(
        template(OSCILLATOR), (0.0, 1.0), 1e-10, 1e-13, watch=[0],
        bounds=[0.5])
    assert (status, index) == (2, 0)          # p = sin t reaches 1/2 ...
    assert abs(t_stop - np.pi / 6) < 1e-9     # ... at pi/6 (the 7th-order
    np.testing.assert_allclose(out[:, 0], [0.0, 1.0])   # interpolant)
    assert np.isnan(out[:, 1:]).all()         # t = 1, 2, ... are past it


def test_a_non_finite_derivative_stops_the_solver_at_once():
    # a NaN initial step fails the step-size check at t0 (scipy's own
    # loop compares NaN and never returns: not run here)
    module = template([[np.nan]])
    status, t_stop, index, nfev, out = run(module, (1.0,), 1e-6, 1e-9)
    assert (status, t_stop, index, nfev) == (1, 0.0, -1, 2)
    assert out[0, 0] == 1.0 and np.isnan(out[0, 1:]).all()


def test_the_method_is_scipys_tableau_and_controller():
    from scipy.integrate._ivp import rk

    assert dop853._EXPONENT == -1.0 / 8.0     # estimator of order 7
    assert (dop853._NS, dop853._NK, dop853._NQ) == (12, 16, 7)
    for name in ("A", "B", "C", "E3", "E5", "D", "A_EXTRA", "C_EXTRA"):
        np.testing.assert_array_equal(getattr(dop853, f"_{name}"),
                                      getattr(rk.DOP853, name))
    np.testing.assert_array_equal(dop853._A_EXTRA,
                                  dop853_coefficients.A[13:])
    assert (dopri._SAFETY, dopri._MIN_FACTOR, dopri._MAX_FACTOR) == (
        rk.SAFETY, rk.MIN_FACTOR, rk.MAX_FACTOR)


def test_a_module_holds_only_its_method():
    rk45, dop = dopri.source("RK45"), dopri.source("DOP853")
    assert dopri.DRIVER in rk45 and dopri.DRIVER in dop
    assert "_E5" in dop and "_E5" not in rk45
    assert "_P," not in dop
    with pytest.raises(ValueError, match=r"^method: the compiled integrator "
                                         r"runs one of \['RK45', 'DOP853'\], "
                                         r"got 'LSODA'"):
        dopri.source("LSODA")


def test_each_method_has_its_own_generated_module():
    # loading a module compiles nothing (numba compiles on first call)
    control = pytest.importorskip("control")
    pytest.importorskip("numba")
    from mrac_control.engine.codegen import LoopCode

    code = LoopCode(oscillator_loop(control))
    rk45 = code.module(True)
    dop = code.module(True, method="DOP853")
    assert rk45 is code.module(True, method="RK45")
    assert dop is code.module(True, method="DOP853")
    assert rk45.__name__ != dop.__name__
    assert hasattr(dop, "_E5") and not hasattr(rk45, "_E5")
    assert code.module(False, method="DOP853") is code.module(False)


def oscillator_loop(control):
    plant = control.ss(OSCILLATOR, np.zeros((2, 1)), np.eye(2),
                       np.zeros((2, 1)), name="osc", inputs="u",
                       outputs=["p", "q"], states=["p", "q"])
    return control.interconnect([plant], inplist=["osc.u"],
                                outlist=["osc.p", "osc.q"], name="osc_loop")


@pytest.fixture(scope="module")
def compiled_oscillator():
    """integrate(z0, rtol, atol, max_steps) on the compiled DOP853."""
    control = pytest.importorskip("control")
    pytest.importorskip("numba")
    from mrac_control.engine.codegen import LoopCode
    from mrac_control.engine.runners import integrate_group

    code = LoopCode(oscillator_loop(control))

    def integrate(z0, rtol, atol, max_steps=None):
        group = types.SimpleNamespace(
            code=code, z0=np.atleast_2d(z0),
            theta=np.atleast_2d(code.theta(None, T)),
            table=np.zeros((1, 1, T_EVAL.size)))
        return integrate_group(group, T_EVAL, rtol=rtol, atol=atol,
                               max_step=np.inf, gain_bound=None,
                               max_steps=max_steps, engine="compiled_dopri",
                               parallel=False, method="DOP853")
    return integrate


@pytest.mark.numba
def test_the_compiled_dop853_is_scipys(compiled_oscillator):
    errors, steps = [], []
    for rtol in RTOLS:
        atol = 1e-3 * rtol
        want = solve_ivp(lambda t, y: OSCILLATOR @ y, (0.0, T), (1.0, 0.0),
                         method="DOP853", t_eval=T_EVAL, rtol=rtol,
                         atol=atol)
        steps.append(scipy_steps(OSCILLATOR, (1.0, 0.0), T, rtol, atol))
        outcome = compiled_oscillator((1.0, 0.0), rtol, atol, steps[-1])
        assert (outcome.status[0], outcome.nfev[0]) == (0, want.nfev)
        np.testing.assert_allclose(outcome.states[0], want.y, rtol=0,
                                   atol=agreement(rtol))
        errors.append(oscillator_error(outcome.states[0]))
        spent = compiled_oscillator((1.0, 0.0), rtol, atol, steps[-1] - 1)
        assert (spent.status[0], spent.t_stop[0]) == (3, T)
    check_proportional(np.array(errors), np.array(steps))
