"""The sampled loop's parts, on hand-made cases (no full simulation).

Signal wiring with an exogenous input of each side, quantisation and
delays by hand, and the divergence checks at their boundaries: a value
exactly on its bound, NaN, a gain bound placed after the plant's states.
"""

import types

import control as ct
import numpy as np
import pytest

from mrac_control.sim._sampling import (_check_systems, _delays, _quantize,
                                        _quantizer, _Wiring)
from mrac_control.sim.sampled import (_exogenous, _output_diverged,
                                      _state_diverged)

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
