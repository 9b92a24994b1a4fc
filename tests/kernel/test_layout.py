"""Declared parameter layouts: packing, unpacking and refusals."""

import control as ct
import numpy as np
import pytest

import mrac_control as mc
from mrac_control import examples, twr
from mrac_control.kernel import layout as lay
from mrac_control.kernel.law_equations import LAW_LAYOUT, law_update
from mrac_control.twr.models.limits import (LIMITS_LAYOUT, limit_params,
                                             limited_command)
from mrac_control.twr.models.cascade import INNER_LOOPS
from mrac_control.twr.models.robot import ROBOT_LAYOUT
from mrac_control.kernel import Kernel, kernel_system
from mrac_control.kernel.jit import NUMBA, jitable

GAIN = lay.Layout("gain", lay.size("m"), lay.size("n"), lay.real("k", 2.0),
                  lay.code("mode", {"off": 0, "on": 1}, "off"),
                  lay.flag("clip"), lay.array("K", "m", "n"),
                  lay.array("G", "n + m", 2), lay.scratch("work", "2 * n"))


def test_a_vector_is_the_header_then_the_arrays_in_declared_order():
    theta = GAIN.pack(K=[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]],
                      G=np.arange(10.0).reshape(5, 2), mode="on", clip=True)
    # header: m, n, k, mode, clip, start of K, G, work (8 slots)
    np.testing.assert_array_equal(theta[:8], [2, 3, 2.0, 1, 1, 8, 14, 24])
    np.testing.assert_array_equal(theta[8:14], [1, 2, 3, 4, 5, 6])
    np.testing.assert_array_equal(theta[14:24], np.arange(10.0))
    np.testing.assert_array_equal(theta[24:], np.zeros(6))


def test_unpack_returns_what_was_packed_with_names_and_types():
    K = np.array([[1.0, -2.0]])
    values = GAIN.unpack(GAIN.pack(K=K, G=np.ones((3, 2)), k=0.5))
    assert values["m"] == 1 and values["n"] == 2
    assert isinstance(values["m"], int)
    assert values["mode"] == "off" and values["clip"] is False
    assert values["k"] == 0.5
    np.testing.assert_array_equal(values["K"], K)
    assert "work" not in values


def test_the_slots_are_the_header_indices_in_declared_order():
    assert GAIN.slots == (0, 1, 2, 3, 4, 5, 6, 7)
    assert GAIN.slots.K == 5 and GAIN.slots.work == 7


def test_structure_is_the_sizes_codes_and_flags_only():
    a = GAIN.pack(K=np.ones((1, 2)), G=np.ones((3, 2)), k=1.0)
    b = GAIN.pack(K=5 * np.ones((1, 2)), G=np.zeros((3, 2)), k=9.0)
    c = GAIN.pack(K=np.ones((1, 2)), G=np.ones((3, 2)), mode="on")
    assert GAIN.structure(a) == GAIN.structure(b)
    assert GAIN.structure(a) != GAIN.structure(c)
    assert GAIN.structure(a) == (("m", 1), ("n", 2), ("mode", "off"),
                                 ("clip", False))


def test_a_value_of_the_wrong_shape_is_refused_with_its_name():
    with pytest.raises(ValueError, match=r"G: expected shape \(5, 2\)"):
        GAIN.pack(K=np.ones((2, 3)), G=np.ones((4, 2)))


def test_a_size_that_contradicts_an_array_is_refused():
    with pytest.raises(ValueError, match=r"K: expected shape \(2, 3\)"):
        GAIN.pack(m=2, n=3, K=np.ones((1, 3)), G=np.ones((5, 2)))


def test_an_unknown_or_missing_name_is_refused():
    with pytest.raises(TypeError, match=r"^kk: unknown parameter of layout "
                                        r"'gain'"):
        GAIN.pack(K=np.ones((1, 2)), G=np.ones((3, 2)), kk=1.0)
    with pytest.raises(TypeError, match=r"missing parameters \['G'\]"):
        GAIN.pack(K=np.ones((1, 2)))


def test_an_unknown_code_or_a_bad_size_is_refused():
    with pytest.raises(ValueError, match=r"mode: expected one of \['off', "
                                         r"'on'\], got 'auto'"):
        GAIN.pack(K=np.ones((1, 2)), G=np.ones((3, 2)), mode="auto")
    with pytest.raises(ValueError, match="m: expected a size"):
        GAIN.pack(m=1.5, n=2, K=np.ones((1, 2)), G=np.ones((3, 2)))


def test_a_name_declared_twice_is_refused():
    with pytest.raises(ValueError, match=r"names \['k'\] are declared twice"):
        lay.Layout("bad", lay.real("k"), lay.real("k"))


def test_a_nested_vector_keeps_its_own_slots():
    OUTER = lay.Layout("outer", lay.real("a"), lay.nested("inner", GAIN))
    inner = GAIN.pack(K=[[3.0, 4.0]], G=np.ones((3, 2)))
    theta = OUTER.pack(a=7.0, inner=inner)
    start = int(theta[OUTER.slots.inner])
    assert theta[start + GAIN.slots.n] == 2
    K_at = start + int(theta[start + GAIN.slots.K])
    np.testing.assert_array_equal(theta[K_at:K_at + 2], [3.0, 4.0])
    assert OUTER.unpack(theta)["inner"]["n"] == 2


def test_vector_and_matrix_read_the_declared_arrays():
    theta = GAIN.pack(K=[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]],
                      G=np.zeros((5, 2)))
    np.testing.assert_array_equal(lay.matrix(theta, GAIN.slots.K, 2, 3),
                                  [[1, 2, 3], [4, 5, 6]])
    np.testing.assert_array_equal(lay.vector(theta, GAIN.slots.K, 2), [1, 2])


def test_the_law_kernel_reads_its_declared_vector():
    # one gain, scalar plant: dK1/dt = s * x * gamma_x with s = S e
    S, gx, gr = 2.0, 3.0, 5.0
    theta = LAW_LAYOUT.pack(S=[[S]], gamma=np.diag([gx, gr]), p=1, q=0)
    x_plant, x_model, r = 0.7, 0.2, 1.5
    dx = np.zeros(2)
    law_update(0.0, np.zeros(2), np.array([x_plant, x_model, r]), theta, dx)
    s = S * (x_plant - x_model)
    np.testing.assert_allclose(dx, [s * x_plant * gx, -s * r * gr])


def test_the_adaptive_law_declares_its_layout():
    law = mc.adaptive_law([[0.0], [1.0]], np.eye(2))
    assert mc.kernel.kernel_of(law).layout is LAW_LAYOUT


def _law_loop(modification=None):
    # a scalar plant x' = -x + u under the adaptive law
    plant = ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["u[0]"],
                  outputs=["x[0]"], states=["x_p"], name="plant")
    refm = mc.reference_model([[-2.0]], [[2.0]])
    options = {} if modification is None else {"modification": modification}
    law, loop = mc.create_mrac_iosystem(plant, refm, gamma_x=3.0,
                                        gamma_r=3.0, law_options=options)
    return loop


@pytest.mark.numba
def test_a_specialised_module_serves_one_structure_only():
    from mrac_control.engine.codegen import LoopCode
    plain = LoopCode(_law_loop())
    sigma = LoopCode(_law_loop(mc.sigma_modification(0.1)))
    theta_plain, theta_sigma = plain.theta({}, 1.0), sigma.theta({}, 1.0)
    assert plain.structure(theta_plain) != sigma.structure(theta_sigma)
    a = plain.module(True, theta_plain)
    b = sigma.module(True, theta_sigma)
    assert a.__name__ != b.__name__
    assert plain.module(True).__name__ not in (a.__name__, b.__name__)
    # the same structure with other numbers shares the module
    other = plain.theta({"gamma_x": 7.0}, 1.0)
    assert plain.module(True, other) is a
    # rows of two structures fall back to the module that reads them
    law = [b for b, block in enumerate(plain.blocks)
           if block.layout is LAW_LAYOUT][0]
    rows = np.vstack([theta_plain, theta_plain])
    rows[1, int(rows[1, law]) + LAW_LAYOUT.slots.modification] = 1.0
    assert plain.module(True, rows) is plain.module(True)


@pytest.mark.numba
def test_a_specialised_rhs_computes_what_the_general_one_does():
    from mrac_control.engine.codegen import LoopCode
    code = LoopCode(_law_loop(mc.sigma_modification(0.1)))
    theta = code.theta({}, 1.0)
    z = 0.1 + 0.05 * np.arange(code.loop.nstates)
    u = np.array([0.8])
    out = []
    for module in (code.module(True, theta), code.module(True),
                   code.module(False)):
        dz, sig = np.zeros(z.size), np.zeros(module.NSIG)
        module.rhs(0.3, z, u, theta, dz, sig)
        out.append(dz)
    np.testing.assert_allclose(out[0], out[1], rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(out[0], out[2], rtol=1e-14, atol=1e-14)


@pytest.mark.numba
def test_a_specialised_batch_gives_the_general_batch_numbers():
    from mrac_control import twr
    base = twr.paper_scenario()
    runs = [base.replace(posture_a=(0.2, 3.0, psi)) for psi in (0.0, 1.0)]
    general = twr.batch.simulate_batch(runs, horizon=2.0)
    special = twr.batch.simulate_batch(runs, horizon=2.0, specialise=True)
    # the same equations with literal sizes: the same steps, to round-off
    np.testing.assert_allclose(special.states, general.states, rtol=1e-12,
                               atol=1e-12)
    np.testing.assert_array_equal(special.nfev, general.nfev)
    with pytest.raises(TypeError, match="specialise: expected a bool"):
        twr.batch.simulate_batch(runs, horizon=2.0, specialise="yes")


# --- the package's kernels declare their vectors ----------------------

def _blocks(system):
    """The leaf blocks of a (nested) interconnection."""
    for block in getattr(system, "syslist", None) or [system]:
        if block is system:
            yield block
        else:
            yield from _blocks(block)


def _kernel_blocks(loop):
    return [b for b in _blocks(loop) if mc.kernel.kernel_of(b) is not None]


def _undeclared(loop):
    return [b.name for b in _kernel_blocks(loop)
            if mc.kernel.kernel_of(b).layout is None]


_ROBOTS = {
    "kinematic": {},
    "realistic": dict(robot=twr.RobotOptions(
        max_wheel_speed=30.0, noise_std=0.01, time_constant=0.1)),
    "pi loop": dict(robot=twr.RobotOptions(time_constant=0.1),
                    inner_loop="pi", limits=twr.CommandLimits(2.0, 1.0)),
    "adaptive loop": dict(robot=twr.RobotOptions(time_constant=0.1),
                          inner_loop="adaptive"),
    "limited": dict(robot=twr.RobotOptions(max_wheel_speed=30.0),
                    limits=twr.CommandLimits(2.0, 1.0, shield=True)),
    **{f"dynamic {inner}": dict(robot=twr.DynamicRobot(inner=inner))
       for inner in INNER_LOOPS},
}


@pytest.mark.parametrize("robot", sorted(_ROBOTS))
def test_every_kernel_of_every_tracking_loop_declares_its_layout(robot):
    scenario = twr.paper_scenario().replace(**_ROBOTS[robot])
    built = 0
    for controller in sorted(twr.CONTROLLERS):
        try:
            loop, _ = twr.build_loop(scenario, controller)
        except ValueError:
            continue      # a combination the controller refuses
        built += 1
        assert _kernel_blocks(loop), controller
        assert _undeclared(loop) == [], controller
    assert built >= len(twr.CONTROLLERS) // 2


def test_every_kernel_of_the_examples_declares_its_layout():
    from mrac_control.examples import benchmarks, _sources
    loops = [examples.wing_rock_loop(features)[0]
             for features in (True, False, mc.shl(4))]
    loops += [examples.rohrs_loop()[0], examples.rohrs_loop(mc.sigma_modification(0.1))[0],
              benchmarks._l1_plant(),
              _sources.sine_source([[1.0]], [[2.0]], square=True),
              _sources.step_source(1.0, [0.0, 1.0]),
              mc.l1_adaptive_law(-np.eye(2), np.eye(2)[:, :1], gamma=10.0,
                                 bound=5.0)]
    assert all(_kernel_blocks(loop) for loop in loops)
    assert [name for loop in loops for name in _undeclared(loop)] == []


# --- round trips with hand-derived values ----------------------------

def test_the_limits_vector_is_the_two_limits_or_zeros():
    block = limited_command(twr.CommandLimits(1.5, 2.5))
    theta = mc.kernel.kernel_of(block).pack(block.params, 1.0)
    np.testing.assert_array_equal(theta, [1.5, 2.5])
    assert LIMITS_LAYOUT.unpack(theta) == {"limit_speed": 1.5,
                                           "limit_turn_rate": 2.5}
    np.testing.assert_array_equal(LIMITS_LAYOUT.pack(limit_params(None)),
                                  [0.0, 0.0])
    with pytest.raises(ValueError, match="limit_turn_rate: must be >= 0"):
        LIMITS_LAYOUT.pack(limit_speed=1.0, limit_turn_rate=-1.0)


def test_an_integral_law_carries_the_limits_after_its_gains():
    law = twr.kanayama_i_law(Kx=1.0, Ky=2.0, Ktheta=3.0, Kix=4.0, Kiy=5.0,
                             limits=twr.CommandLimits(0.5, 0.25))
    theta = mc.kernel.kernel_of(law).pack(law.params, 1.0)
    np.testing.assert_array_equal(theta, [1, 2, 3, 4, 5, 0.5, 0.25])
    with pytest.raises(ValueError, match="Ky: must be > 0"):
        mc.kernel.kernel_of(law).pack({**law.params, "Ky": -2.0}, 1.0)


def test_the_robot_vector_unpacks_to_its_options():
    # R = 0.2 m, b = 0.5 m, lags of 0.1 s and 0.25 s (rates 10 and 4),
    # slip (0.9, 0.8) from t = 0 and a heading bias of 0.1 from t = 2 s;
    # noise on a 0.5 s grid, seed 3
    options = twr.RobotOptions(
        wheel_radius=0.2, track_width=0.5, max_wheel_speed=12.0,
        saturation="scale", time_constant=(0.1, 0.25), slip=(0.9, 0.8),
        schedule=((2.0, {"heading_bias": 0.1}),), noise_std=0.01,
        noise_spacing=0.5, noise_seed=3, noise_interpolation="linear")
    robot = twr.realistic_robot(options)
    theta = mc.kernel.kernel_of(robot).pack(robot.params, 2.0)
    values = ROBOT_LAYOUT.unpack(theta)
    assert {key: values[key] for key in (
        "wheel_radius", "track_width", "max_wheel_speed", "saturation",
        "lag", "lag_rate_u", "lag_rate_r", "noise", "noise_spacing",
        "noise_interpolation", "segments")} == {
        "wheel_radius": 0.2, "track_width": 0.5, "max_wheel_speed": 12.0,
        "saturation": "scale", "lag": True, "lag_rate_u": 10.0,
        "lag_rate_r": 4.0, "noise": True, "noise_spacing": 0.5,
        "noise_interpolation": "linear", "segments": 2}
    np.testing.assert_array_equal(values["ground"],
                                  [[0.0, 0.9, 0.8, 1.0, 1.0, 0.0],
                                   [2.0, 0.9, 0.8, 1.0, 1.0, 0.1]])
    # the table covers [0, 2] s on the 0.5 s grid: samples 0..4 and more
    count = values["samples"]
    assert count >= 5 and values["noise_table"].shape == (3, count)
    noise = twr.NoiseSignal([0.01] * 3, 0.5, 3, "linear")
    np.testing.assert_array_equal(values["noise_table"],
                                  noise.samples(np.arange(count)))


def test_a_longer_horizon_packs_a_longer_noise_table():
    robot = twr.realistic_robot(twr.RobotOptions(noise_std=0.01,
                                                 noise_spacing=0.1))
    pack = mc.kernel.kernel_of(robot).pack
    short = ROBOT_LAYOUT.unpack(pack(robot.params, 1.0))["samples"]
    long = ROBOT_LAYOUT.unpack(pack(robot.params, 10.0))["samples"]
    assert short >= 11 and long >= 101 and long > short
    quiet = ROBOT_LAYOUT.unpack(pack({**robot.params, "noise_std": None},
                                     10.0))
    assert quiet["noise"] is False and quiet["samples"] == 0


def test_a_field_check_names_the_field():
    CHECKED = lay.Layout("checked", lay.real("k", check=_positive))
    np.testing.assert_array_equal(CHECKED.pack(k=2), [2.0])
    with pytest.raises(ValueError, match="k: must be > 0"):
        CHECKED.pack(k=0.0)


def _positive(value, name):
    if value <= 0:
        raise ValueError(f"{name}: must be > 0, got {value}")
    return value


_SPECIALISED = {
    "robot, adaptive loop, kanayama_i": (dict(
        robot=twr.RobotOptions(noise_std=0.01, time_constant=0.1,
                               max_wheel_speed=30.0, saturation="scale",
                               schedule=((1.0, {"slip": 0.5}),)),
        limits=twr.CommandLimits(2.0, 1.0), inner_loop="adaptive"),
        "kanayama_i"),
    "dynamic cascade, lqr": (dict(robot=twr.DynamicRobot(
        options=twr.DynamicOptions(payload=((1.0, 15.0, 0.8),)))), "lqr"),
}


@pytest.mark.numba
@pytest.mark.parametrize("case", sorted(_SPECIALISED))
def test_a_specialised_robot_loop_computes_what_the_general_one_does(case):
    from mrac_control.engine.codegen import LoopCode
    changes, controller = _SPECIALISED[case]
    loop, x0 = twr.build_loop(twr.paper_scenario().replace(**changes),
                              controller)
    code = LoopCode(loop)
    theta = code.theta({}, 5.0)
    # the robot's codes and flags are structure; its tables' lengths not
    assert any(entry is not None and entry[0][0] in ("robot", "cascade")
               for entry in code.structure(theta))
    z, u = x0 + 0.01 * np.arange(x0.size), np.zeros(loop.ninputs)
    out = []
    for module in (code.module(True, theta), code.module(True)):
        dz, sig, y = (np.zeros(n) for n in (z.size, module.NSIG,
                                             module.NOUT))
        module.rhs(1.3, z, u, theta, dz, sig)
        module.out_fn(1.3, z, u, theta, y, sig)
        out.append(np.concatenate([dz, y]))
    np.testing.assert_array_equal(out[0], out[1])


@jitable
def _halve_update(t, x, u, theta, dx):
    dx[0] = u[0] - 0.5 * x[0]


@jitable
def _copy_output(t, x, u, theta, y):
    y[0] = x[0]


def _hand_pack(params, horizon):
    return np.zeros(0)        # a hand-packed kernel: no declared layout


@pytest.mark.numba
@pytest.mark.skipif(not NUMBA, reason="numba is not installed")
def test_a_loop_without_layouts_gets_the_general_module():
    from mrac_control.engine.codegen import LoopCode
    blocks = [kernel_system(Kernel(_halve_update, _copy_output, _hand_pack,
                                   False), inputs=["u"], outputs=[name],
                            states=["x"], name=f"lag_{name}")
              for name in ("a", "b")]
    loop = ct.interconnect(blocks, inputs="u", outputs=["a", "b"],
                           connections=[["lag_b.u", "lag_a.a"]],
                           inplist=["lag_a.u"])
    code = LoopCode(loop)
    assert [block.layout for block in code.blocks] == [None, None]
    theta = code.theta({}, 1.0)
    # nothing to specialise on: no second module to build and compile
    assert code.module(True, theta) is code.module(True)
    assert code.module(True, np.vstack([theta, theta])) is code.module(True)
