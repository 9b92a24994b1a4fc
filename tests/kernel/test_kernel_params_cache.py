"""A kernel block packs its parameters once per set of values.

python-control rebuilds each block's params dict (a shallow copy) whenever
the loop's ``output`` or ``dynamics`` is called, which the guards' event
function does at every step. The packed vector must survive those copies
(a seeded noise table was redrawn on nearly every evaluation) and must
still follow a real change of a value, given at the call or in place.
"""

import numpy as np

import mrac_control.kernel.kernel as kernel_module
from mrac_control import twr
from mrac_control.kernel.kernel import Kernel, kernel_system


def _scale_output(t, x, u, theta, y):
    y[0] = theta[0] * u[0]


def counting_block():
    packs = []

    def pack(params, horizon):
        packs.append(dict(params))
        return np.array([float(params["gain"])])

    block = kernel_system(Kernel(None, _scale_output, pack),
                          {"gain": 2.0}, inputs=["u"], outputs=["y"],
                          name="scale")
    return block, packs


def test_a_shallow_copy_of_the_params_reuses_the_packed_vector():
    block, packs = counting_block()
    params = {"gain": 3.0}
    assert block.output(0.0, [], [1.0], params)[0] == 3.0
    for _ in range(5):                  # python-control copies each time
        assert block.output(0.0, [], [2.0], dict(params))[0] == 6.0
    assert len(packs) == 1


def test_a_changed_value_is_packed_again():
    block, packs = counting_block()
    params = {"gain": 3.0}
    assert block.output(0.0, [], [1.0], params)[0] == 3.0
    assert block.output(0.0, [], [1.0], {"gain": 5.0})[0] == 5.0
    fn = block.outfcn
    params = {"gain": 7.0}
    assert fn(0.0, [], [1.0], params)[0] == 7.0
    params["gain"] = 11.0               # changed in place
    assert fn(0.0, [], [1.0], params)[0] == 11.0
    assert [p["gain"] for p in packs][-2:] == [7.0, 11.0]


def test_a_guarded_noisy_run_packs_its_noise_a_few_times(monkeypatch):
    # before: 7,151 packs (the noise table redrawn) in 255,608 calls
    calls = {"pack": 0}
    original = kernel_module._KernelFunction.theta

    def theta(self, params, t=0.0):
        before = self._cache[0]
        out = original(self, params, t)
        calls["pack"] += self._cache[0] is not before
        return out

    monkeypatch.setattr(kernel_module._KernelFunction, "theta", theta)
    scenario = twr.paper_scenario().replace(
        robot=twr.RobotOptions(noise_std=0.01, noise_spacing=0.05))
    response = twr.simulate(scenario, horizon=2.0)
    assert np.isfinite(response.outputs).all()
    # one pack per kernel function and horizon doubling (1 s, then 4 s)
    assert calls["pack"] < 50
