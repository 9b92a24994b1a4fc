"""Fuzzing the public factories and `twr.simulate` (issue 12, item 7).

Hypothesis feeds random shapes, dtypes and values (NaN, inf, complex,
empty, huge, tiny, text, None, ragged lists) -- and, so that the deeper
checks are reached too, nearly valid values -- into each factory. The
property: a call either returns finite results or raises a `ValueError`
or `TypeError` whose message starts with the name of one of its
arguments; never another exception, never a hang (hypothesis'
``deadline`` bounds each case, pytest-timeout each test).
"""

import re
import warnings

import control as ct
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import mrac_control as mc
from mrac_control import twr

SPECIAL = [0.0, -0.0, 1.0, -1.0, 0.5, -2.0, 10.0, np.nan, np.inf, -np.inf,
           1e300, -1e300, 1e-300, 5e-324, 1e-12]
NUMBER = st.one_of(st.sampled_from(SPECIAL),
                   st.floats(allow_nan=True, allow_infinity=True))
ELEMENTS = {float: NUMBER, int: st.integers(-10 ** 6, 10 ** 6),
            complex: st.complex_numbers(allow_nan=True, allow_infinity=True),
            bool: st.booleans()}


def arrays(shape=None):
    """Arrays of any (or the given) shape and of several dtypes."""
    shapes = (hnp.array_shapes(min_dims=0, max_dims=3, min_side=0,
                               max_side=4) if shape is None
              else st.just(shape))
    return st.tuples(st.sampled_from(list(ELEMENTS)), shapes).flatmap(
        lambda ds: hnp.arrays(ds[0], ds[1], elements=ELEMENTS[ds[0]]))


def near(shape, low=-5.0, high=5.0):
    """Nearly valid float arrays of `shape`, now and then one bad entry."""
    good = hnp.arrays(float, shape, elements=st.floats(low, high))
    return st.one_of(good, good, arrays(shape))


ANY = st.one_of(arrays(), NUMBER, st.integers(), st.complex_numbers(),
                st.none(), st.text(max_size=3), st.booleans(),
                st.lists(NUMBER, max_size=4),
                st.just([[1.0, 2.0], [3.0]]), st.just({"a": 1}))


def value(shape=None, **near_kw):
    """A random value, or a nearly valid one of `shape`."""
    return ANY if shape is None else st.one_of(ANY, near(shape, **near_kw))


def outcome(call, names):
    """Run `call`; return its result or None if it raised as it should."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return call()
        except (ValueError, TypeError) as exc:
            pattern = "|".join(re.escape(n) for n in names)
            assert re.match(rf"^({pattern})\b", str(exc)), (
                f"{type(exc).__name__} does not name an argument of "
                f"{sorted(names)}: {exc}")
            return None


def finite(*arrays_):
    for arr in arrays_:
        assert np.all(np.isfinite(np.asarray(arr, dtype=complex)))


FAST = settings(max_examples=300, deadline=2000, database=None,
                suppress_health_check=[HealthCheck.too_slow])
SLOW = settings(max_examples=120, deadline=10000, database=None,
                suppress_health_check=[HealthCheck.too_slow])
pytestmark = pytest.mark.timeout(120)
SIZES = st.integers(1, 3)


@FAST
@given(st.data(), SIZES)
def test_reference_model_and_lyapunov_matrix(data, n):
    Am = data.draw(value((n, n), high=-0.1) | near((n, n)))
    Bm = data.draw(value((n, data.draw(SIZES))))
    Q = data.draw(value((n, n), low=0.1))
    model = outcome(lambda: mc.reference_model(Am, Bm), {"Am", "Bm"})
    if model is not None:
        finite(model.A, model.B)
        assert np.all(np.linalg.eigvals(model.A).real < 0)
    P = outcome(lambda: mc.lyapunov_matrix(Am, Q), {"Am", "Q"})
    if P is not None:
        finite(P)
        assert np.all(np.linalg.eigvalsh(P) > 0)


@FAST
@given(st.data(), SIZES, SIZES)
def test_adaptive_law(data, n, m):
    B = data.draw(value((n, m)))
    P = data.draw(st.one_of(st.just(np.eye(n)), value((n, n))))
    kwargs = {key: data.draw(st.one_of(st.none(), value(shape)))
              for key, shape in (("K1_0", (m, n)), ("K2_0", (m, n)),
                                 ("gamma_x", (n, n)), ("gamma_r", (n, n)))}
    law = outcome(lambda: mc.adaptive_law(B, P, **kwargs),
                  {"B", "P", *kwargs})
    if law is not None:
        finite(mc.initial_state(law))
        u = law.output(0.0, mc.initial_state(law), np.ones(law.ninputs))
        finite(u)


@FAST
@given(st.data(), SIZES)
def test_create_mrac_iosystem(data, n):
    A = data.draw(near((n, n)))
    B = data.draw(near((n, 1)))
    C = data.draw(st.one_of(st.just(np.eye(n)), near((n, n))))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            plant = ct.ss(A, B, C, 0, inputs=["u[0]"],
                          outputs=[f"x[{i}]" for i in range(n)], name="plant")
    except (ValueError, TypeError, np.linalg.LinAlgError):
        return  # python-control's own input: not ours to fuzz
    refmodel = mc.reference_model(-np.eye(n), np.eye(n, 1))
    kwargs = {"Q": data.draw(st.one_of(st.none(), value((n, n), low=0.1))),
              "K1_0": data.draw(st.one_of(st.none(), value((1, n)))),
              "gamma_x": data.draw(st.one_of(st.none(), value()))}
    result = outcome(lambda: mc.create_mrac_iosystem(plant, refmodel,
                                                     **kwargs),
                     {"plant", "refmodel", "B", *kwargs})
    if result is not None:
        law, loop = result
        finite(mc.initial_state(law), mc.initial_state(loop))


SCENARIO_FIELDS = {"posture_a": (3,), "posture_b": (3,), "u_b": None,
                   "r_b": None, "Am": (3, 3), "Bm": (3, 3), "Q": (3, 3),
                   "K1_0": (2, 3), "K2_0": (2, 3), "xm0": (3,), "r": (3,),
                   "gamma_x": (3, 3), "gamma_r": (3, 3),
                   "horizon": None, "output_spacing": None, "law_options": None, "robot": None,
                   "name": None}
ROBOT_FIELDS = ["wheel_radius", "track_width", "max_wheel_speed",
                "saturation", "time_constant", "slip", "noise_std",
                "noise_spacing", "noise_seed", "noise_interpolation",
                "initial_velocity"]


@FAST
@given(st.data(), st.sampled_from(sorted(SCENARIO_FIELDS)))
def test_scenario_fields(data, field):
    bad = data.draw(value(SCENARIO_FIELDS[field]))
    scenario = outcome(lambda: twr.paper_scenario().replace(**{field: bad}),
                       set(SCENARIO_FIELDS))
    if scenario is not None:
        checked = scenario.check()
        finite(checked.Am, checked.Q, checked.K1_0, checked.posture_a,
               *checked.velocities(np.linspace(0, 1, 3)))


@FAST
@given(st.data(), st.sampled_from(ROBOT_FIELDS))
def test_robot_options_fields(data, field):
    bad = data.draw(value((2,)) if field in ("time_constant", "slip",
                                             "initial_velocity")
                    else value((3,)) if field == "noise_std" else value())
    opts = outcome(lambda: twr.RobotOptions(**{field: bad}),
                   set(ROBOT_FIELDS))
    if opts is not None:
        checked = opts.check()
        finite(checked.wheel_radius, checked.track_width,
               checked.initial_velocity)


TRAJECTORIES = {
    twr.straight_line: {"start": (2,), "heading": None, "speed": None,
                        "duration": None},
    twr.circle: {"center": (2,), "radius": None, "speed": None,
                 "start_angle": None, "clockwise": None},
    twr.figure_eight: {"center": (2,), "half_width": None,
                       "half_height": None, "period": None},
    twr.waypoint_path: {"points": (4, 2), "times": (4,), "speed": None,
                        "closed": None},
}


@FAST
@given(st.data(), st.sampled_from(list(TRAJECTORIES)))
def test_trajectories(data, factory):
    fields = TRAJECTORIES[factory]
    kwargs = {key: data.draw(value(shape)) for key, shape in fields.items()
              if data.draw(st.booleans())}
    if factory is twr.waypoint_path:
        kwargs.setdefault("points", [(0, 0), (1, 0), (2, 1), (3, 3)])
    path = outcome(lambda: factory(**kwargs), set(fields))
    if path is not None:
        t = np.linspace(0.0, min(path.duration, 1e6), 5)
        moving = outcome(lambda: path.posture(t), {"t"})
        finite(path.position(t), path.speed(t))
        if moving is not None:
            finite(moving, path.yaw_rate(t))


BASELINES = {
    twr.lqr_law: ({"u_b": None, "r_b": None, "Q": (3, 3), "R": (2, 2)},
                  ("u_b", "r_b")),
    twr.place_law: ({"u_b": None, "r_b": None, "poles": (3,)},
                    ("u_b", "r_b", "poles")),
    twr.kanayama_law: ({"Kx": None, "Ky": None, "Ktheta": None}, ()),
}


@FAST
@given(st.data(), st.sampled_from(list(BASELINES)))
def test_baselines(data, factory):
    fields, required = BASELINES[factory]
    defaults = {"u_b": 2.0, "r_b": 0.5, "poles": [-1.0, -2.0, -3.0]}
    kwargs = {key: (data.draw(value(shape)) if data.draw(st.booleans())
                    else defaults.get(key))
              for key, shape in fields.items()
              if key in required or data.draw(st.booleans())}
    law = outcome(lambda: factory(**kwargs), set(fields))
    if law is not None:
        y = law.output(0.0, np.zeros(law.nstates), np.ones(law.ninputs))
        finite(y)


def sometimes(*good):
    """A valid value half the time, else anything."""
    return st.one_of(st.sampled_from(good), ANY)


SOLVER_OPTIONS = {"method": sometimes("RK45", "LSODA", "rk45", ""),
                  "rtol": sometimes(1e-3, 1e-8, 0.5), "atol": sometimes(1e-6),
                  "max_step": sometimes(1e-3, 0.1),
                  "velocity_bound": sometimes(1.0, None),
                  "windup_factor": sometimes(2.0, None)}
#: Fields of the run's `mc.Guards`.
GUARD_OPTIONS = {"max_steps": sometimes(10, 1000, None),
                 "gain_bound": sometimes(1.5, None)}


@SLOW
@given(st.data(), st.sampled_from(sorted(SCENARIO_FIELDS)))
def test_simulate_short_horizons(data, field):
    scenario = outcome(lambda: twr.paper_scenario().replace(
        **{field: data.draw(value(SCENARIO_FIELDS[field]))}),
        set(SCENARIO_FIELDS))
    if scenario is None:
        scenario = twr.paper_scenario()
    options, guards = ({key: data.draw(strategy)
                        for key, strategy in drawn.items()
                        if data.draw(st.booleans())}
                       for drawn in (SOLVER_OPTIONS, GUARD_OPTIONS))
    T = data.draw(st.one_of(st.sampled_from([0.05, 0.2]), value()))
    resp = outcome(lambda: twr.simulate(scenario, T, guards=mc.Guards(
        on_divergence="flag", max_wall_time=5.0, **guards), **options),
                   {"horizon", "scenario", *SCENARIO_FIELDS, *SOLVER_OPTIONS,
                    *GUARD_OPTIONS, "controller"})
    if resp is not None:
        finite(resp.time, resp.outputs)
        horizon = scenario.horizon if T is None else float(T)
        assert resp.time[-1] <= horizon * (1 + 1e-12)
