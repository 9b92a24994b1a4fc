"""The compiled right-hand side, one inlined function, is the generated one.

The compiled modules take views of literal length without reference
counts (`mrac_control.kernel.views`) and, specialised on a structure,
the blocks' sizes, codes and flags as literals; numba's LLVM inlines
every block equation. What they compute must still be what the
generated Python module computes from the same kernel functions, to
round-off, on every kind of loop: the paper's, the realistic robot's,
every controller, the inner loops, limits, noise, features,
modifications and a loop nested in a loop. Compiling a structure costs 10-20 s of CPU,
so a few structures that hold every kind of block are compiled; on every
structure the tests build, the module specialised on it (its literal
tables, run in Python on the same kernels) equals the general one. And
a module specialised on one structure must never serve another.
"""

import pathlib

import numpy as np
import pytest

import mrac_control as mc
from mrac_control import twr
from mrac_control.engine.codegen import LoopCode, _load

pytest.importorskip("numba")

LIMITS = twr.CommandLimits(speed=3.0, turn_rate=2.0)
REALISTIC = twr.RobotOptions(max_wheel_speed=15.0, saturation="scale",
                             time_constant=0.2, slip=0.9, noise_std=0.02,
                             noise_spacing=0.1)
EIGHT = twr.trajectory_scenario(twr.figure_eight(), offset=(0.5, -0.5, 0.3),
                                horizon=5.0)
PAPER = twr.paper_scenario().replace(horizon=5.0)
RBF = mc.rbf(np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.1], [0.0, 0.4, -0.2]]),
             0.7, bias=True)

#: name -> (scenario, controller): compiled, one structure each (a compile
#: of some 10-20 s of CPU each, so a few that hold every kind of block).
COMPILED = {
    "paper": (PAPER, "mrac"),
    "realistic-rbf-projection": (EIGHT.replace(
        robot=REALISTIC, limits=LIMITS, law_options={
            "features": RBF, "modification": mc.projection(2.0)}), "mrac"),
    "adaptive-inner-loop-integral": (PAPER.replace(
        robot=REALISTIC, limits=LIMITS, inner_loop=twr.InnerLoop(
            "adaptive", {"harmonics": 1, "rate_feature": True})),
        "mrac_integral"),
    "pi-inner-loop-noise-lqi": (PAPER.replace(
        robot=twr.RobotOptions(time_constant=0.1, noise_std=0.01,
                               noise_interpolation="linear"),
        limits=LIMITS, inner_loop="pi"), "lqi"),
}
ROBOT = twr.RobotOptions(slip=(1.0, 0.4), time_constant=0.1,
                         max_wheel_speed=40.0, noise_std=0.01)
INNER_LOOPS = [None, "pi", "adaptive",
               twr.InnerLoop("adaptive", {"drive": "servo"}),
               twr.InnerLoop("adaptive", {"harmonics": 1,
                                          "rate_feature": True})]
CONTROLLERS = sorted(set(twr.CONTROLLERS) - {"mrac_saturation"})
LAWS = {"bias": {"features": "bias"}, "states": {"features": "states"},
        "rbf": {"features": RBF}, "sigma": {
            "modification": mc.sigma_modification(0.3)},
        "e-mod": {"modification": mc.e_modification(0.5)},
        "deadzone": {"modification": mc.dead_zone(0.3)},
        "transpose": {"law_form": "transpose"}}


def _states(loop, x0, rng):
    z = np.asarray(x0, float) + rng.normal(0.0, 0.3, loop.nstates)
    uin = np.concatenate([rng.uniform(0.5, 2.0, 1), rng.uniform(-1.0, 1.0, 1),
                          rng.normal(size=loop.ninputs - 2)])
    return rng.uniform(0.0, 4.5), z, uin


def _evaluate(module, code, theta, t, z, uin, outputs=True):
    dz = np.zeros(len(code.state_labels))
    module.rhs(t, z, uin, theta.copy(), dz, np.zeros(module.NSIG))
    if not outputs:
        return dz, None
    y = np.zeros(len(code.output_labels))
    module.out_fn(t, z, uin, theta.copy(), y, np.zeros(module.NSIG))
    return dz, y


def _assert_same(modules, code, theta, loop, x0, rng, outputs=True):
    want, got = modules
    for _ in range(3):
        t, z, uin = _states(loop, x0, rng)
        want_dz, want_y = _evaluate(want, code, theta, t, z, uin, outputs)
        got_dz, got_y = _evaluate(got, code, theta, t, z, uin, outputs)
        assert np.all(np.isfinite(want_dz)) and np.any(want_dz != 0)
        np.testing.assert_allclose(got_dz, want_dz, rtol=1e-14, atol=1e-14)
        if outputs:
            np.testing.assert_allclose(got_y, want_y, rtol=1e-14,
                                       atol=1e-14)


@pytest.mark.parametrize("name", COMPILED)
def test_the_compiled_rhs_is_the_generated_python_rhs(name, rng):
    loop, x0 = twr.build_loop(*COMPILED[name])
    code = LoopCode(loop)
    theta = code.theta(None, 5.0)
    special = code.module(True, theta)
    assert special is not code.module(True), "not specialised"
    # out_fn shares the rhs's output evaluations: compiled once, for the paper
    _assert_same((code.module(False), special), code, theta, loop, x0, rng,
                 outputs=name == "paper")


def _specialised_python(scenario, controller, rng):
    """The structure's module in Python against the general one."""
    loop, x0 = twr.build_loop(scenario, controller)
    code = LoopCode(loop)
    theta = code.theta(None, 5.0)
    structure = code.structure(theta)
    special = _load(code, False, structure)
    if code._specialises(structure):
        assert "_specialise(" in pathlib.Path(special.__file__).read_text()
    _assert_same((code.module(False), special), code, theta, loop, x0, rng)


@pytest.mark.parametrize("inner_loop", INNER_LOOPS, ids=str)
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_every_structure_specialised_is_the_general_module(controller,
                                                           inner_loop, rng):
    scenario = PAPER.replace(robot=ROBOT, limits=LIMITS,
                             inner_loop=inner_loop)
    _specialised_python(scenario, controller, rng)


@pytest.mark.parametrize("name", LAWS)
def test_every_law_specialised_is_the_general_module(name, rng):
    _specialised_python(EIGHT.replace(robot=REALISTIC,
                                      law_options=LAWS[name]), "mrac", rng)


def test_the_realistic_and_saturation_loops_specialised(rng):
    _specialised_python(EIGHT.replace(robot=REALISTIC), "mrac", rng)
    robot = twr.RobotOptions(max_wheel_speed=10.0, time_constant=0.1)
    _specialised_python(PAPER.replace(robot=robot), "mrac_saturation", rng)


NOISY = PAPER.replace(robot=twr.RobotOptions(slip=0.9, noise_std=0.01))


def _thetas(change):
    """One loop's code and two parameter vectors of different structures."""
    if change == "size":
        # q = 4 either way: three centres and a bias, or four centres
        four = mc.rbf(np.zeros((4, 3)), 0.7)
        codes, thetas = [], []
        for features in (RBF, four):
            loop, _ = twr.build_loop(
                PAPER.replace(law_options={"features": features}), "mrac")
            codes.append(LoopCode(loop))
            thetas.append(codes[-1].theta(None, 5.0))
        assert codes[0].key == codes[1].key      # one wiring
        return codes[0], thetas
    loop, _ = twr.build_loop(NOISY, "mrac")
    code = LoopCode(loop)
    params = {"code": {"noise_interpolation": "linear"},
              "flag": {"noise_std": None}}[change]
    return code, [code.theta(None, 5.0), code.theta(params, 5.0)]


@pytest.mark.parametrize("change", ["code", "flag", "size"])
def test_a_structure_module_does_not_serve_another(change):
    code, (theta_a, theta_b) = _thetas(change)
    assert code.structure(theta_a) != code.structure(theta_b)
    special_a = code.module(True, theta_a)
    special_b = code.module(True, theta_b)
    assert special_a is not special_b
    assert special_a.__name__ != special_b.__name__
    assert code.module(True, theta_a.copy()) is special_a
    if theta_a.size == theta_b.size:
        # rows of both structures run the module that reads them from theta
        both = code.module(True, np.stack([theta_a, theta_b]))
        assert both is code.module(True)
        assert both is not special_a and both is not special_b


def test_other_numbers_of_one_structure_share_its_module():
    loop, _ = twr.build_loop(NOISY, "mrac")
    code = LoopCode(loop)
    theta = code.theta(None, 5.0)
    other = code.theta({"slip": 0.5, "noise_seed": 4, "wrap": True}, 5.0)
    wrapped = code.structure(other) != code.structure(theta)
    assert wrapped                 # wrap is a flag: another structure
    other = code.theta({"slip": 0.5, "noise_seed": 4}, 5.0)
    assert not np.array_equal(other, theta)
    assert code.module(True, other) is code.module(True, theta)


def _nested_loop():
    """A loop of two state-space blocks, inside a loop with a third."""
    import control as ct

    plant = ct.ss([[-1.0, 0.5], [0.0, -2.0]], [[1.0], [0.3]], [[1.0, 0.0]],
                  [[0.0]], inputs="v", outputs="y", name="plant")
    gain = ct.ss([], [], [], [[-0.7]], inputs="y", outputs="w", name="gain")
    # v = r - w: a feedback loop of its own, with an input from outside
    inner = ct.interconnect([plant, gain],
                            connections=[["plant.v", "-gain.w"],
                                         ["gain.y", "plant.y"]],
                            inplist=["plant.v"], inputs="r",
                            outlist=["plant.y", "gain.w"], outputs=["y", "w"],
                            name="inner")
    filt = ct.ss([[-3.0]], [[3.0]], [[1.0]], [[0.0]], inputs="y",
                 outputs="f", name="filt")
    return ct.interconnect([inner, filt], inputs="r",
                           outputs=["y", "w", "f"],
                           connections=[["filt.y", "inner.y"]],
                           name="outer")


def test_a_nested_loop_writes_its_signals_into_the_outer_buffer(rng):
    loop = _nested_loop()
    code = LoopCode(loop)
    assert code.scratch and code.nsig > code.ny + code.nu   # its own part
    theta = code.theta(None, 1.0)
    compiled = code.module(True)
    for _ in range(3):
        t, z = rng.uniform(0, 1), rng.normal(size=loop.nstates)
        uin = rng.normal(size=loop.ninputs)
        want = loop._rhs(t, z, uin)
        for module in (code.module(False), compiled):
            dz = np.zeros(loop.nstates)
            sig = np.full(module.NSIG, np.nan)   # nothing read unwritten
            module.rhs(t, z, uin, theta, dz, sig)
            np.testing.assert_allclose(dz, want, rtol=1e-13, atol=1e-14)
