"""The roles of the Scenario fields, declared once in their metadata."""

import dataclasses

import pytest

from mrac_control.twr.scenario import (Scenario, SCENARIO_LAW_FIELDS,
                                       _field, scenario_fields)
from mrac_control.twr.batch._runs import PER_RUN_FIELDS
from mrac_control.twr.sweeps.variants import SWEEP_PARAMETERS


def test_law_fields_are_the_hand_list():
    assert SCENARIO_LAW_FIELDS == ("K1_0", "K2_0", "gamma_x", "gamma_r")
    assert scenario_fields("law") == SCENARIO_LAW_FIELDS


def test_per_run_fields_are_the_hand_list():
    # the batch's list as it was written by hand (order: declaration)
    hand = {"name", "description", "posture_a", "posture_b", "K1_0", "K2_0",
            "xm0", "r", "horizon", "output_spacing"}
    assert set(PER_RUN_FIELDS) == hand and len(PER_RUN_FIELDS) == len(hand)


def test_sweep_fields_are_the_hand_list():
    hand = ("posture_a", "posture_b", "u_b", "r_b", "Am", "Bm", "Q", "K1_0",
            "K2_0", "xm0", "r", "gamma_x", "gamma_r")
    assert scenario_fields("sweep") == hand
    assert [k for k, v in SWEEP_PARAMETERS.items()
            if v.startswith("Scenario.")] == list(hand)


def test_design_fields_are_the_rest():
    from mrac_control.twr.batch._runs import _DESIGN_FIELDS
    assert set(_DESIGN_FIELDS) == {"u_b", "r_b", "Am", "Bm", "Q", "gamma_x",
                                   "gamma_r", "law_options", "robot",
                                   "limits", "inner_loop"}


def test_a_field_added_with_a_role_appears_in_its_list():
    @dataclasses.dataclass
    class Extended(Scenario):
        payload: float = _field(0.0, roles=["per_run", "sweep"])
        note: str = _field("", roles=[])

    assert scenario_fields("per_run", Extended)[-1] == "payload"
    assert scenario_fields("sweep", Extended)[-1] == "payload"
    assert "note" not in scenario_fields("per_run", Extended)
    assert scenario_fields("law", Extended) == SCENARIO_LAW_FIELDS


def test_an_unknown_role_is_refused():
    with pytest.raises(ValueError, match=r"^role: unknown name 'lwa'"):
        scenario_fields("lwa")
    with pytest.raises(ValueError, match=r"^roles: unknown \['lwa'\]"):
        _field(0.0, roles=["lwa"])
