"""The wing-rock step reference: a new level every 5 s, as documented."""

from mrac_control.examples.wing_rock import (WING_ROCK_LEVELS, WING_ROCK_STEP,
                                             wing_rock_steps_reference)


def test_step_reference_changes_every_five_seconds_and_repeats():
    assert WING_ROCK_STEP == 5.0
    assert WING_ROCK_LEVELS == (0.0, 0.6, -0.4, 1.0, -0.8, 0.3, -1.0, 0.8)
    assert wing_rock_steps_reference(4.999) == 0.0
    assert wing_rock_steps_reference(5.0) == 0.6
    assert wing_rock_steps_reference(12.0) == -0.4
    assert wing_rock_steps_reference(39.9) == 0.8
    assert wing_rock_steps_reference(40.0) == 0.0          # period 40 s
