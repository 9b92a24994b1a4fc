"""The integral controllers' documented signal names and limits."""

from mrac_control.twr.control.integral import kanayama_i_law, lqi_law
from mrac_control.twr.models.limits import CommandLimits


def test_lqi_law_default_signals():
    law = lqi_law(2.0, 0.5)
    assert law.name == "lqi"
    assert law.input_labels == ["x_e", "y_e", "psi_e"]
    assert law.output_labels == ["u[0]", "u[1]"]
    assert law.state_labels == ["z[0]", "z[1]"]
    assert law.params["lqi_K"].shape == (2, 3)
    assert law.params["lqi_Ki"].shape == (2, 2)
    assert law.params["limit_speed"] == 0 and law.params["limit_turn_rate"] == 0
    limited = lqi_law(2.0, 0.5, limits=CommandLimits(speed=3.0, turn_rate=1.0))
    assert limited.input_labels == ["x_e", "y_e", "psi_e", "u_b", "r_b"]
    assert limited.params["limit_speed"] == 3.0
    assert limited.params["limit_turn_rate"] == 1.0


def test_kanayama_i_law_default_signals():
    law = kanayama_i_law()
    assert law.name == "kanayama_i"
    assert law.input_labels == ["x_e", "y_e", "psi_e", "u_b"]
    limited = kanayama_i_law(limits=CommandLimits(speed=3.0, turn_rate=1.0))
    assert limited.input_labels == ["x_e", "y_e", "psi_e", "u_b", "r_b"]
    assert law.output_labels == ["u[0]", "u[1]"]
    assert law.state_labels == ["z[0]", "z[1]"]
