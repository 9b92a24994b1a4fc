"""Controllers that can close the tracking loop, by name."""

import control as ct
import numpy as np

from ..._validation import lookup
from ...blocks.refmodel import reference_model
from .antiwindup import saturation_deficit
from .baselines import kanayama_law, lqr_law, place_law
from .adaptive_variants import MRAC_VARIANTS
from .command import velocity_command
from .controller_blocks import ControllerBlocks
from .inner_loop import DEMAND_SIGNALS, as_inner_loop
from .integral import kanayama_i_law, lqi_law
from ..models.limits import limited_command, shield_reference_model
from ..loop import twr_adaptive_law

__all__ = ["ControllerBlocks", "mrac_controller", "controller_blocks",
           "CONTROLLERS", "lqr_controller", "place_controller",
           "kanayama_controller", "lqi_controller",
           "kanayama_i_controller", "saturation_aware_controller"]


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
                           **scenario.law_options)
    refmodel = reference_model(scenario.Am, scenario.Bm)
    W_0 = law.initial_gains[np.size(scenario.K1_0) + np.size(scenario.K2_0):]

    def state_of(run):
        return {name: np.concatenate([np.ravel(run.K1_0), np.ravel(run.K2_0),
                                      W_0]),
                refmodel.name: np.asarray(run.xm0, dtype=float)}

    return ControllerBlocks((law, refmodel), state_of(scenario), state_of)


def lqr_controller(scenario, Q=None, R=None, name="lqr"):
    """Return the LQR baseline at a scenario's operating point.

    See `mrac_control.twr.control.baselines.lqr_law`; the plant of eq. 19 is
    taken at ``scenario.operating_point()`` (u_b, r_a = r_b at t = 0).

    Parameters
    ----------
    scenario : Scenario
        The set-up; its operating point sets the design.
    Q, R : array_like, optional
        Weights, see `lqr_law`.
    name : str, optional
        Name of the law block.

    Returns
    -------
    ControllerBlocks
        The law, for `tracking_loop`.
    """
    scenario = scenario.check()
    law = lqr_law(*scenario.operating_point(), Q=Q, R=R, name=name)
    return ControllerBlocks((law,), {})


def place_controller(scenario, poles=None, name="place"):
    """Return the pole-placement baseline of a scenario.

    See `mrac_control.twr.control.baselines.place_law`; default poles are the
    eigenvalues of ``scenario.Am``, the poles MRAC aims at.

    Parameters
    ----------
    scenario : Scenario
        The set-up; its operating point sets the design.
    poles : array_like, (3,), optional
        Closed-loop poles; default the eigenvalues of ``scenario.Am``.
    name : str, optional
        Name of the law block.

    Returns
    -------
    ControllerBlocks
        The law, for `tracking_loop`.
    """
    scenario = scenario.check()
    if poles is None:
        poles = np.linalg.eigvals(scenario.Am)
    law = place_law(*scenario.operating_point(), poles, name=name)
    return ControllerBlocks((law,), {})


def kanayama_controller(scenario, Kx=None, Ky=None, Ktheta=None,
                        name="kanayama"):
    """Return the Kanayama et al. (1990) baseline (no design needed).

    See `mrac_control.twr.control.baselines.kanayama_law`.

    Parameters
    ----------
    scenario : Scenario
        The set-up (checked; the law needs no design).
    Kx, Ky, Ktheta : float, optional
        Gains, see `kanayama_law`.
    name : str, optional
        Name of the law block.

    Returns
    -------
    ControllerBlocks
        The law, for `tracking_loop`.
    """
    scenario.check()
    return ControllerBlocks((kanayama_law(Kx, Ky, Ktheta, name=name),), {})


def lqi_controller(scenario, Q=None, R=None, Qi=None, name="lqi"):
    """Return the LQR baseline with integral action (LQI).

    See `mrac_control.twr.control.integral.lqi_law`: the same weights as
    `lqr_controller` on the error and the input, `LQI_QI` on the
    integrals of (x_e, y_e), at ``scenario.operating_point()``; the
    integrators start at zero and, with ``scenario.limits``, stop while
    the command is clipped.

    Parameters
    ----------
    scenario : Scenario
        The set-up; its operating point sets the design.
    Q, R, Qi : array_like, optional
        Weights, see `lqi_law`.
    name : str, optional
        Name of the law block.

    Returns
    -------
    ControllerBlocks
        The law, for `tracking_loop`.
    """
    scenario = scenario.check()
    law = lqi_law(*scenario.operating_point(), Q=Q, R=R, Qi=Qi,
                  limits=scenario.limits, name=name)
    return ControllerBlocks((law,), {name: np.zeros(2)})


def kanayama_i_controller(scenario, name="kanayama_i", **gains):
    """Return Kanayama's law with integral action.

    See `mrac_control.twr.control.integral.kanayama_i_law` (gains ``Kx, Ky,
    Ktheta, Kix, Kiy``); the integrators start at zero and, with
    ``scenario.limits``, stop while the command is clipped.

    Parameters
    ----------
    scenario : Scenario
        The set-up (checked; the law needs no design).
    name : str, optional
        Name of the law block.
    **gains
        Gains of `kanayama_i_law`.

    Returns
    -------
    ControllerBlocks
        The law, for `tracking_loop`.
    """
    law = kanayama_i_law(name=name, limits=scenario.check().limits, **gains)
    return ControllerBlocks((law,), {name: np.zeros(2)})


#: Controller factories by name: each maps a Scenario to ControllerBlocks.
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
        If the scenario has no ``robot`` (no wheels to saturate).
    """
    scenario = scenario.check()
    if scenario.robot is None:
        raise ValueError("robot: 'mrac_saturation' needs a realistic robot A "
                         "(RobotOptions with max_wheel_speed)")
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


#: The adaptive variants are in `mrac_control.twr.control.adaptive_variants`, the
#: integral baselines in `mrac_control.twr.control.integral`.
CONTROLLERS = {"mrac": mrac_controller, "lqr": lqr_controller,
               "place": place_controller, "kanayama": kanayama_controller,
               "mrac_saturation": saturation_aware_controller,
               "lqi": lqi_controller, "kanayama_i": kanayama_i_controller,
               **MRAC_VARIANTS}


def controller_blocks(controller, scenario):
    """Resolve a controller given by name or as a block.

    With ``scenario.limits`` the commands are clipped to them, the
    integral laws stop integrating while clipped, and, with
    ``limits.shield``, the reference model of every MRAC law reads the
    deficit (see `mrac_control.twr.models.limits`); with
    ``scenario.inner_loop`` an inner velocity loop
    (`mrac_control.twr.control.inner_loop`) follows the command block. Both are
    in ``command`` of the result.

    Parameters
    ----------
    controller : str or control.InputOutputSystem
        A key of `CONTROLLERS`, or a user's block with outputs ``u[0],
        u[1]``; its states start at ``controller.initial_state`` when it
        has that attribute, else at zero.
    scenario : Scenario

    Returns
    -------
    ControllerBlocks
    """
    if isinstance(controller, str):
        factory = lookup(CONTROLLERS, controller, "controller",
                         " or pass an IO system")
        return _with_command(factory(scenario), scenario)
    if isinstance(controller, ct.InputOutputSystem):
        if list(controller.output_labels) != ["u[0]", "u[1]"]:
            raise ValueError(f"controller: outputs must be ['u[0]', 'u[1]'], "
                             f"got {list(controller.output_labels)}")
        x0 = getattr(controller, "initial_state", np.zeros(controller.nstates))
        return _with_command(ControllerBlocks((controller,),
                                              {controller.name: x0}),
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
    state_of = blocks.state_of
    return ControllerBlocks(
        law_blocks, {**blocks.initial_state, **extra},
        None if state_of is None else (lambda run: {**state_of(run), **extra}),
        command=command)
