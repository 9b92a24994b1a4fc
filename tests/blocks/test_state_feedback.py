"""State feedback needs the state (issue 12, item 2).

The DC motor x' = [[0, 1], [0, -1]] x + [[0], [16]] u is matched by the
reference model Am = [[0, 1], [-4, -4]], Bm = [[0], [4]] with the ideal
gains K1* = [1/4, 3/16], K2* = 1/4 (A - B K1* = Am and B K2* = Bm, by
hand). Started at the ideal gains with x(0) = xm(0) = 0, the error
e = x - xm obeys e' = Am e and stays exactly zero: a closed form the
tests compare against.
"""

import warnings

import control as ct
import numpy as np
import pytest

import mrac_control as mc

A = np.array([[0.0, 1.0], [0.0, -1.0]])
B = np.array([[0.0], [16.0]])
AM = np.array([[0.0, 1.0], [-4.0, -4.0]])
BM = np.array([[0.0], [4.0]])
K1_STAR, K2_STAR = np.array([[0.25, 3 / 16]]), np.array([[0.25]])
T = np.linspace(0.0, 10.0, 201)
SOLVER = {"solve_ivp_kwargs": {"rtol": 1e-9, "atol": 1e-12}}
TOLERANCES = {"rtol": 1e-9, "atol": 1e-12}


def refmodel():
    return mc.reference_model(AM, BM)


def named_motor(**kwargs):
    kwargs.setdefault("inputs", ["u[0]"])
    kwargs.setdefault("outputs", ["x[0]", "x[1]"])
    kwargs.setdefault("name", "motor")
    C = kwargs.pop("C", np.eye(2))
    D = kwargs.pop("D", np.zeros((2, 1)))
    return ct.ss(A, B, C, D, **kwargs)


def test_ideal_gains_are_those_derived_by_hand():
    np.testing.assert_allclose(A - B @ K1_STAR, AM, atol=1e-15)
    np.testing.assert_allclose(B @ K2_STAR, BM, atol=1e-15)


def test_default_python_control_names_are_mapped():
    plant = ct.ss(A, B, np.eye(2), 0)   # u[0]; y[0], y[1]; x[0], x[1]
    law, clsys = mc.create_mrac_iosystem(
        plant, refmodel(), state_signals=["y[0]", "y[1]"],
        input_signals=["u[0]"], K1_0=K1_STAR, K2_0=K2_STAR)
    assert clsys.input_labels == ["r[0]"]
    assert clsys.output_labels == ["x[0]", "x[1]", "xm[0]", "xm[1]", "u[0]"]
    resp = mc.simulate(clsys, T, np.sin(T), **TOLERANCES)
    e = resp.outputs[:2] - resp.outputs[2:4]
    # theorem: at the ideal gains with e(0) = 0 the error stays zero
    assert np.abs(e).max() < 1e-7
    # and u = -K1* x + K2* r along the whole run
    u = -K1_STAR @ resp.outputs[:2] + K2_STAR @ np.sin(T)[None]
    np.testing.assert_allclose(resp.outputs[4], u[0], atol=1e-7)


def test_simulate_starts_the_law_at_its_initial_gains():
    plant = named_motor()
    law, clsys = mc.create_mrac_iosystem(plant, refmodel(), K1_0=K1_STAR,
                                         K2_0=K2_STAR)
    x0 = mc.initial_state(clsys)
    gains = [k for k, s in enumerate(clsys.state_labels) if "_K" in s]
    np.testing.assert_array_equal(x0[gains], [0.25, 3 / 16, 0.25])
    np.testing.assert_array_equal(np.delete(x0, gains), 0.0)
    own = mc.simulate(clsys, T, 1.0, **TOLERANCES)
    # a plain input_output_response starts the gains at zero instead:
    # u = 0 at first, the motor lags the model (e(0.5) is large)
    zero = ct.input_output_response(clsys, T, 1.0, **SOLVER)
    e_own = own.outputs[:2] - own.outputs[2:4]
    e_zero = zero.outputs[:2] - zero.outputs[2:4]
    assert np.abs(e_own).max() < 1e-7
    assert np.abs(e_zero).max() > 0.05
    # a dict overrides one block, the others keep their own state
    part = mc.simulate(clsys, T[:3], 1.0, {"motor": [1.0, 0.0]})
    np.testing.assert_array_equal(part.states[:, 0][gains],
                                  [0.25, 3 / 16, 0.25])
    assert part.states[0, 0] == 1.0


def test_inputs_and_outputs_are_passed_on_to_interconnect():
    law, clsys = mc.create_mrac_iosystem(
        named_motor(), refmodel(), inputs=["ref"],
        outputs=["p", "v", "pm", "vm", "cmd"], name="servo")
    assert clsys.name == "servo"
    assert clsys.input_labels == ["ref"]
    assert clsys.output_labels == ["p", "v", "pm", "vm", "cmd"]


@pytest.mark.parametrize("plant, kwargs, error, message", [
    # the case: outputs named x[i], but C = diag(2, 1)
    (named_motor(C=np.diag([2.0, 1.0])), {}, ValueError,
     r"^plant: state feedback needs the state.*C = \[\[2\.0, 0\.0\]"),
    (named_motor(D=[[1.0], [0.0]]), {}, ValueError,
     r"^plant: D must be zero.*algebraic loop"),
    (named_motor(name="refmodel"), {}, ValueError,
     r"^plant: its block name 'refmodel' is also the refmodel block's"),
    (named_motor(name="mrac"), {}, ValueError,
     r"^plant: its block name 'mrac' is also the law_name block's"),
    (named_motor(), {"law_name": "refmodel"}, ValueError,
     r"^refmodel: its block name 'refmodel' is also the law_name"),
    (ct.sample_system(named_motor(), 0.1), {}, ValueError,
     r"^plant: is discrete-time \(dt = 0\.1\).*continuous-time model"),
    (ct.ss(A, B, np.eye(2), 0), {}, ValueError,
     r"^plant: outputs must be .*state_signals=\['y\[0\]', 'y\[1\]'\]"),
    (ct.ss(A, B, np.eye(2), 0, inputs=["v"]),
     {"state_signals": ["y[0]", "y[1]"]}, ValueError,
     r"^plant: inputs must be .*input_signals"),
    (ct.ss(A, B, np.eye(2), 0), {"state_signals": ["y[0]", "z"]},
     ValueError, r"^state_signals: 'z' is not one of the plant's outputs"),
    (ct.ss(A, B, np.eye(2), 0), {"state_signals": ["y[0]"]}, ValueError,
     r"^state_signals: expected 2 names"),
    (ct.ss(A, B, np.eye(2), 0), {"state_signals": "y[0]"}, TypeError,
     r"^state_signals: expected a list"),
    (named_motor(), {"gama": 2.0}, TypeError,
     r"^gama: unknown keyword of create_mrac_iosystem; did you mean "
     r"gamma_x, gamma_r\?"),
    (named_motor(), {"dt": 0.01}, ValueError,
     r"^dt: create_mrac_iosystem is a continuous-time model"),
    (named_motor(), {"law_options": {"sigmaa": 1.0}}, TypeError,
     r"^sigmaa: unknown keyword of law_options.*known keywords are .*"
     r"modification"),
    (named_motor(), {"law_options": {"sigma": 1.0}}, TypeError,
     r"^sigma: not a keyword of adaptive_law \(in law_options\); a "
     r"modification is one object, pass modification=mc.sigma_modification"),
    (named_motor(), {"law_name": 3}, TypeError, r"^law_name: expected"),
])
def test_bad_plants_and_keywords_are_refused(plant, kwargs, error, message):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(error, match=message):
            mc.create_mrac_iosystem(plant, refmodel(), **kwargs)


def _nonlinear_motor(states=("x[0]", "x[1]"), feedthrough=0.0):
    return ct.nlsys(lambda t, x, u, p: A @ x + B @ u,
                    lambda t, x, u, p: x + feedthrough * u[0],
                    inputs=["u[0]"], outputs=["x[0]", "x[1]"],
                    states=list(states), name="nl_motor")


def test_nonlinear_plant_outputs_must_be_named_states_or_declared():
    with pytest.raises(ValueError, match=r"^plant: its outputs .* are not "
                                         r"named like its states"):
        mc.create_mrac_iosystem(_nonlinear_motor(("p", "v")), refmodel(),
                                B=B)
    # declared: accepted, and it tracks like the linear one
    law, clsys = mc.create_mrac_iosystem(
        _nonlinear_motor(("p", "v")), refmodel(), B=B, K1_0=K1_STAR,
        K2_0=K2_STAR, state_signals=["x[0]", "x[1]"])
    resp = mc.simulate(clsys, T, 1.0, **TOLERANCES)
    assert np.abs(resp.outputs[:2] - resp.outputs[2:4]).max() < 1e-7
    with pytest.raises(ValueError, match=r"^plant: its outputs .* depend on "
                                         r"its inputs directly"):
        mc.create_mrac_iosystem(_nonlinear_motor(feedthrough=0.5),
                                refmodel(), B=B)
