"""Robot A of a scenario: kinematic, realistic or dynamic."""

from .cascade import DYNAMIC_OUTPUTS, DynamicRobot
from .kinematics import unicycle
from .robot import ROBOT_OUTPUTS, realistic_robot

__all__ = ["robot_a_block"]


def robot_a_block(robot):
    """Return robot A's block for a scenario's ``robot`` and its outputs.

    Parameters
    ----------
    robot : None, RobotOptions or DynamicRobot
        None: the paper's kinematic robot (`unicycle`); a
        `RobotOptions`: `realistic_robot`; a `DynamicRobot`: its
        cascade, `dynamic_robot_a`.

    Returns
    -------
    block : control.InputOutputSystem
        Named ``robot_a``.
    outputs : list of str
        The signals the loop outputs besides the tracking ones:
        `ROBOT_OUTPUTS` or `DYNAMIC_OUTPUTS` (none for the kinematic
        robot).
    """
    if robot is None:
        return unicycle("a"), []
    if isinstance(robot, DynamicRobot):
        return robot.block(), list(DYNAMIC_OUTPUTS)
    return realistic_robot(robot), list(ROBOT_OUTPUTS)
