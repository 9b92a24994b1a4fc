"""The command line's errors name its flags, not Python keywords
(issue 30, item 7): one rewrite, `mrac_control.cli.errors.flag_message`,
from each subcommand's own options.
"""

import pytest

from mrac_control.cli import build_parser, main
from mrac_control.cli.errors import flag_message, flags_of

PAPER_FLAGS = {"horizon": "--horizon", "sample_time": "--sample-time",
               "delay": "--delay", "out": "--out", "json": "--json"}


def _subparser(name):
    parser = build_parser(name)
    action = next(a for a in parser._actions if a.choices)
    return action.choices[name]


def test_the_flags_are_read_from_the_subcommand_parser():
    assert flags_of(_subparser("paper")) == PAPER_FLAGS
    sweep = flags_of(_subparser("sweep"))
    assert sweep["n"] == "--n" and sweep["seed"] == "--seed"


@pytest.mark.parametrize("message, expected", [
    ("sample_time: 1e-05 s over horizon = 30 s gives 3e+06 samples; raise "
     "sample_time or shorten horizon",
     "--sample-time: 1e-05 s over --horizon = 30 s gives 3e+06 samples; "
     "raise --sample-time or shorten --horizon"),
    ("horizon: shorter than one output step (output_spacing = 0.01 s), got "
     "0.005",
     "--horizon: shorter than one output step (the scenario's output step = "
     "0.01 s), got 0.005"),
    ("delay: 3 samples = 0.3 s is not shorter than the horizon timepts[-1] "
     "= 0.2", "--delay: 3 samples = 0.3 s is not shorter than --horizon = "
              "0.2"),
    ("sample_time: about 2 h, over the time limit of 10 min (time_limit = "
     "600 s); raise sample_time, or pass a larger time_limit",
     "--sample-time: about 2 h, over the time limit of 10 min; raise "
     "--sample-time"),
    # names no flag sets, and names in code, are left alone
    ("max_speed: give Robot(max_speed=...)", "max_speed: give "
                                             "Robot(max_speed=...)"),
    ("robot: the horizon is long", "robot: the horizon is long"),
])
def test_a_message_is_rewritten_in_the_flags(message, expected):
    assert flag_message(message, PAPER_FLAGS) == expected


def test_a_multiline_message_becomes_one_line():
    assert flag_message("horizon: bad\n  detail", PAPER_FLAGS) == \
        "--horizon: bad   detail"


def test_the_paper_command_names_its_flags(capsys):
    # 1000 samples of 0.05 s = 50 s >= the 30 s horizon
    assert main(["paper", "--sample-time", "0.05", "--delay", "1000",
                 "--json"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mrac-twr paper: error: --delay: 1000.0 samples = "
                          "50 s is not shorter than --horizon = 30")
    assert "timepts" not in err
