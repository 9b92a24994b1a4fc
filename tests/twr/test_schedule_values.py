"""Robot schedules: the checked form, and each refusal at its boundary."""

import pytest

from mrac_control.twr.models.schedule import SCHEDULED, check_schedule


def test_checked_form_sorted_pairs_and_scalar_effects():
    out = check_schedule([(1.0, {"slip": 0.8, "heading_bias": 0.1}),
                          (2.5, [("radius_error", (1.1, 0.9))])])
    assert out == ((1.0, (("heading_bias", 0.1), ("slip", (0.8, 0.8)))),
                   (2.5, (("radius_error", (1.1, 0.9)),)))
    assert check_schedule(None) == ()
    assert SCHEDULED == ("slip", "radius_error", "heading_bias")


@pytest.mark.parametrize("schedule, exc, message", [
    ({"slip": 1.0}, TypeError, r"^schedule: expected a sequence"),
    ("slip", TypeError, r"^schedule: expected a sequence"),
    ([(1.0,)], TypeError, r"^schedule\[0\]: expected a \(time, dict\) pair"),
    ([(1.0, 2.0)], TypeError, r"^schedule\[0\]: expected a \(time, dict\) pair"),
    ([(0.0, {"slip": 1.0})], ValueError, r"^schedule\[0\]: must be > 0"),
    ([(1.0, {"slip": 1.0}), (1.0, {"slip": 0.9})], ValueError,
     r"^schedule\[1\]: times must increase strictly"),
    ([(1.0, {})], ValueError, r"^schedule\[0\]: expected changes of"),
    ([(1.0, {"grip": 1.0})], ValueError, r"^schedule\[0\]: expected changes of"),
    ([(1.0, {"heading_bias": True})], ValueError,
     r"^schedule\[0\]\['heading_bias'\]: expected a finite number"),
    ([(1.0, {"heading_bias": float("nan")})], ValueError,
     r"^schedule\[0\]\['heading_bias'\]: expected a finite number"),
    ([(1.0, {"slip": (1.0, 0.0)})], ValueError,
     r"^schedule\[0\]\['slip'\]: entries must be > 0"),
])
def test_refusals_name_the_entry(schedule, exc, message):
    with pytest.raises(exc, match=message):
        check_schedule(schedule)
