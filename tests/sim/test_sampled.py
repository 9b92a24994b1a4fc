"""The sampled mode of simulate against hand-written loops and closed forms."""

import control as ct
import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

import mrac_control as mc
from mrac_control import twr
import types
from mrac_control.sim._sampling import (_check_systems, _delays, _quantize,
                                        _quantizer, _Wiring)
from mrac_control.sim.sampled import (_exogenous, _output_diverged,
                                      _state_diverged)

A = np.array([[0.0, 1.0], [2.0, -0.5]])       # unstable open loop
BU = np.array([[0.0], [1.0]])
K = np.array([[6.0, 3.0]])                      # u = -K y + w
TS, T = 0.1, 3.0
X0 = np.array([1.0, -0.5])
#: The tolerances of these comparisons (tighter than simulate's default).
TIGHT = {"rtol": 1e-8, "atol": 1e-10}


def grid(T_end, Ts, per_sample=10):
    """Output times: `per_sample` per sample interval, then the horizon."""
    return np.linspace(0.0, T_end, int(round(T_end / Ts)) * per_sample + 1)


def run(plant, controller, T_end, inputs=0.0, initial_state=None, *,
        guards=None, timepts=None, **options):
    """simulate on the sampled loop, at TIGHT tolerances."""
    loop = mc.sampled_system(plant, controller, **options)
    timepts = grid(T_end, loop.sample_time) if timepts is None else timepts
    return mc.simulate(loop, timepts, inputs, initial_state, guards=guards,
                       **TIGHT)


def plant():
    return ct.ss(A, BU, np.eye(2), 0, inputs=["u"], outputs=["y0", "y1"],
                 states=["p0", "p1"], name="plant")


def controller(Ts=TS):
    """u[k] = -K y[k] + w - ki z[k], z[k+1] = z[k] + Ts y0[k]."""
    ki = 1.5
    return ct.ss([[1.0]], [[Ts, 0.0, 0.0]], [[-ki]],
                 np.hstack([-K, [[1.0]]]), dt=Ts,
                 inputs=["y0", "y1", "w"], outputs=["u"], states=["z"],
                 name="pi"), ki


def zoh(Ts):
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n:] = A, BU
    E = scipy.linalg.expm(M * Ts)
    return E[:n, :n], E[:n, n:]


def closed_form(Ts, w, delay=0, quant=None, nsteps=None):
    """Exact sampled-data recursion with whole-sample delay."""
    Ad, Bd = zoh(Ts)
    nsteps = nsteps or int(round(T / Ts))
    ki = 1.5
    xs, x, z, us = [X0], X0.copy(), 0.0, []
    for k in range(nsteps):
        y = xs[max(k - delay, 0)]
        if quant:
            y = quant * np.round(y / quant)
        u = float((-K @ y)[0] + w - ki * z)
        us.append(u)
        z = z + Ts * y[0]
        x = Ad @ x + Bd[:, 0] * u
        xs.append(x)
    return np.array(xs), np.array(us)


def test_matches_a_hand_written_hold_loop_and_the_closed_form():
    w = 0.4
    resp = run(plant(), controller()[0], T, [w], {"plant": X0})
    xs, us = closed_form(TS, w)
    # at the samples: what the controller read and what it wrote
    np.testing.assert_allclose(resp.samples.inputs[:2].T, xs[:-1], atol=1e-8)
    np.testing.assert_allclose(resp.samples.outputs[0], us, atol=1e-8)
    # hand-written sample-and-hold loop with solve_ivp between samples
    x, z, fine_t, fine_x = X0.copy(), 0.0, [], []
    for k in range(int(round(T / TS))):
        u = float((-K @ x)[0] + w - 1.5 * z)
        z += TS * x[0]
        t_eval = np.minimum(k * TS + TS * np.arange(11) / 10, (k + 1) * TS)
        sol = solve_ivp(lambda t, s: A @ s + BU[:, 0] * u, (k * TS, (k + 1) * TS),
                        x, t_eval=t_eval, rtol=1e-10, atol=1e-12)
        fine_t.append(sol.t[:-1])
        fine_x.append(sol.y[:, :-1])
        x = sol.y[:, -1]
    fine_t = np.concatenate(fine_t + [[T]])
    fine_x = np.hstack(fine_x + [x[:, None]])
    np.testing.assert_allclose(resp.time, fine_t, atol=1e-12)
    np.testing.assert_allclose(resp.outputs[:2], fine_x, atol=1e-7)
    np.testing.assert_allclose(resp.states[:2, -1], xs[-1], atol=1e-7)
    # between samples: x(t_k + s) = exp(A s) x_k + Gamma(s) u_k
    Ad, Bd = zoh(0.04)
    k = 7
    np.testing.assert_allclose(resp.outputs[:2, 10 * k + 4],
                               Ad @ xs[k] + Bd[:, 0] * us[k], atol=1e-7)
    # the command is held on the fine grid
    np.testing.assert_allclose(resp.outputs[2, 10 * k:10 * k + 10], us[k])


def test_whole_sample_delay_matches_the_closed_form():
    resp = run(plant(), controller()[0], T, [0.0], {"plant": X0}, delay=2)
    xs, us = closed_form(TS, 0.0, delay=2)
    np.testing.assert_allclose(resp.samples.outputs[0], us, atol=1e-8)


def test_fractional_delay_reads_the_plant_between_samples():
    resp = run(plant(), controller()[0], T, [0.0], {"plant": X0},
               delay=1.5)
    v, u = resp.samples.inputs[:2], resp.samples.outputs[0]
    Ad, Bd = zoh(TS)
    Ah, Bh = zoh(TS / 2)
    # samples 0 and 1 read y(0) (the plant rests at X0 before t = 0)
    np.testing.assert_allclose(v[:, 0], X0)
    np.testing.assert_allclose(v[:, 1], X0)
    x = X0.copy()
    states = [x]
    for k in range(len(u) - 1):
        x = Ad @ x + Bd[:, 0] * u[k]
        states.append(x)
    for k in range(2, len(u)):
        m = k - 2   # t_k - 1.5 Ts = t_m + Ts/2
        np.testing.assert_allclose(v[:, k], Ah @ states[m] + Bh[:, 0] * u[m],
                                   atol=1e-7)


def test_quantised_measurements_and_commands():
    q = 0.05
    resp = run(plant(), controller()[0], T, [0.0], {"plant": X0},
               quantization={"y0": q, "y1": q})
    xs, us = closed_form(TS, 0.0, quant=q)
    np.testing.assert_allclose(resp.samples.outputs[0], us, atol=1e-8)
    coarse = run(plant(), controller()[0], T, [0.0], {"plant": X0},
                 quantization=0.25)
    steps = coarse.samples.outputs[0] / 0.25
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-12)


def test_stability_limit_of_a_sampled_integrator():
    # x' = u, u[k] = -k x[k]: x[k+1] = (1 - k Ts) x[k], stable iff k Ts < 2
    integ = ct.ss(0, 1, 1, 0, inputs=["u"], outputs=["y"], name="integrator")
    k = 10.0
    for Ts, stable in ((0.19, True), (0.21, False)):
        gain = ct.ss([], [], [], [[-k]], inputs=["y"], outputs=["u"], dt=Ts)
        resp = run(integ, gain, 20.0, 0.0, [1.0], guards=mc.Guards(
            state_bound=1e3, on_divergence="flag"))
        assert resp.diverged is (not stable)
        if stable:
            assert abs(resp.states[0, -1]) < 1e-3
        else:
            assert resp.divergence.signal == "x[0]"


def mrac_linear(Ts=None):
    sc = twr.paper_scenario()
    lin = twr.linearized_plant(*sc.operating_point())
    P = mc.lyapunov_matrix(sc.Am, sc.Q)
    law = mc.adaptive_law(lin.B, P, dt=Ts)
    ref = mc.reference_model(sc.Am, sc.Bm, dt=Ts)
    return sc, lin, law, ref


@pytest.mark.filterwarnings("ignore::mrac_control.MatchingWarning")
def test_sampled_loop_converges_to_the_continuous_one_at_first_order():
    T_end = 3.0
    sc, lin, law, ref = mrac_linear()
    _, loop = mc.create_mrac_iosystem(lin, ref, sc.Q)
    x0 = mc.initial_state(loop, {lin.name: sc.initial_error(),
                                 "mrac": mc.initial_state(law)})
    exact = ct.input_output_response(
        loop, [0, T_end], np.zeros((3, 2)), x0, solve_ivp_method="RK45",
        solve_ivp_kwargs={"rtol": 1e-11, "atol": 1e-12}).states[:, -1]
    exact = np.concatenate([exact[:3], exact[6:]])   # x and K (xm stays 0)
    errors = []
    for Ts in (0.02, 0.01, 0.005):
        _, _, law_d, ref_d = mrac_linear(Ts)
        digital = ct.interconnect([law_d, ref_d], inputs=[
            *(f"x[{i}]" for i in range(3)), *(f"r[{k}]" for k in range(3))],
            outputs=["u[0]", "u[1]"], dt=Ts)
        resp = run(lin, digital, T_end, 0.0, {
            "plant": sc.initial_error(),
            "controller": np.concatenate([mc.initial_state(law),
                                          np.zeros(3)])})
        errors.append(np.abs(resp.states[:15, -1] - exact).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 0.05   # gains ~ 4: about 1 %
    assert np.all((orders > 0.85) & (orders < 1.15)), orders


@pytest.mark.parametrize("change, pattern", [
    ({"sample_time": 0.0}, r"^sample_time: must be > 0"),
    ({"sample_time": -0.1}, r"^sample_time: must be > 0"),
    ({"timepts": [0.0, 0.05]}, r"^sample_time: must not exceed"),
    ({"timepts": [0.5, 1.0]}, r"^timepts: a sampled loop starts at"),
    ({"timepts": [0.0, 0.0]}, r"^timepts: must be at least two strictly"),
    ({"delay": 31}, r"^delay: .* not shorter than the horizon"),
    ({"delay": -1}, r"^delay: must be >= 0"),
    ({"delay": {"w": 1}}, r"^delay: \['w'\] are not measured"),
    ({"quantization": 0.0}, r"^quantization: must be > 0"),
    ({"quantization": {"y0": -0.1}}, r"^quantization\['y0'\]: must be > 0"),
    ({"quantization": {"nope": 0.1}}, r"^quantization: \['nope'\]"),
    ({"initial_state": [1.0]}, r"^initial_state: expected 3 entries"),
    ({"initial_state": {"plant": [1.0]}},
     r"^initial_state\['plant'\]: expected 2 entries"),
    ({"initial_state": {"robot": X0}}, r"^initial_state: keys \['robot'\]"),
    ({"inputs": [0.0, 1.0]}, r"^inputs: expected a scalar, 1 entries"),
    ({"engine": "compiled"}, r"^engine: a sampled loop runs on 'python'"),
    ({"guards": mc.Guards(max_steps=100)}, r"^guards: max_steps is not"),
    ({"guards": mc.Guards(bounds={"y0": 1.0})}, r"^bounds: no state or "
                                                r"controller output named"),
    ({"guards": mc.Guards(gain_bound=5.0)}, r"^gain_bound: the system has "
                                            r"no adaptive gains"),
])
def test_a_bad_argument_names_itself(change, pattern):
    args = {"sample_time": TS, "delay": 0.0, "quantization": None,
            "timepts": grid(T, TS), "inputs": [0.0],
            "initial_state": {"plant": X0}, "engine": "python",
            "guards": None}
    args.update(change)
    with pytest.raises(ValueError, match=pattern):
        loop = mc.sampled_system(plant(), controller(TS)[0],
                                 sample_time=args["sample_time"],
                                 delay=args["delay"],
                                 quantization=args["quantization"])
        mc.simulate(loop, args["timepts"], args["inputs"],
                    args["initial_state"], engine=args["engine"],
                    guards=args["guards"])


def test_the_sample_time_is_the_controllers_dt_unless_given():
    assert mc.sampled_system(plant(), controller(0.05)[0]).sample_time == 0.05
    static = ct.ss([], [], [], -K, inputs=["y0", "y1"], outputs=["u"])
    with pytest.raises(ValueError, match=r"^sample_time: needed, the "
                                         r"controller"):
        mc.sampled_system(plant(), static)
    assert mc.sampled_system(plant(), static, sample_time=0.2).sample_time \
        == 0.2
    with pytest.raises(TypeError, match=r"^plant: expected a control IO"):
        mc.sampled_system("plant", controller()[0])


def test_time_bases_are_checked():
    discrete_plant = ct.sample_system(plant(), TS)
    with pytest.raises(ValueError, match=r"^plant: must be a continuous"):
        mc.sampled_system(discrete_plant, controller()[0])
    cont = ct.ss([[-1.0]], [[1.0, 0, 0]], [[1.0]], [[0.0, 0, 0]],
                 inputs=["y0", "y1", "w"], outputs=["u"])
    with pytest.raises(ValueError, match=r"^sample_time: needed"):
        mc.sampled_system(plant(), cont)
    with pytest.raises(ValueError, match=r"^controller: must be a discrete"):
        mc.sampled_system(plant(), cont, sample_time=TS)
    with pytest.raises(ValueError, match=r"^controller: must be a discrete"):
        mc.sampled_system(plant(), controller(0.05)[0], sample_time=TS)


def test_inputs_on_the_time_grid_are_interpolated_like_a_function():
    # w(t) = t as a row on the grid and as a function give the same run
    timepts = grid(T, TS)
    on_grid = run(plant(), controller()[0], T, timepts[None, :],
                  {"plant": X0})
    function = run(plant(), controller()[0], T, lambda t: [t], {"plant": X0})
    np.testing.assert_allclose(on_grid.states, function.states, atol=1e-12)
    np.testing.assert_allclose(on_grid.samples.inputs[2],
                               TS * np.arange(30), atol=1e-12)


def test_output_times_off_the_samples_read_the_same_trajectory():
    # the samples and the integration do not depend on the output times
    fine = run(plant(), controller()[0], T, [0.4], {"plant": X0})
    odd = run(plant(), controller()[0], T, [0.4], {"plant": X0},
              timepts=np.linspace(0.0, T, 37))
    np.testing.assert_allclose(odd.samples.outputs, fine.samples.outputs,
                               atol=1e-12)
    np.testing.assert_allclose(odd.states[:, -1], fine.states[:, -1],
                               atol=1e-12)
    np.testing.assert_allclose(odd.time, np.linspace(0.0, T, 37))


def unstable_pair(Ts=0.01):
    """x' = x + u + w under u = 0.5 x: continuous, and sampled every Ts."""
    p = ct.ss(1.0, [[1.0, 1.0]], 1.0, 0.0, inputs=["u", "w"], outputs="y",
              states="x", name="p")
    gain = ct.ss([], [], [], 0.5, inputs="y", outputs="u", name="k")
    loop = ct.interconnect([p, gain], inputs=["w"], outputs=["y", "u"])
    digital = ct.ss([], [], [], 0.5, inputs="y", outputs="u", dt=Ts,
                    name="k")
    return loop, mc.sampled_system(p, digital)


@pytest.mark.parametrize("label, own, bound", [
    ("p_x", "x", 10.0), ("u", "u", 5.0)])
def test_a_bound_stops_both_modes_with_the_same_report(label, own, bound):
    # x = e^{1.5 t} continuously: |x| = 10 (|u| = 5) at t* = ln(10) / 1.5;
    # sampled, x grows a little slower and is checked at the samples. The
    # interconnected loop names the state p_x, the sampled loop keeps the
    # plant's own label x.
    loop, sampled = unstable_pair()
    timepts = np.linspace(0.0, 3.0, 301)
    cont = mc.simulate(loop, timepts, 0.0, [1.0], guards=mc.Guards(
        bounds={label: bound}, on_divergence="flag")).divergence
    samp = mc.simulate(sampled, timepts, 0.0, [1.0], guards=mc.Guards(
        bounds={own: bound}, on_divergence="flag")).divergence
    assert (cont.reason, cont.signal, cont.bound) == ("bound", label, bound)
    assert (samp.reason, samp.signal, samp.bound) == ("bound", own, bound)
    assert cont.time == pytest.approx(np.log(10.0) / 1.5, rel=1e-5)
    # x(t_k) = (1.5 e^{Ts} - 0.5)^k: the first sample at or past 10 (or
    # with u = 0.5 x past 5) ends the run
    growth = 1.5 * np.exp(0.01) - 0.5
    first = int(np.ceil(np.log(10.0) / np.log(growth)))
    assert samp.time == pytest.approx(0.01 * first, abs=1e-9)
    assert abs(samp.value) >= bound
    with pytest.raises(mc.DivergenceError) as info:
        mc.simulate(sampled, timepts, 0.0, [1.0],
                    guards=mc.Guards(bounds={own: bound}))
    assert (info.value.reason, info.value.signal) == ("bound", own)


@pytest.mark.filterwarnings("ignore::mrac_control.MatchingWarning")
def test_a_gain_bound_stops_both_modes_with_the_same_report():
    sc, lin, law, ref = mrac_linear()
    _, loop = mc.create_mrac_iosystem(lin, ref, sc.Q)
    x0 = mc.initial_state(loop, {lin.name: sc.initial_error(),
                                 "mrac": mc.initial_state(law)})
    Ts = 0.005
    _, _, law_d, ref_d = mrac_linear(Ts)
    digital = ct.interconnect([law_d, ref_d], inputs=[
        *(f"x[{i}]" for i in range(3)), *(f"r[{k}]" for k in range(3))],
        outputs=["u[0]", "u[1]"], dt=Ts)
    guards = mc.Guards(gain_bound=1.05, on_divergence="flag")
    timepts = np.linspace(0.0, 2.0, 401)
    cont = mc.simulate(loop, timepts, np.zeros((3, 401)), x0,
                       guards=guards).divergence
    samp = mc.simulate(mc.sampled_system(lin, digital), timepts, 0.0,
                       {"plant": sc.initial_error(),
                        "controller": np.concatenate(
                            [mc.initial_state(law), np.zeros(3)])},
                       guards=guards).divergence
    assert cont.reason == samp.reason == "bound"
    assert cont.bound == samp.bound == 1.05
    # the same gain, named as each loop names its law's states
    assert cont.signal.split("K")[-1] == samp.signal.split("K")[-1]
    assert "K1" in cont.signal
    assert samp.time == pytest.approx(cont.time, abs=0.05)


def test_the_state_bound_is_one_guard_of_both_modes():
    loop, sampled = unstable_pair()
    timepts = np.linspace(0.0, 3.0, 301)
    guards = mc.Guards(state_bound=10.0, on_divergence="flag")
    cont = mc.simulate(loop, timepts, 0.0, [1.0], guards=guards).divergence
    samp = mc.simulate(sampled, timepts, 0.0, [1.0], guards=guards).divergence
    assert (cont.reason, cont.signal, cont.bound) == ("bound", "p_x", 10.0)
    assert (samp.reason, samp.signal, samp.bound) == ("bound", "x", 10.0)
    assert cont.time == pytest.approx(np.log(10.0) / 1.5, rel=1e-5)
    # 'auto': no state bound on the continuous engines, 1e8 sampled
    assert not mc.simulate(loop, timepts, 0.0, [1.0]).diverged
    err = mc.simulate(sampled, np.linspace(0.0, 20.0, 201), 0.0, [1.0],
                      guards=mc.Guards(on_divergence="flag")).divergence
    assert (err.signal, err.bound) == ("x", 1e8)


# ----------------------------------------------------------------------
# The sampled loop's parts, on hand-made cases (no full simulation).
#
# Signal wiring with an exogenous input of each side, quantisation and
# delays by hand, and the divergence checks at their boundaries: a value
# exactly on its bound, NaN, a gain bound placed after the plant's states.

OK = types.SimpleNamespace(success=True, message="")


def _plant():
    return ct.nlsys(lambda t, x, u, p: -x + u[0], lambda t, x, u, p: np.r_[x, 2 * x],
                    inputs=["u", "d"], outputs=["y", "y2"], states=["x"],
                    name="plant")


def _controller(dt=0.1):
    return ct.nlsys(lambda t, z, v, p: z, lambda t, z, v, p: np.r_[v[0], v[1]],
                    inputs=["y", "r", "w"], outputs=["u", "spare"],
                    states=["K"], dt=dt, name="ctrl")


def test_wiring_routes_commands_measurements_and_both_exogenous_sides():
    w = _Wiring(_plant(), _controller())
    assert w.commands == ["u"] and w.measured == ["y"]
    assert w.exogenous == ["d", "r", "w"]   # the plant's, then the controller's
    exo = np.array([10.0, 20.0, 30.0])
    np.testing.assert_array_equal(w.plant_input(np.array([1.5]), exo), [1.5, 10.0])
    np.testing.assert_array_equal(w.controller_input(np.array([4.0]), exo),
                                  [4.0, 20.0, 30.0])
    clash = ct.nlsys(None, lambda t, x, u, p: u, inputs=["y"], outputs=["y"],
                     dt=0.1)
    with pytest.raises(ValueError, match=r"^controller: outputs \['y'\] are also"):
        _Wiring(_plant(), clash)
    unrelated = ct.nlsys(None, lambda t, x, u, p: u, inputs=["y"],
                         outputs=["q"], dt=0.1)
    with pytest.raises(ValueError, match="^controller: none of its outputs"):
        _Wiring(_plant(), unrelated)


def test_exogenous_inputs_constant_callable_on_the_grid_and_scalar():
    system = types.SimpleNamespace(ninputs=2, input_labels=["a", "b"])
    grid = np.array([0.0, 1.0, 2.0])
    assert list(_exogenous(0.0, system, grid)(3.0)) == [0.0, 0.0]
    assert list(_exogenous([1.0, 2.0], system, grid)(3.0)) == [1.0, 2.0]
    assert list(_exogenous(lambda t: [t, 2 * t], system, grid)(3.0)) == [3.0,
                                                                          6.0]
    rows = _exogenous([[0.0, 2.0, 4.0], [1.0, 1.0, 0.0]], system, grid)
    np.testing.assert_allclose(rows(0.5), [1.0, 1.0])      # interpolated
    with pytest.raises(ValueError, match="^inputs:"):
        _exogenous(lambda t: [t], system, grid)
    with pytest.raises(ValueError, match="^inputs: has non-finite"):
        _exogenous([1.0, np.nan], system, grid)


def test_quantisation_by_hand():
    steps = _quantizer({"b": 0.5}, ["a", "b", "c"])
    np.testing.assert_array_equal(steps, [0.0, 0.5, 0.0])
    np.testing.assert_array_equal(_quantize(np.array([0.37, 0.74, -1.3]), steps),
                                  [0.37, 0.5, -1.3])
    np.testing.assert_array_equal(_quantizer(0.25, ["a", "b"]), [0.25, 0.25])
    np.testing.assert_array_equal(_quantizer(None, ["a"]), [0.0])
    np.testing.assert_array_equal(_quantize(np.array([0.3, -0.4]),
                                            np.array([0.25, 0.25])), [0.25, -0.5])
    with pytest.raises(ValueError, match=r"^quantization: \['z'\] are neither"):
        _quantizer({"z": 1.0}, ["a"])
    with pytest.raises(ValueError, match=r"^quantization\['a'\]: must be > 0"):
        _quantizer({"a": 0.0}, ["a"])


def test_delays_by_signal():
    np.testing.assert_array_equal(_delays(2, ["a", "b"]), [2.0, 2.0])
    np.testing.assert_array_equal(_delays({"b": 1.5}, ["a", "b"]), [0.0, 1.5])
    np.testing.assert_array_equal(_delays(0, ["a"]), [0.0])
    with pytest.raises(ValueError, match=r"^delay: \['c'\] are not measured"):
        _delays({"c": 1}, ["a", "b"])
    with pytest.raises(ValueError, match="^delay: must be >= 0"):
        _delays(-1, ["a"])


def test_command_bound_is_inclusive_and_catches_nan():
    labels = ["u0", "u1"]
    limits = np.array([5.0, 5.0])
    assert _output_diverged(3, 0.3, np.array([5.0, -5.0]), labels,
                            limits) is None
    assert _output_diverged(3, 0.3, np.array([9.0, 1e9]), labels,
                            np.full(2, np.inf)) is None
    e = _output_diverged(3, 0.3, np.array([1.0, -5.5]), labels, limits)
    assert (e.signal, e.value, e.bound, e.reason) == ("u1", -5.5, 5.0, "bound")
    assert str(e).startswith("simulation (sample 3) diverged at t = 0.3: u1")
    e = _output_diverged(3, 0.3, np.array([np.nan, 9.0]), labels, limits)
    assert e.signal == "u0" and e.reason == "nonfinite"


def test_state_bound_reached_exactly_and_the_first_state_out_is_named():
    labels = ["x", "K0", "K1"]
    limits = np.array([3.0, 2.0, 3.0])          # K0 with a gain bound of 2
    inside = np.array([0.5, 1.9, 0.1])
    assert _state_diverged(1, 0.1, inside, labels, limits, OK) is None
    e = _state_diverged(1, 0.1, np.array([0.5, 2.0, 0.1]), labels, limits, OK)
    assert (e.signal, e.value, e.bound) == ("K0", 2.0, 2.0)
    # a plant state exactly on its bound, before a gain beyond its own
    e = _state_diverged(2, 0.2, np.array([3.0, 2.5, 0.1]), labels, limits, OK)
    assert (e.signal, e.reason, e.bound) == ("x", "bound", 3.0)
    e = _state_diverged(2, 0.2, np.array([np.nan, 0.0, 0.0]), labels, limits,
                        OK)
    assert e.reason == "nonfinite" and e.signal == "x"
    failed = types.SimpleNamespace(success=False, message="step too small")
    e = _state_diverged(4, 0.4, np.array([0.5, -7.0, 1.0]), labels,
                        np.full(3, 30.0), failed)
    assert (e.reason, e.signal, e.value) == ("solver", "K0", -7.0)
    assert "step too small" in str(e)


def test_check_systems_time_bases():
    _check_systems(_plant(), _controller(0.1), 0.1)
    with pytest.raises(ValueError, match="^plant: must be a continuous-time"):
        _check_systems(ct.ss(0.5, 1, 1, 0, dt=0.1), _controller(0.1), 0.1)
    with pytest.raises(ValueError, match="^controller:"):
        _check_systems(_plant(), _controller(0.2), 0.1)
    with pytest.raises(TypeError, match="^controller: expected a control IO"):
        _check_systems(_plant(), "ctrl", 0.1)
