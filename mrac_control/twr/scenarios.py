"""Named tracking scenarios besides the paper's, and a registry.

Each factory returns a `Scenario` like `paper_scenario()`: the same
reference model, Q, initial gains and learning rates (the paper's), with
another reference motion or another start of robot A.
"""

import numpy as np

from .._validation import lookup
from .scenario import Scenario, paper_scenario

__all__ = ["line_scenario", "circle_far_scenario",
           "circle_reversed_scenario", "SCENARIOS", "get_scenario"]


def line_scenario():
    """Return a straight line with the paper's initial offset.

    Robot B starts at (0, 2) heading 0 deg and drives straight on at
    u_b = 2 m/s (r_b = 0); robot A starts as in the paper, at (0.2, 3)
    heading 90 deg, so the initial posture error is the paper's
    (x_e, y_e, psi_e) = (-1, 0.2, -pi/2). The linearised plant (eq. 19)
    at r_a = 0 is still controllable because u_b is not 0.

    Returns
    -------
    Scenario
        A new scenario (a fresh copy on every call).
    """
    return paper_scenario().replace(
        name="line", r_b=0.0, horizon=20.0,
        description="straight line at 2 m/s, A starts 1 m off (as in the "
                    "paper)")


def circle_far_scenario():
    """Return the paper's circle from a larger position offset.

    Robot B as in the paper (circle of radius 4 m centred at (0, 6) at
    u_b = 2 m/s, r_b = 0.5 rad/s, starting at (0, 2) heading 0 deg);
    robot A starts 3 m away at (0, -1) with the paper's heading of
    90 deg, so the initial error is (x_e, y_e, psi_e) = (3, 0, -pi/2):
    B lies 3 m straight ahead of A, moving across A's path.

    Returns
    -------
    Scenario
        A new scenario (a fresh copy on every call).
    """
    return paper_scenario().replace(
        name="circle_far", posture_a=(0.0, -1.0, np.pi / 2),
        description="paper circle, A starts 3 m off")


def circle_reversed_scenario():
    """Return the paper's circle with robot A facing backwards.

    Robot B as in the paper; robot A starts at the paper's position
    (0.2, 3) but heading 180 deg, opposite to B, so the initial error is
    (x_e, y_e, psi_e) = (0.2, 1, -pi): A has to turn round. The heading
    error is the difference of the continuous headings (not wrapped,
    :doc:`/paper_reading`), so the linear laws see -pi and turn by pi.

    Returns
    -------
    Scenario
        A new scenario (a fresh copy on every call).
    """
    return paper_scenario().replace(
        name="circle_reversed", posture_a=(0.2, 3.0, np.pi),
        description="paper circle, A starts 1 m off facing backwards")


#: Scenario factories by name (each returns a new `Scenario`).
SCENARIOS = {"paper": paper_scenario, "line": line_scenario,
             "circle_far": circle_far_scenario,
             "circle_reversed": circle_reversed_scenario}


def get_scenario(name):
    """Return a new scenario of `SCENARIOS` by name.

    Parameters
    ----------
    name : str or Scenario
        A key of `SCENARIOS`; a `Scenario` is returned unchanged.

    Returns
    -------
    Scenario
        A new scenario, or `name` itself.

    Raises
    ------
    ValueError
        If `name` is not a registered scenario.
    TypeError
        If `name` is neither a string nor a Scenario.
    """
    if isinstance(name, Scenario):
        return name
    if not isinstance(name, str):
        raise TypeError(f"scenario: expected a name or a Scenario, got "
                        f"{type(name).__name__}")
    return lookup(SCENARIOS, name, "scenario")()
