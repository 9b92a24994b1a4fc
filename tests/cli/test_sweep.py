"""The sweep command's quantiles against numpy's, NaN left out."""

import numpy as np

from mrac_control.cli.sweep import QUANTILES, distribution


def test_distribution_quantiles_by_hand():
    assert QUANTILES == (0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0)
    values = np.concatenate([np.arange(101.0), [np.nan, np.inf]])
    assert distribution(values) == {"q00": 0.0, "q05": 5.0, "q25": 25.0,
                                    "q50": 50.0, "q75": 75.0, "q95": 95.0,
                                    "q100": 100.0}
    assert distribution([np.nan]) == dict.fromkeys(
        ["q00", "q05", "q25", "q50", "q75", "q95", "q100"])
