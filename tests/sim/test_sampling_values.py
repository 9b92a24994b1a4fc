"""The sampled loop's parts, on hand-made cases (no full simulation).

Signal wiring with an exogenous input of each side, quantisation and
delays by hand, and the divergence checks at their boundaries: a value
exactly on its bound, NaN, a gain bound placed after the plant's states.
"""

import types

import control as ct
import numpy as np
import pytest

from mrac_control.sim._sampling import (_check_systems, _command_diverged,
                                        _delays, _diverged, _exogenous,
                                        _quantize, _quantizer, _Wiring)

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


def test_exogenous_inputs_constant_callable_and_none():
    assert list(_exogenous(None, ["a", "b"])(3.0)) == [0.0, 0.0]
    assert list(_exogenous([1.0, 2.0], ["a", "b"])(3.0)) == [1.0, 2.0]
    assert list(_exogenous(lambda t: [t, 2 * t], ["a", "b"])(3.0)) == [3.0, 6.0]
    with pytest.raises(ValueError, match="^U:"):
        _exogenous(lambda t: [t], ["a", "b"])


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
    assert _command_diverged(3, 0.3, np.array([5.0, -5.0]), labels, 5.0) is None
    assert _command_diverged(3, 0.3, np.array([9.0, 1e9]), labels, None) is None
    e = _command_diverged(3, 0.3, np.array([1.0, -5.5]), labels, 5.0)
    assert (e.signal, e.value, e.bound, e.reason) == ("u1", -5.5, 5.0, "bound")
    assert str(e).startswith("simulation (sample 3) diverged at t = 0.3: u1")
    e = _command_diverged(3, 0.3, np.array([np.nan, 9.0]), labels, 5.0)
    assert e.signal == "u0" and e.reason == "nonfinite"


def test_state_bound_reached_exactly_and_gain_bound_after_the_plant():
    plant, ctrl = _plant(), ct.nlsys(lambda t, z, v, p: z, None, inputs=1,
                                     outputs=2, states=["K0", "K1"], dt=0.1)
    x, z = np.array([0.5]), np.array([2.0, 0.1])
    # a bound of 3 on everything: inside
    assert _diverged(1, 0.1, x, z, plant, ctrl, 3.0, OK) is None
    # a gain bound of 2 on the controller's state 0 (index 1 + 0): reached
    e = _diverged(1, 0.1, x, z, plant, ctrl, 3.0, OK, gain_bound=([0], 2.0))
    assert (e.signal, e.value, e.bound) == ("K0", 2.0, 2.0)
    # the same bound on gain 1 only: 0.1 is inside, K0's 2.0 under 3
    assert _diverged(1, 0.1, x, z, plant, ctrl, 3.0, OK,
                     gain_bound=([1], 2.0)) is None
    # gain 1 on its bound: found after the plant's one state (index 2)
    e = _diverged(1, 0.1, x, np.array([0.1, 2.0]), plant, ctrl, 3.0, OK,
                  gain_bound=([1], 2.0))
    assert (e.signal, e.value, e.bound) == ("K1", 2.0, 2.0)
    # a plant state exactly on the bound
    e = _diverged(2, 0.2, np.array([3.0]), z, plant, ctrl, 3.0, OK)
    assert (e.signal, e.reason, e.bound) == ("x", "bound", 3.0)
    e = _diverged(2, 0.2, np.array([np.nan]), z, plant, ctrl, 3.0, OK)
    assert e.reason == "nonfinite" and e.signal == "x"
    failed = types.SimpleNamespace(success=False, message="step too small")
    e = _diverged(4, 0.4, np.array([0.5]), np.array([-7.0, 1.0]), plant,
                  ctrl, 30.0, failed)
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
