"""The example signal sources against their formula."""

import numpy as np
import pytest

from mrac_control.examples._sources import sine_source


def test_sines_with_phases_and_two_outputs():
    src = sine_source([[2.0, 0.5], [1.0, 0.0]], [[0.7, 3.0], [1.1, 1.0]],
                      [[0.3, -1.2], [0.0, 0.0]], outputs=("a", "b"))
    assert src.output_labels == ["a", "b"] and src.name == "source"
    for t in (0.0, 0.4, 2.5):
        np.testing.assert_allclose(
            src.output(t, [], []),
            [2.0 * np.sin(0.7 * t + 0.3) + 0.5 * np.sin(3.0 * t - 1.2),
             np.sin(1.1 * t)], rtol=1e-13, atol=1e-15)


def test_square_wave_is_the_sign_of_the_sine():
    src = sine_source([1.5], [np.pi], square=True)
    assert src.output(0.25, [], [])[0] == 1.5
    assert src.output(1.25, [], [])[0] == -1.5
    assert src.output(0.0, [], [])[0] == 0.0          # sin = 0 exactly
    with pytest.raises(ValueError, match="^outputs: expected 1 names, got 2"):
        sine_source([1.0], [1.0], outputs=("a", "b"))
