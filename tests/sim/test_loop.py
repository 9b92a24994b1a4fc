"""create_mrac_iosystem's checks of the plant's signals (sim/loop.py)."""

import control as ct
import numpy as np
import pytest

import mrac_control as mc

#: A DC motor with its states as outputs under its own names.
MOTOR = ct.ss([[0.0, 1.0], [0.0, -1.0]], [[0.0], [16.0]], np.eye(2),
              np.zeros((2, 1)), inputs=["u[0]"], outputs=["y[0]", "y[1]"],
              name="motor")
REFMODEL = ([[0.0, 1.0], [-4.0, -4.0]], [[0.0], [4.0]])


@pytest.mark.parametrize("signals", [["y[0]"], ["y[0]", "y[1]", "y[0]"]])
def test_state_signals_must_name_each_state_of_the_reference_model(signals):
    # the reference model has two states: one name or three are refused
    # before the names themselves are looked at
    with pytest.raises(ValueError, match=(
            r"^state_signals: expected 2 names \(the reference model's "
            rf"states\), got {len(signals)}$")):
        mc.create_mrac_iosystem(MOTOR, mc.reference_model(*REFMODEL),
                                state_signals=signals)

