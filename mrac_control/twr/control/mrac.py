"""The paper's MRAC for the robot, and MRAC that sees the wheels' saturation.

`twr_adaptive_law` is the generic `mrac_control.adaptive_law` with B of
eq. 19, reading the posture error; the controllers ``'mrac'`` (the
paper's law and reference model) and ``'mrac_saturation'`` (the
reference model reads the saturation deficit) are registered with
`mrac_control.twr.CONTROLLERS`.
"""

import numpy as np

from ..._validation import as_matrix
from ...blocks.gains import initial_state
from ...blocks.law import adaptation_inputs, adaptive_law
from ...blocks.refmodel import reference_model
from ..models.limits import shield_reference_model
from ..models.posture import ERROR_LABELS, twr_input_matrix
from ..models.robot import RobotOptions
from .adaptation_gate import holds_gains
from .antiwindup import saturation_deficit
from .controller_blocks import ControllerBlocks
from .registry import register

__all__ = ["twr_adaptive_law"]


def twr_adaptive_law(P, **kwargs):
    """Create the adaptive law of the TWR loop.

    The generic `adaptive_law` with B of eq. 19, reading the posture
    error ``x_e, y_e, psi_e`` in place of ``x[0..2]``.

    Parameters
    ----------
    P : array_like, (3, 3)
        Lyapunov matrix of the reference model.
    **kwargs
        Passed on to `adaptive_law` (initial gains, learning rates, name).

    Returns
    -------
    control.NonlinearIOSystem
        The law; inputs ``x_e, y_e, psi_e``, ``xm[0..2]`` and
        ``r[0..p-1]``, outputs ``u[0], u[1]``.
    """
    K2_0 = kwargs.get("K2_0")
    p = 3 if K2_0 is None else as_matrix(K2_0, "K2_0", (2, None)).shape[1]
    kwargs.setdefault("inputs", ERROR_LABELS + [f"xm[{i}]" for i in range(3)]
                      + [f"r[{k}]" for k in range(p)])
    kwargs["inputs"] = with_adapt_input(kwargs["inputs"], kwargs)
    return adaptive_law(twr_input_matrix(), P, **kwargs)


def with_adapt_input(inputs, options):
    """`inputs`, with the law's adaptation inputs last (``adapt``, or
    ``clip[0], clip[1]``) for ``options['adapt_input']``."""
    inputs = list(inputs)
    return inputs + [label for label in adaptation_inputs(
        options.get("adapt_input", False), 2) if label not in inputs]


def law_options(scenario):
    """The scenario's ``law_options``, with ``adapt_input`` when it holds
    the gains while clipped (`holds_gains`)."""
    options = dict(scenario.law_options)
    if holds_gains(scenario):
        options["adapt_input"] = scenario.limits.hold_gains
    return options


@register("mrac")
def mrac_controller(scenario, name="mrac"):
    """Return the MRAC law and reference model for a scenario.

    Parameters
    ----------
    scenario : Scenario
        Supplies Am, Bm, Q, the initial gains, learning rates, x_m(0)
        and ``law_options`` (e.g. a robust modification), passed on to
        `mrac_control.adaptive_law`.
    name : str, optional
        Name of the law block (its gains are ``<name>_K1[j,i]``).

    Returns
    -------
    ControllerBlocks
        The law and the reference model, for `tracking_loop`.
    """
    scenario = scenario.check()
    law = twr_adaptive_law(scenario.lyapunov_matrix(), K1_0=scenario.K1_0,
                           K2_0=scenario.K2_0, gamma_x=scenario.gamma_x,
                           gamma_r=scenario.gamma_r, name=name,
                           **law_options(scenario))
    refmodel = reference_model(scenario.Am, scenario.Bm)
    W_0 = initial_state(law)[np.size(scenario.K1_0)
                             + np.size(scenario.K2_0):]

    def state_of(run):
        return {name: np.concatenate([np.ravel(run.K1_0), np.ravel(run.K2_0),
                                      W_0]),
                refmodel.name: np.asarray(run.xm0, dtype=float)}

    return ControllerBlocks((law, refmodel), state_of(scenario), state_of)


@register("mrac_saturation")
def saturation_aware_controller(scenario, name="mrac"):
    """Return MRAC whose reference model sees the wheels' saturation.

    The paper's law and reference model (`mrac_controller`), with the
    Karason & Annaswamy (1994) modification for input saturation: the
    reference model also reads the saturation deficit du of
    `saturation_deficit`,

    .. math::

        \\dot x_m = A_m x_m + B_m r + B\\, du,

    with B of eq. 19. The error e = x - x_m then evolves as without
    saturation, so the law does not wind up; the reference model gives
    way where the wheels cannot follow. Needs a realistic robot A
    (``scenario.robot``); without a wheel-speed limit du = 0 and this is
    `mrac_controller`.

    Parameters
    ----------
    scenario : Scenario
        The set-up, with a realistic robot A.
    name : str, optional
        Name of the law block.

    Returns
    -------
    ControllerBlocks
        The law, the shielded reference model and the deficit block.

    Raises
    ------
    ValueError
        If the scenario's ``robot`` is not a `RobotOptions` (no wheels
        to saturate, or the dynamic robot's own).
    """
    scenario = scenario.check()
    if not isinstance(scenario.robot, RobotOptions):
        raise ValueError(f"robot: 'mrac_saturation' needs a realistic robot A "
                         f"(RobotOptions with max_wheel_speed), got "
                         f"{type(scenario.robot).__name__}")
    if scenario.limits is not None or scenario.inner_loop is not None:
        raise ValueError("limits: 'mrac_saturation' shields its reference "
                         "model from the wheels' saturation, read from the "
                         "command robot A receives; with command limits or "
                         "an inner loop use 'mrac' (with "
                         "CommandLimits(..., shield=True) for a shielded "
                         "reference model)")
    blocks = mrac_controller(scenario, name)
    law, refmodel = blocks.blocks
    shielded = shield_reference_model(refmodel)
    deficit = saturation_deficit(scenario.robot.wheel_radius,
                                 scenario.robot.track_width)
    return ControllerBlocks((law, shielded, deficit), blocks.initial_state,
                            blocks.state_of)
