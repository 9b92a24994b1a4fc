"""The controllers that can close the tracking loop, by name.

A controller is a factory ``factory(scenario, **options)`` returning the
`ControllerBlocks` it adds to the tracking loop (the law, then helper
blocks such as a reference model). Each controller module registers its
factories here with `register` when it is imported (the package's own in
`mrac_control.twr.control`); `CONTROLLERS` is the read-only view of the
registry and `controller_blocks` builds a controller by name (or takes a
user's block) with the scenario's command chain.
"""

import types

import control as ct

from ..._validation import lookup
from ...blocks.gains import initial_state
from .command import velocity_command
from .controller_blocks import ControllerBlocks
from .adaptation_gate import adaptation_gate, clip_gate, holds_gains
from .inner_loop import DEMAND_SIGNALS, as_inner_loop
from ..models.limits import limited_command, shield_reference_model

__all__ = ["register", "CONTROLLERS", "controller_blocks"]

_FACTORIES = {}
#: Controller factories by name (read-only; add one with `register`):
#: ``CONTROLLERS[name](scenario, **options)`` returns `ControllerBlocks`.
CONTROLLERS = types.MappingProxyType(_FACTORIES)


def register(name, factory=None, *, replace=False):
    """Register a controller factory under a name.

    Used as a decorator, ``@register("mine")`` above ``def
    mine_controller(scenario, **options)``, or called, ``register("mine",
    mine_controller)``, in the module that defines the controller, so
    that importing the module is all it takes to add the controller to
    `CONTROLLERS`, `controller_blocks`, `mrac_control.twr.simulate` and
    the batch, sweep and study paths.

    Parameters
    ----------
    name : str
        The controller's name, e.g. ``'lqr'``.
    factory : callable, optional
        ``factory(scenario, **options)`` returning `ControllerBlocks`.
        Omitted: return a decorator that registers the function it
        decorates.
    replace : bool, optional
        Allow replacing a registered factory of the same name (a
        notebook cell run twice). Default False.

    Returns
    -------
    callable
        `factory` (or the decorator), unchanged.

    Raises
    ------
    ValueError
        If `name` is empty or already registered to another factory
        (and not `replace`).
    TypeError
        If `name` is not a str or `factory` is not callable.
    """
    if not isinstance(name, str):
        raise TypeError(f"name: expected a str, got {type(name).__name__}")
    if not name:
        raise ValueError("name: must not be empty")
    if factory is None:
        return lambda function: register(name, function, replace=replace)
    if not callable(factory):
        raise TypeError(f"factory: expected a callable, got "
                        f"{type(factory).__name__}")
    known = _FACTORIES.get(name)
    if known is not None and known is not factory and not replace:
        raise ValueError(f"name: {name!r} is already registered (to "
                         f"{known.__qualname__}); pass replace=True to "
                         f"replace it")
    _FACTORIES[name] = factory
    return factory


def controller_blocks(controller, scenario, **options):
    """Build a controller by name, or take a block, for a scenario.

    With ``scenario.limits`` the commands are clipped to them, the
    integral laws stop integrating while clipped, and, with
    ``limits.shield``, the reference model of every MRAC law reads the
    deficit (see `mrac_control.twr.models.limits`), with
    ``limits.hold_gains`` every MRAC law holds its gains while clipped
    (`mrac_control.twr.control.adaptation_gate`); with
    ``scenario.inner_loop`` an inner velocity loop
    (`mrac_control.twr.control.inner_loop`) follows the command block. Both are
    in ``command`` of the result.

    Parameters
    ----------
    controller : str or control.InputOutputSystem
        A key of `CONTROLLERS`, or a user's block with outputs ``u[0],
        u[1]``; its states start at its declared initial state
        (`mrac_control.initial_state`: a law's initial gains), else at
        zero.
    scenario : Scenario
        The set-up the controller is designed for.
    **options
        Options of the named controller's factory (for instance ``Q``,
        ``R`` of ``'lqr'``, ``poles`` of ``'place'``, ``gamma_w`` of
        ``'mrac_bias'``, ``name`` of the law block); see the controllers
        page of the guide (:doc:`/guide/baselines`).

    Returns
    -------
    ControllerBlocks
        The controller's blocks and initial states, with the scenario's
        command chain in ``command``.

    Raises
    ------
    ValueError
        If the name is not registered (the message lists the names).
    TypeError
        If `controller` is neither a str nor an IO system, or options
        are given with a block.
    """
    if isinstance(controller, str):
        factory = lookup(CONTROLLERS, controller, "controller",
                         " or pass an IO system")
        return _with_command(factory(scenario, **options), scenario)
    if options:
        raise TypeError(f"{sorted(options)[0]}: options are for a "
                        f"controller given by name, not for a block")
    if isinstance(controller, ct.InputOutputSystem):
        if list(controller.output_labels) != ["u[0]", "u[1]"]:
            raise ValueError(f"controller: outputs must be ['u[0]', 'u[1]'], "
                             f"got {list(controller.output_labels)}")
        return _with_command(ControllerBlocks(
            (controller,), {controller.name: initial_state(controller)}),
                             scenario)
    raise TypeError(f"controller: expected a name or a control IO system, "
                    f"got {type(controller).__name__}")


def _with_command(blocks, scenario):
    """Add the scenario's command chain (limits, inner loop) to `blocks`."""
    limits, inner = scenario.limits, as_inner_loop(scenario.inner_loop)
    if limits is None and inner is None:
        return blocks
    law_blocks = tuple(
        shield_reference_model(block)
        if limits is not None and limits.shield
        and isinstance(block, ct.StateSpace)
        and block.name == "refmodel" and "du[0]" not in block.input_labels
        else block for block in blocks.blocks)
    demand = DEMAND_SIGNALS if inner is not None else ["u_a", "r_a"]
    command = [limited_command(limits, outputs=demand) if limits is not None
               else velocity_command(outputs=demand)]
    extra = {}
    if inner is not None:
        command.append(inner.block(limits))
        extra = {"inner": inner.initial_state()}
    if holds_gains(scenario):
        gate = (clip_gate if limits.hold_gains == "outward"
                else adaptation_gate)(limits)
        if any(set(gate.output_labels) <= set(block.input_labels)
               for block in law_blocks):
            command.append(gate)
            extra[gate.name] = initial_state(gate)
    state_of = blocks.state_of
    return ControllerBlocks(
        law_blocks, {**blocks.initial_state, **extra},
        None if state_of is None else (lambda run: {**state_of(run), **extra}),
        command=command)
