"""The record a controller factory returns to the tracking loop."""

__all__ = ["ControllerBlocks"]


class ControllerBlocks:
    """The blocks a controller adds to the tracking loop.

    Unpacks as ``blocks, initial_state = controller_blocks(...)``. The
    parameters are kept as attributes of the same names.

    Parameters
    ----------
    blocks : tuple of control.InputOutputSystem
        The controller first, then any helper blocks (reference model).
    initial_state : dict
        Initial state of each block that has states, by block name.
    state_of : callable or None
        ``state_of(scenario)`` returns `initial_state` for another
        scenario with the same design (other initial gains, x_m(0)):
        the fast paths start many runs from one set of blocks with it.
        None: the initial state does not depend on the scenario.
    command : tuple of control.InputOutputSystem or None
        The blocks from the controller output ``u[0], u[1]`` to robot
        A's commands ``u_a, r_a``: the command block (clipping to the
        scenario's limits) and an inner velocity loop. None: the loop's
        default, `velocity_command`.
    """

    def __init__(self, blocks, initial_state, state_of=None, command=None):
        self.blocks = tuple(blocks)
        self.initial_state = dict(initial_state)
        self.state_of = state_of
        self.command = None if command is None else tuple(command)

    def __iter__(self):
        return iter((self.blocks, self.initial_state))

    def __repr__(self):
        names = [block.name for block in self.blocks]
        return f"ControllerBlocks({names}, states of {sorted(self.initial_state)})"
