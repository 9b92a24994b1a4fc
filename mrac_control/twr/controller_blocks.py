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
    """

    def __init__(self, blocks, initial_state, state_of=None):
        self.blocks = tuple(blocks)
        self.initial_state = dict(initial_state)
        self.state_of = state_of

    def __iter__(self):
        return iter((self.blocks, self.initial_state))

    def __repr__(self):
        names = [block.name for block in self.blocks]
        return f"ControllerBlocks({names}, states of {sorted(self.initial_state)})"
